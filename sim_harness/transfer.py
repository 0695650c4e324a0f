"""The transfer table (the paper's Table 2): prior knowledge and test-time adaptation on each
task's out-of-distribution level, as the four memory conditions that cross them:

- no prior, no adaptation: ``none``;
- adaptation alone: ``physmem``, memory from scratch on the new level;
- prior alone: ``transfer``, the principles of an in-distribution run served as they came;
- both: ``transfer-adapt``, the same principles with the loop running on them.

Each column is one task's level; each cell is the mean over seeds with the seed spread (one
standard deviation), the paper's figure beside it.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sim_harness.scored import spread

# (condition, has prior, adapts), in the paper's row order.
ROWS = (
    ("none", False, False),
    ("physmem", False, True),
    ("transfer", True, False),
    ("transfer-adapt", True, True),
)
# The paper's Table 2 per task: (score, success out of 10) for each row.
PAPER: Mapping[str, Mapping[str, tuple[float, int]]] = {
    "parts": {
        "none": (-0.6, 0),
        "physmem": (3.3, 1),
        "transfer": (6.9, 3),
        "transfer-adapt": (8.3, 4),
    },
    "ball": {
        "none": (1.6, 1),
        "physmem": (5.5, 2),
        "transfer": (2.9, 1),
        "transfer-adapt": (7.1, 4),
    },
    "stack": {
        "none": (6.7, 4),
        "physmem": (8.3, 7),
        "transfer": (9.2, 8),
        "transfer-adapt": (12.3, 9),
    },
}


def _columns(results: Sequence[dict[str, Any]]) -> list[tuple[str, str]]:
    """(task, level) of every column, in the order the results first name them."""
    seen: dict[tuple[str, str], None] = {}
    for result in results:
        seen.setdefault((result["task"], result["difficulty"]), None)
    return list(seen)


def _cell(results: Sequence[dict[str, Any]], task: str, level: str, condition: str) -> str:
    group = [
        r
        for r in results
        if r["task"] == task and r["difficulty"] == level and r["condition"] == condition
    ]
    if not group:
        return "-"
    scores = [float(r["mean_score"]) for r in group]
    success = [float(r["success_rate"]) for r in group]
    ours = (
        f"{statistics.fmean(scores):.1f} ±{spread(scores):.1f}, "
        f"{statistics.fmean(success):.0%} ±{spread(success):.0%}"
    )
    paper = PAPER.get(task, {}).get(condition)
    return ours + (f" ({paper[0]}, {paper[1]}/10)" if paper else "")


def transfer_table(results: Sequence[dict[str, Any]]) -> str:
    """The table in Markdown: one row per condition, one column per task's level, each cell
    "score ±spread, success ±spread (paper score, paper successes of 10)"."""
    columns = _columns(results)
    seeds = sorted({int(r["seed"]) for r in results})

    def counted(task: str, level: str) -> int:
        return len({r["seed"] for r in results if r["task"] == task and r["difficulty"] == level})

    head = " | ".join(f"{task}, {level} ({counted(task, level)} seeds)" for task, level in columns)
    lines = [
        f"| prior | adapt | condition | {head} |",
        "| --- | --- | --- |" + " --- |" * len(columns),
    ]
    for condition, prior, adapt in ROWS:
        cells = " | ".join(_cell(results, task, level, condition) for task, level in columns)
        mark = {True: "yes", False: "no"}
        lines.append(f"| {mark[prior]} | {mark[adapt]} | {condition} | {cells} |")
    lines.append("")
    lines.append(
        "Mean episode score and success over the seeds of each column (seeds "
        f"{', '.join(map(str, seeds))}), ± one standard deviation across seeds; the paper's "
        "Table 2 (10 trials a cell) in brackets."
    )
    return "\n".join(lines)


def write_transfer_plot(results: Sequence[dict[str, Any]], path: Path) -> Path:
    """Mean score per condition for each column, with the seed spread as error bars and the
    paper's score as a hollow marker."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    columns = _columns(results)
    figure, axes = plt.subplots(1, len(columns), figsize=(3.2 * len(columns), 3.6), squeeze=False)
    colours = ("#9e9e9e", "#4c72b0", "#dd8452", "#55a868")
    for axis, (task, level) in zip(axes[0], columns, strict=True):
        for x, ((condition, _, _), colour) in enumerate(zip(ROWS, colours, strict=True)):
            scores = [
                float(r["mean_score"])
                for r in results
                if r["task"] == task and r["difficulty"] == level and r["condition"] == condition
            ]
            if scores:
                axis.bar(x, statistics.fmean(scores), yerr=spread(scores), color=colour, capsize=3)
            paper = PAPER.get(task, {}).get(condition)
            if paper:
                axis.plot(x, paper[0], marker="o", markerfacecolor="none", color="black")
        axis.set_xticks(range(len(ROWS)), [c for c, _, _ in ROWS], rotation=30, fontsize=7)
        axis.set_title(f"{task}, {level}", fontsize=9)
        axis.axhline(0, color="black", linewidth=0.6)
    axes[0][0].set_ylabel("mean score (o: paper)")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
