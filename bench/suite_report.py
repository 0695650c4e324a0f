"""The learning suite's figures: per row and law shape (and per cell), a table, a plot."""

from __future__ import annotations

import json
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bench.synthetic_tasks import CELLS, SHAPES, cell_name

Result = dict[str, Any]


def _mean(values: Sequence[float]) -> float | None:
    return round(statistics.fmean(values), 4) if values else None


def _share(part: int, whole: int) -> float | None:
    return round(part / whole, 4) if whole else None


BANDS = ((0.0, 0.5), (0.5, 0.7), (0.7, 0.8), (0.8, 0.85))


def _bands(reliabilities: Sequence[float]) -> dict[str, int]:
    return {
        f"{low:g}-{high:g}": sum(1 for r in reliabilities if low <= r < high) for low, high in BANDS
    }


def figures(results: Sequence[Result], window: int) -> dict[str, Any]:
    """One group's figures; a dense law counts as learned when it was within ``window``
    episodes, a sparse one when it was within its run."""
    laws = [(r["dense"], law) for r in results for law in r["laws"]]
    learned = [law for _, law in laws if law["learned_at"] is not None]
    in_time = [
        dense
        for dense, law in laws
        if law["learned_at"] is not None and (not dense or law["learned_at"] <= window)
    ]
    dense_laws = sum(1 for dense, _ in laws if dense)
    observations = [law["observations"] for law in learned]
    principle_errors = [e for r in results for e in r["principle_errors"]]
    hypothesis_errors = [e for r in results for e in r["hypothesis_errors"]]
    tasks = len(results)
    return {
        "tasks": tasks,
        "laws": len(laws),
        "learned_share": _share(len(in_time), len(laws)),
        "dense_learned_share": _share(sum(in_time), dense_laws),
        "sparse_learned_share": _share(len(in_time) - sum(in_time), len(laws) - dense_laws),
        "never_learned": len(laws) - len(learned),
        "median_observations": statistics.median(observations) if observations else None,
        "learned_within_20_observations": _share(
            sum(1 for n in observations if n <= 20), len(laws)
        ),
        "median_learned_episode": (
            statistics.median(law["learned_at"] for law in learned) if learned else None
        ),
        "median_drafted_episode": statistics.median(
            [law["drafted_at"] for _, law in laws if law["drafted_at"] is not None] or [0]
        ),
        "held_at_end_share": _share(sum(1 for _, law in laws if law["held_at_end"]), len(laws)),
        "false_per_100_tasks_ever": _share(100 * sum(len(r["false_ever"]) for r in results), tasks),
        "false_per_100_tasks_end": _share(100 * sum(len(r["false_end"]) for r in results), tasks),
        # How wrong the false ones are: a rule right 84% of the time is false by the 85% line,
        # one right 40% of the time misleads.
        "false_ever_by_reliability": _bands(
            [f["reliability"] for r in results for f in r["false_ever"]]
        ),
        "false_end_by_reliability": _bands(
            [f["reliability"] for r in results for f in r["false_end"]]
        ),
        "confidence_error_principles": _mean(principle_errors),
        "principles_at_end": len(principle_errors),
        "confidence_error_hypotheses": _mean(hypothesis_errors),
        "hypotheses_at_end": len(hypothesis_errors),
        "seconds": round(sum(r["seconds"] for r in results), 1),
    }


def summarise(results: Sequence[Result], rows: Sequence[str], window: int) -> dict[str, Any]:
    """Per row: every law, per shape, per cell, and the learning curves behind the plot."""
    summary: dict[str, Any] = {}
    for row in rows:
        mine = [r for r in results if r["row"] == row]
        summary[row] = {
            "all": figures(mine, window),
            "shapes": {s: figures([r for r in mine if r["shape"] == s], window) for s in SHAPES},
            "cells": {
                cell_name(*c): figures([r for r in mine if r["cell"] == cell_name(*c)], window)
                for c in CELLS
            },
            "curves": {
                density: {
                    s: curve([r for r in mine if r["shape"] == s and r["dense"] == dense])
                    for s in SHAPES
                }
                for density, dense in (("dense", True), ("sparse", False))
            },
        }
    return summary


