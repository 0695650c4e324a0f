"""A durable outbox for robots: experiences land in a local SQLite file first and a background
thread sends them. A crash or a network cut loses nothing recorded; the service deduplicates
by client_id, so a resend after a lost acknowledgement never arrives twice."""

from __future__ import annotations

import json
import logging
import sqlite3
import threading
import time
import uuid
from pathlib import Path
from typing import Any

from physmem_client.client import MemoryClient
from physmem_client.errors import PhysMemError, Unavailable
from physmem_client.models import Experience

log = logging.getLogger("physmem_client.outbox")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS outbox (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    kind TEXT NOT NULL,
    client_id TEXT NOT NULL UNIQUE,
    body TEXT NOT NULL,
    state TEXT NOT NULL DEFAULT 'pending',
    detail TEXT,
    created REAL NOT NULL
)
"""


class Outbox:
    """``record`` and ``end_episode`` return once the item is on disk; sending happens later.

    Items go out in the order they were recorded: consecutive experiences as one batch, an
    episode end after the experiences before it.
    """

    def __init__(
        self,
        path: str | Path,
        client: MemoryClient,
        *,
        robot: str = "robot",
        batch: int = 200,
        max_backoff: float = 5.0,
    ) -> None:
        self.client = client
        self.robot = robot
        self.batch = batch
        self.max_backoff = max_backoff
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._db.execute(_SCHEMA)
        self._thread: threading.Thread | None = None

    def __enter__(self) -> Outbox:
        self.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="physmem-outbox", daemon=True)
            self._thread.start()

    def record(self, experience: Experience) -> str:
        """Store one experience locally; returns its client_id (made up when it had none)."""
        if experience.client_id is None:
            experience = experience.model_copy(
                update={"client_id": f"{self.robot}-{uuid.uuid4().hex}"}
            )
        assert experience.client_id is not None
        self._put("experience", experience.client_id, experience.model_dump(mode="json"))
        return experience.client_id

    def end_episode(self, episode: str, success: bool, score: float | None = None) -> str:
        key = f"end:{episode}"
        self._put("end", key, {"episode": episode, "success": success, "score": score})
        return key

    def _put(self, kind: str, client_id: str, body: dict[str, Any]) -> None:
        with self._lock:
            self._db.execute(
                "INSERT OR IGNORE INTO outbox (kind, client_id, body, created) VALUES (?,?,?,?)",
                (kind, client_id, json.dumps(body), time.time()),
            )
        self._wake.set()

    def pending(self) -> int:
        with self._lock:
            row = self._db.execute("SELECT count(*) FROM outbox WHERE state='pending'").fetchone()
        return int(row[0])

    def rejected(self) -> list[tuple[str, str]]:
        """Items the service refused (4xx): they are kept, with its reason, and not resent."""
        with self._lock:
            rows = self._db.execute(
                "SELECT client_id, detail FROM outbox WHERE state='rejected' ORDER BY seq"
            )
            return [(str(a), str(b)) for a, b in rows]

    def flush(self, timeout: float = 30.0) -> bool:
        """Wait until everything recorded so far has been sent; False on timeout."""
        deadline = time.monotonic() + timeout
        while self.pending():
            if time.monotonic() >= deadline:
                return False
            self._wake.set()
            time.sleep(0.05)
        return True

    def close(self, timeout: float = 5.0) -> None:
        self.flush(timeout)
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout)
        with self._lock:
            self._db.close()

    def _next(self) -> list[tuple[int, str, str, str]]:
        with self._lock:
            rows = self._db.execute(
                "SELECT seq, kind, client_id, body FROM outbox WHERE state='pending' "
                "ORDER BY seq LIMIT ?",
                (self.batch,),
            ).fetchall()
        if not rows:
            return []
        if rows[0][1] == "end":
            return [rows[0]]
        run = []
        for row in rows:
            if row[1] != "experience":
                break
            run.append(row)
        return run

    def _mark(self, seqs: list[int], state: str, detail: str | None = None) -> None:
        with self._lock:
            self._db.executemany(
                "UPDATE outbox SET state=?, detail=? WHERE seq=?",
                [(state, detail, seq) for seq in seqs],
            )

    def _send(self, rows: list[tuple[int, str, str, str]]) -> None:
        if rows[0][1] == "end":
            body = json.loads(rows[0][3])
            self.client.end_episode(body["episode"], body["success"], body["score"])
        else:
            self.client.record_many([Experience.model_validate_json(r[3]) for r in rows])

    def _run(self) -> None:
        backoff = 0.1
        while not self._stop.is_set():
            rows = self._next()
            if not rows:
                self._wake.wait(0.5)
                self._wake.clear()
                continue
            seqs = [r[0] for r in rows]
            try:
                self._send(rows)
            except Unavailable as error:
                log.info("service unreachable (%s); %d items wait", error, self.pending())
                self._stop.wait(backoff)
                backoff = min(self.max_backoff, backoff * 2)
                continue
            except PhysMemError as error:
                if len(rows) > 1:
                    # One bad item must not hold back the rest: send them one by one.
                    for row in rows:
                        self._send_alone(row)
                    continue
                log.warning("service refused %s: %s", rows[0][2], error)
                self._mark(seqs, "rejected", f"{error.status}: {error.detail}")
                continue
            self._mark(seqs, "sent")
            backoff = 0.1

    def _send_alone(self, row: tuple[int, str, str, str]) -> None:
        try:
            self._send([row])
        except Unavailable:
            return  # stays pending; the main loop backs off
        except PhysMemError as error:
            self._mark([row[0]], "rejected", f"{error.status}: {error.detail}")
            return
        self._mark([row[0]], "sent")
