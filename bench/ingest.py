"""Ingest: experiences a second, one per POST and in batches, on SQLite or PostgreSQL.

python -m bench.ingest [--count 20000] [--batch 500] [--database-url postgresql://...]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import httpx

from bench._server import save_results, service


def _items(prefix: str, n: int) -> list[dict[str, Any]]:
    return [
        {
            "client_id": f"{prefix}-{i}",
            "episode": str(i // 20),
            "step": i % 20,
            "action": {"type": "insert"},
            "outcome": {"success": i % 3 == 0},
            "symbolic_state": {
                "action_type": "insert",
                "slot": i % 50,
                "target_blocked_by_colors": ["red"] if i % 4 else [],
            },
        }
        for i in range(n)
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=20000)
    parser.add_argument("--single", type=int, default=2000)
    parser.add_argument("--batch", type=int, default=500)
    parser.add_argument("--database-url")
    parser.add_argument("--out", default="bench/results/ingest.json")
    args = parser.parse_args()
    with (
        service(database_url=args.database_url, env={"PHYSMEM_SCHEDULER": "false"}) as (
            url,
            key,
            _,
        ),
        httpx.Client(
            base_url=url, headers={"Authorization": f"Bearer {key}"}, timeout=120
        ) as client,
    ):
        client.post(
            "/v1/spaces",
            json={"name": "ingest", "task": {"name": "ingest"}, "config": {"n_max": 10**7}},
        ).raise_for_status()
        single = _items("s", args.single)
        started = time.perf_counter()
        for item in single:
            client.post("/v1/spaces/ingest/experiences", json=item).raise_for_status()
        single_rate = len(single) / (time.perf_counter() - started)
        batched = _items("b", args.count)
        started = time.perf_counter()
        for start in range(0, len(batched), args.batch):
            client.post(
                "/v1/spaces/ingest/experiences",
                json={"experiences": batched[start : start + args.batch]},
            ).raise_for_status()
        batch_rate = len(batched) / (time.perf_counter() - started)
    result = {
        "database": "postgresql" if args.database_url else "sqlite",
        "single_per_s": round(single_rate, 1),
        "batched_per_s": round(batch_rate, 1),
        "batch": args.batch,
        "count": args.count,
    }
    print(json.dumps(result))
    out = Path(args.out)
    previous = json.loads(out.read_text()) if out.exists() else []
    save_results(out, [r for r in previous if r["database"] != result["database"]] + [result])


if __name__ == "__main__":
    main()
