"""Ingest: experiences a second, one per POST and in batches, on SQLite or PostgreSQL.

python -m bench.ingest [--count 20000] [--batch 500] [--database-url postgresql://...]
    [--principles 10000 --mix equality|realistic]  (served rules each experience is checked
    against for its resonance; the shapes: bench/rule_mix.py)
    [--outcomes coin|failure]  (coin: a third of the inserts work, so every principle, all of
    them AVOIDs, is contradicted a third of the time it speaks and is demoted as its window
    fills with contradictions, as the physics changing under all of them at once would do;
    failure: every insert fails, as the principles say, the steady state of rules that hold)
"""

from __future__ import annotations

import argparse
import json
import random
import time
from pathlib import Path
from typing import Any

import httpx

from bench._server import save_results, service
from bench.rule_mix import MIXES, principles, state


def _items(prefix: str, n: int, mix: str | None, outcomes: str = "coin") -> list[dict[str, Any]]:
    rng = random.Random(prefix)
    return [
        {
            "client_id": f"{prefix}-{i}",
            "episode": str(i // 20),
            "step": i % 20,
            "action": {"type": "insert"},
            "outcome": {"success": outcomes == "coin" and i % 3 == 0},
            "symbolic_state": state(rng)
            if mix == "realistic"
            else {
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
    parser.add_argument("--principles", type=int, default=0, help="imported before timing")
    parser.add_argument("--mix", default="equality", choices=MIXES)
    parser.add_argument("--outcomes", default="coin", choices=("coin", "failure"))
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
        rules = principles(args.principles, args.mix) if args.principles else []
        for start in range(0, len(rules), 5000):
            client.post(
                "/v1/spaces/ingest/import", json={"principles": rules[start : start + 5000]}
            ).raise_for_status()
        single = _items("s", args.single, args.mix, args.outcomes)
        started = time.perf_counter()
        for item in single:
            client.post("/v1/spaces/ingest/experiences", json=item).raise_for_status()
        single_rate = len(single) / (time.perf_counter() - started)
        batched = _items("b", args.count, args.mix, args.outcomes)
        started = time.perf_counter()
        for start in range(0, len(batched), args.batch):
            client.post(
                "/v1/spaces/ingest/experiences",
                json={"experiences": batched[start : start + args.batch]},
            ).raise_for_status()
        batch_rate = len(batched) / (time.perf_counter() - started)
    result = {
        "database": "postgresql" if args.database_url else "sqlite",
        "principles": args.principles,
        "mix": args.mix,
        "outcomes": args.outcomes,
        "single_per_s": round(single_rate, 1),
        "batched_per_s": round(batch_rate, 1),
        "batch": args.batch,
        "count": args.count,
    }
    print(json.dumps(result))
    out = Path(args.out)
    previous = json.loads(out.read_text()) if out.exists() else []
    same = ("database", "principles", "mix", "outcomes")
    defaults = ("", 0, "equality", "coin")
    kept = [
        r
        for r in previous
        if any(r.get(k, d) != result[k] for k, d in zip(same, defaults, strict=True))
    ]
    save_results(out, [*kept, result])


if __name__ == "__main__":
    main()
