"""One consolidation cycle at 500, 3,000 and 10,000 experiences (induction drafter).

    python -m bench.consolidation [--sizes 500,3000,10000] [--repeat 3] [--embedder minilm]
                                  [--readings]

In-process on a temporary SQLite database; the cycle's report splits read, decide and write.
The drafter is `induction`, so no language-model time is in these figures (with the `openai`
drafter a report's `llm_ms` gives the model's share separately). With `minilm` the first cycle
embeds every distinct state and stores the vectors; later cycles reuse them. With --readings
every state also carries a continuous `reading` (a uniform number with four decimals), as a
robot's position or progress would, so that nearly every state is distinct.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from bench._server import migrated_settings, save_results
from service.app import create_app
from service.db.engine import build_engine
from service.db.session import Database
from service.operations.consolidation import run_cycle

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.synthetic import World

KEY = "pm_bench_" + "k" * 20


def cycle(size: int, repeat: int, embedder: str, readings: bool = False) -> dict[str, Any]:
    with migrated_settings(KEY) as settings:
        world = World(seed=1)
        rng = random.Random(7)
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
                if readings:
                    for item in items:
                        reading = round(rng.random(), 4)
                        item["symbolic_state"] = {**item["symbolic_state"], "reading": reading}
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
        "readings": readings,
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
    parser.add_argument("--readings", action="store_true", help="a continuous reading per state")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    rows = []
    for size in args.sizes.split(","):
        rows.append(cycle(int(size), args.repeat, args.embedder, args.readings))
        print(json.dumps(rows[-1]), flush=True)
    suffix = ("" if args.embedder == "hashing" else f"-{args.embedder}") + (
        "-readings" if args.readings else ""
    )
    out = Path(args.out or f"bench/results/consolidation{suffix}.json")
    save_results(out, rows)


if __name__ == "__main__":
    main()
