"""One consolidation cycle at 500, 3,000 and 10,000 experiences (induction drafter).

    python -m bench.consolidation [--sizes 500,3000,10000] [--repeat 3] [--embedder minilm]

In-process on a temporary SQLite database; the cycle's report splits read, decide and write.
The drafter is `induction`, so no language-model time is in these figures (with the `openai`
drafter a report's `llm_ms` gives the model's share separately). With `minilm` the first cycle
embeds every distinct state and stores the vectors; later cycles reuse them.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from bench._server import migrated_settings
from service.app import create_app
from service.db.engine import build_engine
from service.db.session import Database
from service.operations.consolidation import run_cycle

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.synthetic import World

KEY = "pm_bench_" + "k" * 20


def cycle(size: int, repeat: int, embedder: str) -> dict[str, Any]:
    with migrated_settings(KEY) as settings:
        world = World(seed=1)
        with TestClient(create_app(settings)) as client:
            headers = {"Authorization": f"Bearer {KEY}"}
            client.post(
                "/v1/spaces",
                headers=headers,
                json={
                    "name": "c",
                    "task": {"name": "c"},
                    "config": {"n_max": size * 2, "embedder": embedder},
                },
            )
            made = 0
            episode = 0
            while made < size:
                items = world.episode(episode, steps=min(20, size - made))
                client.post(
                    "/v1/spaces/c/experiences", headers=headers, json={"experiences": items}
                )
                made += len(items)
                episode += 1
        database = Database(build_engine(settings))
        runs = []
        for _ in range(repeat):
            report = run_cycle(database, "c", "bench")
            runs.append(report)
        database.dispose()
    first = runs[0]
    return {
        "embedder": embedder,
        "experiences": size,
        "embedded_first_cycle": first.details.get("embedded"),
        "first_cycle_ms": round(first.duration_ms, 1),
        "read_ms": first.details["read_ms"],
        "decide_ms": first.details["think_ms"],
        "write_ms": first.details["write_ms"],
        "clusters": first.clusters,
        "drafted": first.drafted,
        "later_cycle_ms_median": round(statistics.median(r.duration_ms for r in runs[1:]), 1)
        if len(runs) > 1
        else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="500,3000,10000")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--embedder", default="hashing", choices=["hashing", "minilm"])
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    rows = [cycle(int(s), args.repeat, args.embedder) for s in args.sizes.split(",")]
    for row in rows:
        print(json.dumps(row))
    suffix = "" if args.embedder == "hashing" else f"-{args.embedder}"
    out = Path(args.out or f"bench/results/consolidation{suffix}.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
