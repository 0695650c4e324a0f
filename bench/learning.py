"""What the loop learns on the synthetic task, against the promotion evidence bound.

    python -m bench.learning [--z 0,1.0,1.28,1.64] [--seeds 12] [--episodes 40]

For each z (`promote_evidence_z`) and seed: the episode at which each hidden rule is first
served as a principle, and how many served principles are false (right less than 95% of the
time on the world's own distribution). In-process, temporary SQLite.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient

from bench._server import migrated_settings, save_results
from service.app import create_app

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.conftest import Api
from tests.synthetic import World, play, served_principles, truth

KEY = "pm_bench_" + "k" * 20
BLOCKED = json.dumps({"key": "target_blocked_by_colors", "op": "nonempty"})
LYING = json.dumps({"key": "lying", "op": "eq", "value": True})


def run(z: float, seed: int, episodes: int) -> dict[str, Any]:
    with migrated_settings(KEY) as settings, TestClient(create_app(settings)) as client:
        api = Api(client, KEY)
        api.space("syn", promote_evidence_z=z)
        world = World(seed=seed)
        learned: dict[str, int] = {}
        false: set[str] = set()
        for episode in range(episodes):
            play(api, "syn", world, episode)
            for rule in served_principles(api, "syn"):
                learned.setdefault(json.dumps(rule["when"]), episode)
                if truth(rule) < 0.95:
                    false.add(rule["statement"])
    return {
        "seed": seed,
        "blocked": learned.get(BLOCKED),
        "lying": learned.get(LYING),
        "false": len(false),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--z", default="0,1.0,1.28,1.64")
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--out", default="bench/results/learning.json")
    args = parser.parse_args()
    rows = []
    for z in (float(v) for v in args.z.split(",")):
        runs = [run(z, seed, args.episodes) for seed in range(args.seeds)]

        def median(name: str, runs: list[dict[str, Any]] = runs) -> float | None:
            seen = [r[name] for r in runs if r[name] is not None]
            return statistics.median(seen) if seen else None

        row = {
            "z": z,
            "false_principles": sum(r["false"] for r in runs),
            "blocked_median": median("blocked"),
            "lying_median": median("lying"),
            "never_learned": sum(1 for r in runs for k in ("blocked", "lying") if r[k] is None),
            "runs": runs,
        }
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "runs"}))
    save_results(Path(args.out), rows)


if __name__ == "__main__":
    main()
