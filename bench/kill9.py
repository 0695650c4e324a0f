"""kill -9 of a server while eight writers post experiences, some with keyframes.

    python -m bench.kill9 [--rounds 5] [--backend postgres|sqlite|both]

Each round: a new database, a server, eight writers (single POSTs and batches of two or three,
every fifth experience with an inline image); once 400 writes are acknowledged the server is
killed with SIGKILL, started again, and everything is counted: acknowledged experiences that
are missing, duplicates, stored keyframes that no longer load, and whether resending every
attempted write stores each exactly once. Writes bench/results/reliability-kill9.json.
"""

from __future__ import annotations

import argparse
import base64
import io
import tempfile
import threading
import time
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import Any

import httpx
from PIL import Image

from bench._faults import Process, fresh_postgres
from bench._server import save_results

ADMIN = "pm_kill9_admin_" + "0" * 20
HEADERS = {"Authorization": f"Bearer {ADMIN}"}
WRITERS = 8


def _image(n: int) -> str:
    buffer = io.BytesIO()
    Image.new("RGB", (8, 8), (n % 256, (n * 7) % 256, (n * 13) % 256)).save(buffer, "PNG")
    return base64.b64encode(buffer.getvalue()).decode()


def _item(writer: int, n: int) -> dict[str, Any]:
    item: dict[str, Any] = {
        "client_id": f"w{writer}-{n}",
        "episode": f"w{writer}",
        "step": n,
        "action": {"type": "insert"},
        "outcome": {"success": n % 3 == 0},
        "symbolic_state": {"slot": n % 7, "blocked": n % 2 == 0},
    }
    if n % 5 == 0:
        # Writers share images, so files are shared between experiences.
        item["observation"] = {"keyframes": [{"role": "before", "data": _image(n // 5 % 40)}]}
    return item


class _Ledger:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.attempted: dict[str, dict[str, Any]] = {}
        self.acked: set[str] = set()
        self.server_errors = 0


def _write(base: str, writer: int, stop: threading.Event, ledger: _Ledger) -> None:
    with httpx.Client(base_url=base, headers=HEADERS, timeout=5) as client:
        n = 0
        while not stop.is_set() and n < 5000:
            items = [_item(writer, n + i) for i in range(1 + n % 3)]
            n += len(items)
            with ledger.lock:
                ledger.attempted.update({i["client_id"]: i for i in items})
            body = items[0] if len(items) == 1 else {"experiences": items}
            try:
                answer = client.post("/v1/spaces/lab/experiences", json=body)
            except httpx.HTTPError:
                return  # the server is gone
            with ledger.lock:
                if answer.status_code in (200, 201):
                    ledger.acked.update(i["client_id"] for i in items)
                elif answer.status_code >= 500:
                    ledger.server_errors += 1


def _stored(client: httpx.Client) -> list[dict[str, Any]]:
    found: list[dict[str, Any]] = []
    cursor = None
    while True:
        params: dict[str, Any] = {"limit": 500, **({"cursor": cursor} if cursor else {})}
        page = client.get("/v1/spaces/lab/experiences", params=params).json()
        found += page["items"]
        if (cursor := page["next_cursor"]) is None:
            return found


def _database(backend: str, folder: Path) -> AbstractContextManager[str]:
    if backend == "postgres":
        return fresh_postgres()
    return nullcontext(f"sqlite:///{folder / 'kill9.db'}")


def one_round(backend: str) -> dict[str, Any]:
    with (
        tempfile.TemporaryDirectory(prefix="pm-kill9-") as tmp,
        _database(backend, Path(tmp)) as url,
    ):
        env = {"PHYSMEM_DATA_DIR": str(Path(tmp) / "var"), "PHYSMEM_RATE_LIMIT_PER_SECOND": "0"}
        server = Process(url, Path(tmp), ADMIN, env)
        assert server.wait_ready(90) is None, server.log.read_text()[-2000:]
        httpx.post(
            server.url + "/v1/spaces",
            headers=HEADERS,
            json={"name": "lab", "task": {"name": "lab"}},
        ).raise_for_status()
        ledger, stop = _Ledger(), threading.Event()
        threads = [
            threading.Thread(target=_write, args=(server.url, w, stop, ledger))
            for w in range(WRITERS)
        ]
        for thread in threads:
            thread.start()
        while len(ledger.acked) < 400 and any(t.is_alive() for t in threads):
            time.sleep(0.02)
        server.kill()
        stop.set()
        for thread in threads:
            thread.join(10)
        again = Process(url, Path(tmp), ADMIN, env)
        try:
            assert again.wait_ready(90) is None, again.log.read_text()[-2000:]
            with httpx.Client(base_url=again.url, headers=HEADERS, timeout=30) as client:
                stored = _stored(client)
                ids = [e["client_id"] for e in stored]
                frames = [f["uri"] for e in stored for f in e["observation"].get("keyframes", [])]
                unreadable = sum(1 for uri in set(frames) if client.get(uri).status_code != 200)
                attempted = list(ledger.attempted.values())
                for start in range(0, len(attempted), 200):
                    resent = client.post(
                        "/v1/spaces/lab/experiences",
                        json={"experiences": attempted[start : start + 200]},
                    )
                    resent.raise_for_status()
                total = client.get("/v1/spaces/lab/stats").json()["tiers"]["experiences"]
        finally:
            again.stop()
    return {
        "acknowledged": len(ledger.acked),
        "attempted": len(ledger.attempted),
        "stored_after_restart": len(ids),
        "lost": len(ledger.acked - set(ids)),
        "duplicates": len(ids) - len(set(ids)),
        "keyframes_stored": len(set(frames)),
        "keyframes_unreadable": unreadable,
        "server_errors_before_kill": ledger.server_errors,
        "resend_stored_each_once": total == len(ledger.attempted),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--backend", choices=["postgres", "sqlite", "both"], default="both")
    parser.add_argument("--out", default="bench/results/reliability-kill9.json")
    parser.add_argument(
        "--label", default="this branch", help="which code the servers ran, for the record"
    )
    args = parser.parse_args()
    backends = ["postgres", "sqlite"] if args.backend == "both" else [args.backend]
    results: dict[str, Any] = {"label": args.label, "rounds": args.rounds, "writers": WRITERS}
    for backend in backends:
        rounds = []
        for n in range(args.rounds):
            outcome = one_round(backend)
            rounds.append(outcome)
            print(f"{backend} round {n + 1}: {outcome}", flush=True)
        results[backend] = {
            "acknowledged": sum(r["acknowledged"] for r in rounds),
            "lost": sum(r["lost"] for r in rounds),
            "duplicates": sum(r["duplicates"] for r in rounds),
            "keyframes_unreadable": sum(r["keyframes_unreadable"] for r in rounds),
            "server_errors_before_kill": sum(r["server_errors_before_kill"] for r in rounds),
            "resend_stored_each_once": all(r["resend_stored_each_once"] for r in rounds),
            "rounds": rounds,
        }
    save_results(args.out, results)


if __name__ == "__main__":
    main()
