"""The parts task's table and learning curves: score and success per episode, over seeds,
with the paper's figures beside ours."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim_harness.ball.report import curves

# The paper's parts figures (its Figure 5): flat near 0 without memory; with full memory
# from -1 in the first episodes to 9.7 at the end.
PAPER = {"none": "~0", "physmem": "-1 -> 9.7"}
PAPER_LINES = {"No Memory": 0.0, "PhysMem, end": 9.7}
LABELS = {"none": "No Memory", "physmem": "PhysMem (full)"}


def _cells(results: Sequence[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for result in results:
        groups.setdefault((result["difficulty"], result["condition"]), []).append(result)
    return groups


def _spread(values: Sequence[float]) -> float:
    return statistics.stdev(values) if len(values) > 1 else 0.0


def parts_table(results: Sequence[dict[str, Any]]) -> str:
    rows = [
        "| tray | condition | seeds | success | mean score (paper) | score, first 5 "
        "| score, last 5 | episodes/s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (tray, condition), group in _cells(results).items():
        success = [r["success_rate"] for r in group]
        scores = [r["mean_score"] for r in group]
        per_seed = curves(group, "score")
        first = [statistics.fmean(c[:5]) for c in per_seed]
        last = [statistics.fmean(c[-5:]) for c in per_seed]
        paper = PAPER.get(condition, "-") if tray == "standard" else "-"
        rate = statistics.fmean(r["episodes_per_second"] or 0 for r in group)
        rows.append(
            f"| {tray} | {LABELS.get(condition, condition)} | {len(group)} "
            f"| {statistics.fmean(success):.0%} ±{_spread(success):.0%} "
            f"| {statistics.fmean(scores):.1f} ±{_spread(scores):.1f} ({paper}) "
            f"| {statistics.fmean(first):.1f} | {statistics.fmean(last):.1f} | {rate:.2f} |"
        )
    return "\n".join(rows)


def write_parts_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    """Score and success against episode: the mean over seeds with a band of one standard
    deviation, one line per tray and condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for (tray, condition), group in _cells(results).items():
        name = f"{LABELS.get(condition, condition)}, {tray}"
        for axis, key in zip(axes, ("score", "success"), strict=True):
            per_seed = curves(group, key)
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
    for label, score in PAPER_LINES.items():
        axes[0].axhline(score, color="#7f7f7f", linestyle=":", linewidth=1)
        axes[0].annotate(f"paper, {label}", (1, score), fontsize=7, va="bottom")
    axes[0].set(xlabel="episode", ylabel="score", title="Parts organization: score per episode")
    axes[1].set(xlabel="episode", ylabel="success", title="success per episode", ylim=(-0.05, 1.05))
    axes[0].legend(fontsize=8)
    figure.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}-learning.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return [path]
