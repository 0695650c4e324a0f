"""Tables laid out like the paper's (its figures beside ours) and PNG plots of a run."""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# The paper's Table 1 and its full ablation table: success per difficulty, tokens relative to
# the full system (Table 1 gives one token figure; the ablation table gives one per level).
PAPER: dict[str, dict[str, Any]] = {
    "none": {"label": "No Memory", "success": (83, 53, 28), "tokens": (0.40, 0.40, 0.40)},
    "direct": {"label": "Direct Retrieval", "success": (48, 23, 8), "tokens": (0.45, 0.55, 0.50)},
    "token": {"label": "Token Memory", "success": (69, 35, 13), "tokens": (2.5, 2.5, 2.5)},
    "reflexion": {"label": "Reflexion-style", "success": (86, 61, 31), "tokens": (1.2, 1.2, 1.2)},
    "physmem": {"label": "PhysMem (full)", "success": (89, 76, 39), "tokens": (1.0, 1.0, 1.0)},
    "no-episodic": {"label": "w/o Episodic", "success": (54, 37, 14), "tokens": (0.3, 0.25, 0.2)},
    "no-working-memory": {
        "label": "w/o Working Mem.",
        "success": (84, 69, 28),
        "tokens": (0.85, 0.8, 0.75),
    },
    "no-resonance": {
        "label": "w/o Resonance",
        "success": (81, 58, 21),
        "tokens": (1.15, 1.3, 1.45),
    },
    "no-verification": {
        "label": "w/o Verification",
        "success": (85, 64, 27),
        "tokens": (0.9, 0.85, 0.8),
    },
    "no-forgetting": {
        "label": "w/o Forgetting",
        "success": (91, 78, 36),
        "tokens": (1.8, 3.4, 4.8),
    },
    "no-folding": {"label": "w/o Folding", "success": (88, 74, 37), "tokens": (1.4, 2.1, 2.8)},
    "principles": {"label": "Only Principles", "success": (67, 51, 21), "tokens": (0.4, 0.35, 0.3)},
}
LEVELS = ("easy", "medium", "hard")
IDENTITY = ("task", "difficulty", "condition", "planner", "executor")


def token_ratios(results: Sequence[dict[str, Any]]) -> None:
    """Each cell's prompt tokens relative to the full system's at its difficulty (in place)."""
    full = {r["difficulty"]: r["prompt_tokens"] for r in results if r["condition"] == "physmem"}
    for result in results:
        reference = full.get(result["difficulty"])
        result["token_ratio"] = round(result["prompt_tokens"] / reference, 2) if reference else None


def table(results: Sequence[dict[str, Any]]) -> str:
    token_ratios(results)
    levels = [lv for lv in LEVELS if any(r["difficulty"] == lv for r in results)]
    conditions = list(dict.fromkeys(r["condition"] for r in results))
    by = {(r["difficulty"], r["condition"]): r for r in results}
    head = "| condition | " + " | ".join(f"{lv} ours (paper)" for lv in levels)
    head += " | tokens ours (paper) |"
    lines = [head, "|" + " --- |" * (len(levels) + 2)]
    for condition in conditions:
        paper = PAPER.get(condition)
        cells = []
        for level in levels:
            result = by.get((level, condition))
            ours = f"{100 * result['success_rate']:.0f}%" if result else "-"
            if result and result.get("success_sd"):
                ours += f" ±{100 * result['success_sd']:.0f}"
            theirs = f"{paper['success'][LEVELS.index(level)]}%" if paper else "-"
            cells.append(f"{ours} ({theirs})")
        ratios = [by[(lv, condition)].get("token_ratio") for lv in levels if (lv, condition) in by]
        shown = [r for r in ratios if r is not None]
        ours_tokens = f"{statistics.fmean(shown):.2f}x" if shown else "-"
        theirs_tokens = (
            f"{statistics.fmean(paper['tokens'][LEVELS.index(lv)] for lv in levels):.2f}x"
            if paper
            else "-"
        )
        label = paper["label"] if paper else condition
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {ours_tokens} ({theirs_tokens}) |")
    return "\n".join(lines)


