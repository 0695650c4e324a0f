"""One consolidation per space at a time.

On SQLite a thread lock and a file lock (several processes may share one SQLite file); on
PostgreSQL a session advisory lock, so several replicas never run a space's cycle twice.
"""

from __future__ import annotations

import fcntl
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from sqlalchemy import Engine, text

ADVISORY_NAMESPACE = 0x504D  # "PM"


class SpaceLocks:
    def __init__(self, engine: Engine, lock_dir: Path) -> None:
        self._engine = engine
        self._lock_dir = lock_dir
        self._threads: dict[int, threading.Lock] = {}
        self._guard = threading.Lock()

    @contextmanager
    def hold(self, space_id: int, wait: float = 0.0) -> Iterator[bool]:
        """Yields True while holding the space's lock, or False if it was not had in time."""
        if self._engine.dialect.name == "postgresql":
            with self._advisory(space_id, wait) as held:
                yield held
        else:
            with self._local(space_id, wait) as held:
                yield held

    def _thread_lock(self, space_id: int) -> threading.Lock:
        with self._guard:
            return self._threads.setdefault(space_id, threading.Lock())

    @contextmanager
    def _local(self, space_id: int, wait: float) -> Iterator[bool]:
        lock = self._thread_lock(space_id)
        acquired = lock.acquire(timeout=wait) if wait > 0 else lock.acquire(blocking=False)
        if not acquired:
            yield False
            return
        try:
            self._lock_dir.mkdir(parents=True, exist_ok=True)
            with (self._lock_dir / f"consolidate-{space_id}.lock").open("w") as handle:
                deadline = time.monotonic() + wait
                while True:
                    try:
                        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                        break
                    except BlockingIOError:
                        if time.monotonic() >= deadline:
                            yield False
                            return
                        time.sleep(0.05)
                try:
                    yield True
                finally:
                    fcntl.flock(handle, fcntl.LOCK_UN)
        finally:
            lock.release()

    @contextmanager
    def _advisory(self, space_id: int, wait: float) -> Iterator[bool]:
        deadline = time.monotonic() + wait
        with self._engine.connect() as connection:
            while True:
                got = connection.execute(
                    text("SELECT pg_try_advisory_lock(:ns, :id)"),
                    {"ns": ADVISORY_NAMESPACE, "id": space_id},
                ).scalar()
                connection.commit()
                if got or time.monotonic() >= deadline:
                    break
                time.sleep(0.05)
            if not got:
                yield False
                return
            try:
                yield True
            finally:
                connection.execute(
                    text("SELECT pg_advisory_unlock(:ns, :id)"),
                    {"ns": ADVISORY_NAMESPACE, "id": space_id},
                )
                connection.commit()
