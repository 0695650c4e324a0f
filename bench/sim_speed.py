"""Harness speed: episodes per second on one core, memory calls included.

    python -m bench.sim_speed [--episodes 200]

Medium boards, the `prior` planner, one worker: with no memory, with PhysMem (its service on
loopback: a context read per distinct candidate state of an episode, a batched record, the
episode end, a cycle every five surprising episodes), and with the MuJoCo executor under
PhysMem. Besides the wall-clock rate it reports the rate the harness and its service would
reach sharing one core: episodes over the processor time both spent (which other work on the
machine does not change).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from bench._server import save_results
from sim_harness.local_service import local_service
from sim_harness.runner import Cell, run_cell


def _children_seconds() -> float:
    """Processor time of this process's children (the service) so far."""
    ticks = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for listing in Path("/proc/self/task").glob("*/children"):
        for pid in listing.read_text().split():
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / ticks  # utime, stime
    return total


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
            mine, theirs = time.process_time(), _children_seconds()
            result = run_cell(Cell("medium", condition, episodes, 11, url, key,
                                   executor=executor))  # fmt: skip
            spent = time.process_time() - mine + _children_seconds() - theirs
            row = {
                "condition": condition,
                "executor": executor,
                "episodes": episodes,
                "episodes_per_second": result["episodes_per_second"],
                "episodes_per_cpu_second": round(episodes / spent, 2),
                "context_reads_per_episode": result.get("context_reads_per_episode"),
                "load_average": round(os.getloadavg()[0], 2),
                "success_rate": result["success_rate"],
            }
            rows.append(row)
            print(json.dumps(row))
    save_results(Path(args.out), rows)


if __name__ == "__main__":
    main()
