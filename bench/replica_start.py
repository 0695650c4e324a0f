"""Two replicas started at the same moment on a brand-new database, round after round.

    python -m bench.replica_start [--rounds 20] [--backend postgres|sqlite|both]

Each round makes a new empty database (PostgreSQL: a new database on the local server;
SQLite: a new file), starts two `physmem serve` processes at once on it, and waits for both
to answer /readyz. Writes bench/results/reliability-replicas.json.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from typing import Any

import httpx

from bench._faults import Process, fresh_postgres
from bench._server import save_results

ADMIN = "pm_replica_admin_" + "0" * 20


def _database(backend: str, folder: Path) -> AbstractContextManager[str]:
    if backend == "postgres":
        return fresh_postgres()
    return nullcontext(f"sqlite:///{folder / 'replicas.db'}")


def one_round(backend: str) -> dict[str, Any]:
    with (
        tempfile.TemporaryDirectory(prefix="pm-replicas-") as tmp,
        _database(backend, Path(tmp)) as url,
    ):
        started = time.perf_counter()
        env = {"PHYSMEM_DATA_DIR": str(Path(tmp) / "var")}
        pair = [Process(url, Path(tmp), ADMIN, env) for _ in range(2)]
        try:
            problems = [p.wait_ready(90) for p in pair]
            seconds = time.perf_counter() - started
            # Both answer as one service: a space made through one is read through the other.
            served = all(p is None for p in problems)
            if served:
                headers = {"Authorization": f"Bearer {ADMIN}"}
                made = httpx.post(
                    pair[0].url + "/v1/spaces",
                    headers=headers,
                    json={"name": "lab", "task": {"name": "lab"}},
                )
                read = httpx.get(pair[1].url + "/v1/spaces/lab", headers=headers)
                served = made.status_code == 201 and read.status_code == 200
        finally:
            for process in pair:
                process.stop()
    return {
        "both_up": all(p is None for p in problems),
        "one_service": served,
        "seconds": round(seconds, 2),
        "problems": [p for p in problems if p],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--backend", choices=["postgres", "sqlite", "both"], default="both")
    parser.add_argument("--out", default="bench/results/reliability-replicas.json")
    parser.add_argument(
        "--label", default="this branch", help="which code the servers ran, for the record"
    )
    args = parser.parse_args()
    backends = ["postgres", "sqlite"] if args.backend == "both" else [args.backend]
    results: dict[str, Any] = {"label": args.label, "rounds": args.rounds}
    for backend in backends:
        rounds = []
        for n in range(args.rounds):
            outcome = one_round(backend)
            rounds.append(outcome)
            print(f"{backend} round {n + 1}: {outcome}", flush=True)
        results[backend] = {
            "both_up": sum(r["both_up"] for r in rounds),
            "one_service": sum(r["one_service"] for r in rounds),
            "slowest_seconds": max(r["seconds"] for r in rounds),
            "rounds": rounds,
        }
    save_results(args.out, results)


if __name__ == "__main__":
    main()
