"""Harness speed: episodes per second on one core, memory calls included.

    python -m bench.sim_speed [--episodes 200]

Medium boards, the `prior` planner, one worker: with no memory, with PhysMem (its service on
loopback: a context read per episode, a batched record, the episode end, a cycle every five
surprising episodes), and with the MuJoCo executor under PhysMem.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bench._server import save_results
from sim_harness.local_service import local_service
from sim_harness.runner import Cell, run_cell


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--out", default="bench/results/sim_speed.json")
    args = parser.parse_args()
    rows = []
    with local_service() as (url, key):
        for condition, executor, episodes in (
            ("none", "symbolic", args.episodes),
            ("physmem", "symbolic", args.episodes),
            ("physmem", "mujoco", max(20, args.episodes // 4)),
        ):
            result = run_cell(Cell("medium", condition, episodes, 11, url, key,
                                   executor=executor))  # fmt: skip
            row = {
                "condition": condition,
                "executor": executor,
                "episodes": episodes,
                "episodes_per_second": result["episodes_per_second"],
                "success_rate": result["success_rate"],
            }
            rows.append(row)
            print(json.dumps(row))
    save_results(Path(args.out), rows)


if __name__ == "__main__":
    main()
