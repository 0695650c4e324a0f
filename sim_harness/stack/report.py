"""The stacking task's table and learning curves: score and success per episode, over seeds,
with the paper's stacking figures beside ours."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# The paper's only stacking figures given as numbers (its Table 2, unseen stones): no prior
# and no adaptation (no memory) 6.7 and 4/10; adaptation alone (memory from scratch) 8.3, 7/10.
PAPER = {"none": (6.7, 0.4), "physmem": (8.3, 0.7)}
LABELS = {"none": "No Memory", "physmem": "PhysMem (full)"}


def _cells(results: Sequence[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for result in results:
        groups.setdefault((result["difficulty"], result["condition"]), []).append(result)
    return groups


def _spread(values: Sequence[float]) -> float:
    return statistics.stdev(values) if len(values) > 1 else 0.0


def _curves(group: Sequence[dict[str, Any]], key: str) -> list[list[float]]:
    return [[float(e[key] or 0) for e in result["curve"]] for result in group]


def stack_table(results: Sequence[dict[str, Any]]) -> str:
    rows = [
        "| stones | condition | seeds | success (paper) | mean score (paper) | score, first 5 "
        "| score, last 5 | episodes/s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (stones, condition), group in _cells(results).items():
        success = [r["success_rate"] for r in group]
        scores = [r["mean_score"] for r in group]
        per_seed = _curves(group, "score")
        first = [statistics.fmean(c[:5]) for c in per_seed]
        last = [statistics.fmean(c[-5:]) for c in per_seed]
        paper = PAPER.get(condition)
        score_paper = "-" if paper is None else f"{paper[0]}"
        success_paper = "-" if paper is None else f"{paper[1]:.0%}"
        rate = statistics.fmean(r["episodes_per_second"] or 0 for r in group)
        rows.append(
            f"| {stones} | {LABELS.get(condition, condition)} | {len(group)} "
            f"| {statistics.fmean(success):.0%} ±{_spread(success):.0%} ({success_paper}) "
            f"| {statistics.fmean(scores):.1f} ±{_spread(scores):.1f} ({score_paper}) "
            f"| {statistics.fmean(first):.1f} | {statistics.fmean(last):.1f} | {rate:.2f} |"
        )
    return "\n".join(rows)


def write_stack_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    """Score and success against episode, the mean over seeds with a band of one standard
    deviation, one line per stone set and condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for (stones, condition), group in _cells(results).items():
        name = f"{LABELS.get(condition, condition)}, {stones}"
        for axis, key in zip(axes, ("score", "success"), strict=True):
            per_seed = _curves(group, key)
            length = min(len(c) for c in per_seed)
            xs = list(range(1, length + 1))
            means = [statistics.fmean(c[i] for c in per_seed) for i in range(length)]
            spread = [_spread([c[i] for c in per_seed]) for i in range(length)]
            (line,) = axis.plot(xs, means, label=name, linewidth=1.8)
            axis.fill_between(
                xs,
                [m - s for m, s in zip(means, spread, strict=True)],
                [m + s for m, s in zip(means, spread, strict=True)],
                color=line.get_color(),
                alpha=0.18,
                linewidth=0,
            )
    for condition, (score, _) in PAPER.items():
        axes[0].axhline(score, color="#7f7f7f", linestyle=":", linewidth=1)
        axes[0].annotate(f"paper, {LABELS[condition]}", (1, score), fontsize=7, va="bottom")
    axes[0].set(xlabel="episode", ylabel="score", title="Balanced stacking: score per episode")
    axes[1].set(xlabel="episode", ylabel="success", title="success per episode", ylim=(-0.05, 1.05))
    axes[0].legend(fontsize=8)
    figure.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}-learning.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return [path]