def merge(runs: Sequence[Sequence[dict[str, Any]]]) -> list[dict[str, Any]]:
    """Cells of several seeds merged per (difficulty, condition): success averaged, with its
    spread over seeds, and the curves averaged episode by episode."""
    cells: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for results in runs:
        for result in results:
            cells.setdefault((result["difficulty"], result["condition"]), []).append(result)
    merged = []
    for group in cells.values():
        rates = [r["success_rate"] for r in group]
        length = min(len(r["curve"]) for r in group)
        curve = []
        for index in range(length):
            episodes = [r["curve"][index] for r in group]
            rhos = [e["rho"] for e in episodes if e["rho"] is not None]
            curve.append(
                {
                    "index": index,
                    "success": statistics.fmean(float(e["success"]) for e in episodes),
                    "rho": statistics.fmean(rhos) if rhos else None,
                    "principles": round(statistics.fmean(e["principles"] for e in episodes)),
                }
            )
        merged.append(
            {
                **{k: group[0][k] for k in IDENTITY},
                "episodes": sum(r["episodes"] for r in group),
                "seeds": [r["seed"] for r in group],
                "success_rate": round(statistics.fmean(rates), 4),
                "success_sd": round(statistics.stdev(rates), 4) if len(rates) > 1 else 0.0,
                "mean_steps": round(statistics.fmean(r["mean_steps"] for r in group), 2),
                "prompt_tokens": round(statistics.fmean(r["prompt_tokens"] for r in group), 1),
                "memory_tokens": round(statistics.fmean(r["memory_tokens"] for r in group), 1),
                "failures": {
                    k: round(statistics.fmean(r["failures"].get(k, 0.0) for r in group), 2)
                    for k in sorted({k for r in group for k in r["failures"]})
                },
                "curve": curve,
            }
        )
    return merged


def _moving(values: Sequence[float], window: int) -> list[float]:
    out = []
    for index in range(len(values)):
        part = values[max(0, index - window + 1) : index + 1]
        out.append(statistics.fmean(part))
    return out


def write_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    levels = [lv for lv in LEVELS if any(r["difficulty"] == lv for r in results)]
    written: list[Path] = []

    palette = [plt.get_cmap("tab20")(i / 20) for i in range(20)]
    plt.rcParams["axes.prop_cycle"] = matplotlib.rcsetup.cycler(color=palette)
    figure, axes = plt.subplots(1, len(levels), figsize=(5 * len(levels), 3.6), squeeze=False)
    for axis, level in zip(axes[0], levels, strict=True):
        for result in (r for r in results if r["difficulty"] == level):
            successes = [float(e["success"]) for e in result["curve"]]
            axis.plot(_moving(successes, 20), label=result["condition"])
            drift = result.get("drift")
            if drift:
                axis.axvline(drift["drift_at"], color="gray", linestyle=":")
        axis.set_title(f"{level}: success (moving mean of 20)")
        axis.set_xlabel("episode")
        axis.set_ylim(0, 1)
        axis.legend(fontsize=7)
    figure.tight_layout()
    path = folder / f"{stem}-learning.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    written.append(path)

    learners = [r for r in results if any(e["rho"] is not None for e in r["curve"])]
    if learners:
        figure, axes = plt.subplots(1, len(levels), figsize=(5 * len(levels), 3.6), squeeze=False)
        for axis, level in zip(axes[0], levels, strict=True):
            for result in (r for r in learners if r["difficulty"] == level):
                rho = [e["rho"] if e["rho"] is not None else 0.0 for e in result["curve"]]
                axis.plot(_moving(rho, 10), label=result["condition"])
            axis.set_title(f"{level}: resonance rho (moving mean of 10)")
            axis.set_xlabel("episode")
            axis.set_ylim(0, 1)
            axis.legend(fontsize=7)
        figure.tight_layout()
        path = folder / f"{stem}-resonance.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)

    scaling = [r for r in results if r["condition"] == "physmem"]
    if scaling:
        figure, axis = plt.subplots(figsize=(5, 3.6))
        for result in scaling:
            bins: dict[int, list[float]] = {}
            for episode in result["curve"]:
                count = episode["principles"]
                bucket = 0 if count == 0 else 2 ** (count.bit_length() - 1)
                bins.setdefault(bucket, []).append(float(episode["success"]))
            xs = sorted(bins)
            axis.plot(
                xs, [statistics.fmean(bins[x]) for x in xs], marker="o", label=result["difficulty"]
            )
        axis.set_xscale("symlog", base=2)
        axis.set_xlabel("principles served (binned by powers of 2)")
        axis.set_ylabel("success rate")
        axis.set_ylim(0, 1)
        axis.set_title("principle scaling")
        axis.legend(fontsize=7)
        figure.tight_layout()
        path = folder / f"{stem}-scaling.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)
    return written