def false_principles(results: Sequence[Result]) -> list[dict[str, Any]]:
    """Every false principle, with where it was seen: during the run only, or also at the end."""

    def key(rule: dict[str, Any]) -> str:
        return json.dumps([rule["actions"], rule["expect"], rule["when"]], sort_keys=True)

    found = []
    for r in results:
        at_end = {key(rule) for rule in r["false_end"]}
        for rule in r["false_ever"]:
            where = {"task": r["task"], "row": r["row"], "cell": r["cell"]}
            found.append({**where, "served_at_end": key(rule) in at_end, **rule})
    return found


def _cell(value: Any, percent: bool = False) -> str:
    if value is None:
        return "-"
    if percent:
        return f"{100 * value:.0f}%"
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def table(summary: dict[str, Any]) -> str:
    head = (
        "| shape | row | laws | learned (dense in window / sparse in run) | never | "
        "median obs | false/100 ever | false/100 end | conf err P | conf err H | s |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for group in (*SHAPES, "every shape"):
        for row, parts in summary.items():
            f = parts["shapes"].get(group, parts["all"])
            lines.append(
                f"| {group} | {row} | {f['laws']} | {_cell(f['learned_share'], True)} "
                f"({_cell(f['dense_learned_share'], True)} / "
                f"{_cell(f['sparse_learned_share'], True)}) | {f['never_learned']} | "
                f"{_cell(f['median_observations'])} | {_cell(f['false_per_100_tasks_ever'])} | "
                f"{_cell(f['false_per_100_tasks_end'])} | "
                f"{_cell(f['confidence_error_principles'])} | "
                f"{_cell(f['confidence_error_hypotheses'])} | {_cell(f['seconds'])} |"
            )
    cells = ["", "| cell | row | laws | learned | median obs | false/100 ever |", "|---" * 6 + "|"]
    for c in CELLS:
        for row, parts in summary.items():
            f = parts["cells"][cell_name(*c)]
            cells.append(
                f"| {cell_name(*c)} | {row} | {f['laws']} | {_cell(f['learned_share'], True)} | "
                f"{_cell(f['median_observations'])} | {_cell(f['false_per_100_tasks_ever'])} |"
            )
    return "\n".join(lines + cells)


def curve(results: Sequence[Result]) -> list[float]:
    """Share of the laws learned by each episode of the run (1, 2, ...)."""
    learned = [law["learned_at"] for r in results for law in r["laws"]]
    episodes = max((r["episodes"] for r in results), default=0)
    return [
        round(sum(1 for at in learned if at is not None and at <= e) / len(learned), 4)
        for e in range(1, episodes + 1)
    ]


def plot(summary: dict[str, Any], path: str | Path) -> None:
    """Share of laws learned against episode: a panel per shape and density, a line per row."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    styles = ["-", "--", "-.", ":"]
    colours = plt.get_cmap("tab10")
    figure, axes = plt.subplots(2, len(SHAPES), figsize=(4 * len(SHAPES), 6.4), squeeze=False)
    for line, dense in enumerate((True, False)):
        for axis, shape in zip(axes[line], SHAPES, strict=True):
            for n, (row, parts) in enumerate(summary.items()):
                shares = parts["curves"]["dense" if dense else "sparse"][shape]
                axis.plot(
                    range(1, len(shares) + 1),
                    shares,
                    color=colours(n % 10),
                    linestyle=styles[n % len(styles)],
                    linewidth=1.8,
                    label=row,
                )
            axis.set_title(f"{shape}, {'dense' if dense else 'sparse'} evidence", fontsize=10)
            axis.set_ylim(0, 1.02)
            axis.xaxis.set_major_locator(MaxNLocator(integer=True))
            axis.grid(alpha=0.3)
            axis.set_xlabel("episode")
            if shape == SHAPES[0]:
                axis.set_ylabel("share of laws learned")
            axis.legend(fontsize=8, loc="upper left")
    tasks = next(iter(summary.values()))["all"]["tasks"] if summary else 0
    figure.suptitle(f"Hidden laws learned by episode ({tasks} generated tasks per row)")
    figure.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
