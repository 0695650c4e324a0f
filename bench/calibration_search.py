"""How the `prior` planner's calibration was chosen (sim_harness/README.md, "Calibration").

    python -m bench.calibration_search [--episodes 100] [--seeds 1,2]

For each candidate parameter set, every episode of every difficulty is played once without a
step limit (up to a cap), with no memory and with the task's true laws served in process as
the service serves them. The planner does not read how many steps are left, so an episode's
play does not depend on its limit until the limit is reached: it succeeds under a limit
exactly when it was solved within it. That gives the success rate of every candidate limit
from one play. The chosen set is the default of `PriorParams`; the chosen limit is
`Episode.step_limit`.
"""

from __future__ import annotations

import argparse
import random
import statistics
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from bench._server import save_results
from sim_harness.bricks.env import BrickInsertionEnv
from sim_harness.bricks.generator import DIFFICULTIES, Episode, generate
from sim_harness.memory import ORACLE_RULES, InProcessRules, Memory
from sim_harness.planners.prior import PriorParams, PriorPlanner
from sim_harness.runner import episode_seed

CAP = 400  # steps; an episode not solved by then counts as never solved
PAPER = {"easy": 0.83, "medium": 0.53, "hard": 0.28}
# What was tried: the previous calibration (keep_removed 0.08 reproduces it, with the old
# notice_lying 0.3), and the changes to its decision errors considered.
CANDIDATES: dict[str, dict[str, float]] = {
    "previous": {"notice_lying": 0.3, "keep_removed": 0.08},
    "keep_removed=2": {"notice_lying": 0.3, "keep_removed": 2.0},
    "keep_removed=2, retry_failed=0.9": {
        "notice_lying": 0.3,
        "keep_removed": 2.0,
        "retry_failed": 0.9,
    },
    "keep_removed=3, notice_lying=0.2, retry_failed=0.85": {
        "notice_lying": 0.2,
        "keep_removed": 3.0,
        "retry_failed": 0.85,
    },
    "keep_removed=2, notice_lying=0.15 (chosen)": {"notice_lying": 0.15, "keep_removed": 2.0},
}
Limit = Callable[[int, int], int]  # (oracle steps, bricks) -> steps allowed
LIMITS: dict[str, Limit] = {
    "oracle + 10": lambda o, n: o + 10,
    "oracle + 20": lambda o, n: o + 20,
    "2 x oracle + 10": lambda o, n: 2 * o + 10,
    "3 x oracle": lambda o, n: 3 * o,
    "3 x oracle + 4": lambda o, n: 3 * o + 4,
    "oracle + 4 per brick": lambda o, n: o + 4 * n,
    "2 x oracle + 2 per brick": lambda o, n: 2 * o + 2 * n,
    "4 x oracle": lambda o, n: 4 * o,
    "4 x oracle + 2 (chosen)": lambda o, n: 4 * o + 2,
    "5 x oracle": lambda o, n: 5 * o,
}


@dataclass(frozen=True)
class _Capped:
    """An episode whose step limit is the search's cap."""

    episode: Episode

    def __getattr__(self, name: str) -> Any:
        return getattr(self.episode, name)

    @property
    def step_limit(self) -> int:
        return CAP


def _plays(
    params: PriorParams, memory: Memory, difficulty: str, episodes: list[Episode]
) -> list[int | None]:
    """The step at which each episode was solved, or None (declared done, or past the cap)."""
    env = BrickInsertionEnv(difficulty)
    planner = PriorPlanner(params)
    solved: list[int | None] = []
    for episode in episodes:
        _, info = env.reset(options={"episode": _Capped(episode)})
        rng = random.Random(episode.seed * 7 + 1)  # as the runner seeds it
        history: list[tuple[str, bool]] = []
        while True:
            choice = planner.choose(info["candidates"], history, memory, rng)
            _, _, terminated, truncated, info = env.step(choice.text)
            history.append((info["action"], info["error_code"] == 0 and info["progress"]))
            if terminated or truncated:
                solved.append(len(history) if info["success"] else None)
                break
    return solved


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seeds", default="1,2")
    parser.add_argument("--out", default="bench/results/calibration_search.json")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    boards = {
        d: [generate(episode_seed(s, i), d) for s in seeds for i in range(args.episodes)]
        for d in DIFFICULTIES
    }
    memories: dict[str, Memory] = {"none": Memory(), "oracle-rules": InProcessRules(ORACLE_RULES)}
    rows = []
    for name, values in CANDIDATES.items():
        params = replace(PriorParams(), **values)
        plays = {
            (d, m): _plays(params, memory, d, boards[d])
            for d in DIFFICULTIES
            for m, memory in memories.items()
        }
        for limit_name, limit in LIMITS.items():
            rates = {
                f"{d} {m}": round(
                    statistics.fmean(
                        s is not None and s <= limit(e.oracle_steps, len(e.board.colors))
                        for s, e in zip(plays[(d, m)], boards[d], strict=True)
                    ),
                    3,
                )
                for d in DIFFICULTIES
                for m in memories
            }
            off = max(abs(rates[f"{d} none"] - p) for d, p in PAPER.items())
            rows.append({"params": name, "limit": limit_name, **rates, "worst_gap": round(off, 3)})
            print(rows[-1])
    save_results(Path(args.out), {"seeds": seeds, "episodes": args.episodes, "rows": rows})


if __name__ == "__main__":
    main()
