"""Tables and learning curves for the scored tasks (ball, parts, stack): score and success per
episode over seeds, the paper's figures beside ours. Each task names its level (ball, tray,
stones), its paper figures and its title; the rest is shared."""

from __future__ import annotations

import statistics
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

LABELS = {
    "none": "No Memory",
    "physmem": "PhysMem (full)",
    "physmem-50": "PhysMem, 50% of experience",
    "physmem-25": "PhysMem, 25% of experience",
    "transfer": "Prior only",
    "transfer-adapt": "Prior + adaptation",
}
# The paper's colours for experience utilisation (its Figure 5), and two more for the transfers.
COLOURS = {
    "none": "#8c8c8c",
    "physmem-25": "#d4a017",
    "physmem-50": "#55a868",
    "physmem": "#4c72b0",
    "transfer": "#dd8452",
    "transfer-adapt": "#8172b2",
}
# (score, success) as the paper gives them for a level and condition; None where it gives none.
Paper = Callable[[str, str], tuple[str, str | None]]


def cells(results: Sequence[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """Results of the same level and condition (one per seed), in run order."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for result in results:
        groups.setdefault((result["difficulty"], result["condition"]), []).append(result)
    return groups


def spread(values: Sequence[float]) -> float:
    return statistics.stdev(values) if len(values) > 1 else 0.0


def curves(group: Sequence[dict[str, Any]], key: str) -> list[list[float]]:
    """Per seed, the value of ``key`` episode by episode."""
    return [[float(e[key] or 0) for e in result["curve"]] for result in group]


def scored_table(
    results: Sequence[dict[str, Any]], level: str, paper: Paper, paper_success: bool = False
) -> str:
    success_head = "success (paper)" if paper_success else "success"
    rows = [
        f"| {level} | condition | seeds | {success_head} | mean score (paper) | score, first 5 "
        "| score, last 5 | episodes/s |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for (name, condition), group in cells(results).items():
        success = [r["success_rate"] for r in group]
        scores = [r["mean_score"] for r in group]
        per_seed = curves(group, "score")
        first = [statistics.fmean(c[:5]) for c in per_seed]
        last = [statistics.fmean(c[-5:]) for c in per_seed]
        score_paper, success_paper = paper(name, condition)
        rate = statistics.fmean(r["episodes_per_second"] or 0 for r in group)
        success_text = f"{statistics.fmean(success):.0%} ±{spread(success):.0%}"
        if paper_success:
            success_text += f" ({success_paper or '-'})"
        rows.append(
            f"| {name} | {LABELS.get(condition, condition)} | {len(group)} "
            f"| {success_text} "
            f"| {statistics.fmean(scores):.1f} ±{spread(scores):.1f} ({score_paper}) "
            f"| {statistics.fmean(first):.1f} | {statistics.fmean(last):.1f} | {rate:.2f} |"
        )
    return "\n".join(rows)


def write_scored_plots(
    results: Sequence[dict[str, Any]],
    folder: Path,
    stem: str,
    title: str,
    paper_lines: Mapping[str, float],
) -> list[Path]:
    """Score and success against episode, the mean over seeds with a band of one standard
    deviation, one line per level and condition; the paper's scores as dotted lines. With
    memory that learns, resonance against episode too (``{stem}-resonance.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    levels = {name for name, _ in cells(results)}
    for (name, condition), group in cells(results).items():
        for axis, key in zip(axes, ("score", "success"), strict=True):
            _band(axis, curves(group, key), *_look(name, condition, len(levels)))
    for label, score in paper_lines.items():
        axes[0].axhline(score, color="#7f7f7f", linestyle=":", linewidth=1)
        axes[0].annotate(f"paper, {label}", (1, score), fontsize=7, va="bottom")
    axes[0].set(xlabel="episode", ylabel="score", title=f"{title}: score per episode")
    axes[1].set(xlabel="episode", ylabel="success", title="success per episode", ylim=(-0.05, 1.05))
    axes[0].legend(fontsize=8)
    figure.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}-learning.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    written = [path]
    learners = {
        key: group
        for key, group in cells(results).items()
        if any(e.get("rho") is not None for r in group for e in r["curve"])
    }
    if learners:
        figure, axis = plt.subplots(figsize=(6, 4))
        for (name, condition), group in learners.items():
            _band(axis, curves(group, "rho"), *_look(name, condition, len(levels)))
        axis.set(
            xlabel="episode",
            ylabel="mean resonance rho",
            title=f"{title}: resonance per episode",
            ylim=(-0.05, 1.05),
        )
        axis.legend(fontsize=8)
        figure.tight_layout()
        path = folder / f"{stem}-resonance.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    return written


def _look(level: str, condition: str, levels: int) -> tuple[str, str | None]:
    """A line's label and colour: with one level the condition's own colour; with several,
    the level in the label and matplotlib's cycle to tell them apart."""
    label = LABELS.get(condition, condition) + (f", {level}" if levels > 1 else "")
    return label, COLOURS.get(condition) if levels == 1 else None


def _band(axis: Any, per_seed: Sequence[Sequence[float]], label: str, colour: str | None) -> None:
    """The mean over seeds episode by episode, with a band of one standard deviation."""
    length = min(len(c) for c in per_seed)
    xs = list(range(1, length + 1))
    means = [statistics.fmean(c[i] for c in per_seed) for i in range(length)]
    band = [spread([c[i] for c in per_seed]) for i in range(length)]
    (line,) = axis.plot(xs, means, label=label, linewidth=1.8, color=colour)
    axis.fill_between(
        xs,
        [m - s for m, s in zip(means, band, strict=True)],
        [m + s for m, s in zip(means, band, strict=True)],
        color=line.get_color(),
        alpha=0.18,
        linewidth=0,
    )
