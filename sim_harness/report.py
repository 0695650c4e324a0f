"""Tables laid out like the paper's (its figures beside ours) and PNG plots of a run."""

from __future__ import annotations

import math
import statistics
import textwrap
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
# Rows of ours the paper has no figure for.
LABELS = {"oracle-rules": "Oracle rules (upper bound)"}
# A row that is no memory by construction, and why; the table marks it.
NO_MEMORY_BY_CONSTRUCTION = {
    "no-episodic": "no experiences are kept, so nothing is ever drafted: no memory by construction"
}
# The rows every level is read against: no memory (the floor) and the true laws (the ceiling).
FLOOR, CEILING = "none", "oracle-rules"
LEVELS = ("easy", "medium", "hard")
IDENTITY = ("task", "difficulty", "condition", "planner", "executor")


def label(condition: str) -> str:
    paper = PAPER.get(condition)
    name = paper["label"] if paper else LABELS.get(condition, condition)
    return f"{name} *" if condition in NO_MEMORY_BY_CONSTRUCTION else name


def token_ratios(results: Sequence[dict[str, Any]]) -> None:
    """Each cell's prompt tokens relative to the full system's at its difficulty (in place)."""
    full = {r["difficulty"]: r["prompt_tokens"] for r in results if r["condition"] == "physmem"}
    for result in results:
        reference = full.get(result["difficulty"])
        result["token_ratio"] = round(result["prompt_tokens"] / reference, 2) if reference else None


def table(results: Sequence[dict[str, Any]]) -> str:
    token_ratios(results)
    levels = [lv for lv in LEVELS if any(r["difficulty"] == lv for r in results)]
    conditions = _row_order(results)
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
            if result and len(result.get("seeds", ())) > 1:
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
        lines.append(
            f"| {label(condition)} | " + " | ".join(cells) + f" | {ours_tokens} ({theirs_tokens}) |"
        )
    for condition, why in NO_MEMORY_BY_CONSTRUCTION.items():
        if condition in conditions:
            lines += ["", f"\\* {PAPER[condition]['label']}: {why}."]
    share = headroom(results)
    if share:
        lines += ["", share]
    return "\n".join(lines)


def headroom(results: Sequence[dict[str, Any]]) -> str:
    """Each memory row as a share of the headroom between no memory and the true laws,
    (row - none) / (oracle-rules - none) per level; empty without both references."""
    by = {(r["difficulty"], r["condition"]): r["success_rate"] for r in results}
    gaps = {
        lv: by[(lv, CEILING)] - by[(lv, FLOOR)]
        for lv in LEVELS
        if (lv, FLOOR) in by and (lv, CEILING) in by and by[(lv, CEILING)] > by[(lv, FLOOR)]
    }
    rows = [c for c in dict.fromkeys(r["condition"] for r in results) if c not in (FLOOR, CEILING)]
    if not gaps or not rows:
        return ""
    lines = [
        "| share of the headroom | " + " | ".join(gaps) + " |",
        "|" + " --- |" * (len(gaps) + 1),
    ]
    for condition in rows:
        cells = [
            f"{100 * (by[(lv, condition)] - by[(lv, FLOOR)]) / gap:.0f}%"
            if (lv, condition) in by
            else "-"
            for lv, gap in gaps.items()
        ]
        lines.append(f"| {label(condition)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# How the brick task's failure kinds read in the waste table.
WASTE_LABELS = {
    "insert_blocked": "blocked insert",
    "insert_turned": "lying insert",
    "insert_unseated": "unseated insert",
    "pick_no_progress": "blocked lift",
    "reorient_already_oriented": "needless reorient",
    "done_not_finished": "premature done",
}
# A failure kind is a column once some row wastes this many actions an episode on it.
WASTE_SHOWN = 0.3


def waste(results: Sequence[dict[str, Any]], level: str) -> str:
    """Wasted actions per episode at ``level``, by failure kind, with mean steps and success
    (empty when the results carry no failure counts)."""
    rows = [r for r in results if r["difficulty"] == level and r.get("failures") is not None]
    if not rows:
        return ""
    kinds = sorted({k for r in rows for k, v in r["failures"].items() if v >= WASTE_SHOWN})
    head = [WASTE_LABELS.get(k, k) for k in kinds]
    lines = [
        f"| {level}: condition | " + " | ".join(head) + " | steps | success |",
        "|" + " --- |" * (len(kinds) + 3),
    ]
    by = {r["condition"]: r for r in rows}
    for r in (by[c] for c in _row_order(rows)):
        cells = [f"{r['failures'].get(k, 0):.2f}" for k in kinds]
        cells += [f"{r['mean_steps']:.1f}", f"{100 * r['success_rate']:.0f}%"]
        lines.append(f"| {label(r['condition'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def halves(results: Sequence[dict[str, Any]]) -> str:
    """Success in the first and the second half of each level's episodes, and the share of
    decisions spent on probes (empty without curves of at least two episodes)."""
    levels = [lv for lv in LEVELS if any(r["difficulty"] == lv for r in results)]
    by = {(r["difficulty"], r["condition"]): r for r in results}
    lengths = {len(r.get("curve") or ()) for r in results}
    if not levels or min(lengths) < 2 or len(lengths) != 1:
        return ""
    n = lengths.pop()
    middle = n // 2
    spans = f"1-{middle}", f"{middle + 1}-{n}"
    head = [f"{lv} {span}" for lv in levels for span in spans]
    lines = [
        "| condition | " + " | ".join(head) + " | probes, " + " / ".join(levels) + " |",
        "|" + " --- |" * (len(head) + 2),
    ]
    for condition in _row_order(results):
        cells = []
        shares = []
        for level in levels:
            result = by.get((level, condition))
            if result is None:
                cells += ["-", "-"]
                shares.append("-")
                continue
            values = [point["success"] for point in result["curve"]]
            for part in (values[:middle], values[middle:]):
                cells.append(f"{100 * statistics.fmean(part):.0f}%")
            share = result.get("probe_share")
            shares.append(f"{100 * share:.1f}%" if share else "-")
        probes = " / ".join(shares) if any(s != "-" for s in shares) else "-"
        lines.append(f"| {label(condition)} | " + " | ".join(cells) + f" | {probes} |")
    return "\n".join(lines)


def drift(results: Sequence[dict[str, Any]]) -> str:
    """How each condition met a drift, seed by seed ("seed 1 / seed 2 / ..."), from the drift
    reports of its cells (empty without any). "E (C)": E episodes after the drift until no
    stale principle is served, C contradicting observations until the last decision one
    reached; "never" when one still was in the last ten episodes."""
    rows = [r for r in results if r.get("drift_by_seed")]
    if not rows:
        return ""
    head = [
        "condition",
        "stale principles at the drift",
        "episodes (contradictions) until none is served as a principle",
        "contradictions of the worst stale principle",
        "episodes (contradictions) until none is served at all",
        "success, the 20 episodes before",
        "success after",
        "probes before",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for result in sorted(rows, key=lambda r: _row_order(rows).index(r["condition"])):
        seeds = result["drift_by_seed"]
        cells = [
            " / ".join(str(d["stale_principles_at_drift"]) for d in seeds),
            _by_seed(seeds, "no_stale_principle"),
            " / ".join(_worst(d) for d in seeds),
            _by_seed(seeds, "stale_unserved"),
            " / ".join(f"{100 * d['success_before']:.0f}%" for d in seeds),
            " / ".join(_percent(d.get("success_after")) for d in seeds),
            " / ".join(
                f"{100 * d['probe_share_before']:.1f}%" if d.get("probe_share_before") else "-"
                for d in seeds
            ),
        ]
        name = DRIFT_CEILING if result["condition"] == CEILING else label(result["condition"])
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# Under a drift the true laws are fixed rules that turn partly false: no upper bound then.
DRIFT_CEILING = "Oracle rules (fixed, true before the drift)"


def _by_seed(seeds: Sequence[dict[str, Any]], until: str) -> str:
    """ "E (C)" per seed, from ``episodes_until_<until>`` and ``contradictions_until_<until>``."""
    shown = []
    for d in seeds:
        if not d["stale_principles_at_drift"]:
            shown.append("-")
            continue
        episodes = d.get(f"episodes_until_{until}")
        count = d.get(f"contradictions_until_{until}")
        shown.append(f"{'never' if episodes is None else episodes} ({count})")
    return " / ".join(shown)


def _worst(report: dict[str, Any]) -> str:
    per = report.get("contradictions_per_stale_principle")
    if not report["stale_principles_at_drift"] or per is None:
        return "-"
    return str(max(per.values(), default=0))


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f}%"


def _row_order(results: Sequence[dict[str, Any]]) -> list[str]:
    """The conditions in the order the results first name them, the upper bound last."""
    conditions = list(dict.fromkeys(r["condition"] for r in results))
    return [c for c in conditions if c != CEILING] + [c for c in conditions if c == CEILING]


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
                    "principles": round(statistics.fmean(e["principles"] for e in episodes), 2),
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
                **_merged_extras(group),
            }
        )
    return merged


def _merged_extras(group: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """What some cells carry besides success: the share of decisions spent on probes, the
    drift report (each seed's, and their mean), the principles learned (by seed)."""
    extras: dict[str, Any] = {}
    shares = [r["probe_share"] for r in group if "probe_share" in r]
    if shares:
        extras["probe_share"] = round(statistics.fmean(shares), 4)
    drifts = [r["drift"] for r in group if r.get("drift")]
    if drifts:
        mean: dict[str, Any] = {}
        for key in drifts[0]:
            values = [d.get(key) for d in drifts]
            numbers = [v for v in values if isinstance(v, int | float)]
            if len(numbers) == len(values):
                mean[key] = round(statistics.fmean(numbers), 3)
            else:  # a seed where it never happened within the run
                mean[key] = None
        extras["drift"] = mean
        extras["drift_by_seed"] = drifts
    learned = [r["learned"] for r in group if r.get("learned")]
    if learned:
        extras["learned_by_seed"] = learned
    return extras


def _moving(values: Sequence[float], window: int) -> list[float]:
    out = []
    for index in range(len(values)):
        part = values[max(0, index - window + 1) : index + 1]
        out.append(statistics.fmean(part))
    return out


# One look per condition, the same in every panel and figure. The references are bands.
_LOOKS: dict[str, tuple[str, Any]] = {
    "physmem": ("#1f77b4", "-"),
    "direct": ("#ff7f0e", (0, (5, 2))),
    "token": ("#9467bd", (0, (3, 1, 1, 1))),
    "reflexion": ("#d62728", (0, (1, 1))),
    "principles": ("#8c564b", (0, (8, 2, 2, 2))),
    "no-resonance": ("#e377c2", (0, (5, 2))),
    "no-verification": ("#17becf", (0, (3, 1, 1, 1))),
    "no-forgetting": ("#bcbd22", (0, (1, 1))),
    "no-working-memory": ("#ff7f0e", (0, (8, 2, 2, 2))),
    "no-folding": ("#9467bd", (0, (5, 1, 1, 1, 1, 1))),
    "no-episodic": ("#7f7f7f", (0, (1, 2))),
    "no-hindsight": ("#d62728", (0, (5, 2))),
    "inferred-hindsight": ("#ff7f0e", (0, (1, 1))),
    "no-probes": ("#9467bd", (0, (3, 1, 1, 1))),
}
_REFERENCES = {FLOOR: ("#7f7f7f", "no memory"), CEILING: ("#2ca02c", "oracle rules (upper bound)")}
ABLATION_ROWS = (
    "no-resonance",
    "no-verification",
    "no-forgetting",
    "no-working-memory",
    "no-folding",
    "no-episodic",
)
# The switches of outcomes in hindsight and of probes, in a figure of their own.
LOOP_ROWS = ("no-hindsight", "inferred-hindsight", "no-probes")
WINDOW = 20
MAX_LINES = 6  # learners in one panel, besides the two reference bands


def _look(names: str) -> dict[str, Any]:
    colour, dashes = _LOOKS.get(names.split(" = ")[0].split()[0], ("#000000", "-"))
    return {"color": colour, "linestyle": dashes, "linewidth": 2.2 if colour == "#1f77b4" else 1.6}


def _groups(results: Sequence[dict[str, Any]], key: str) -> list[tuple[str, list[float]]]:
    """Conditions whose curves are identical drawn once, under one joined label, so that no
    line hides another."""
    found: dict[tuple[float, ...], list[str]] = {}
    for result in results:
        values = tuple(float(e[key] or 0.0) for e in result["curve"])
        found.setdefault(values, []).append(result["condition"])
    return [(_joined(names), list(values)) for values, names in found.items()]


def _joined(names: Sequence[str]) -> str:
    """Names of rows drawn as one line, wrapped so that a legend stays narrow."""
    return textwrap.fill(" = ".join(names), width=36, break_on_hyphens=False)


def _windowed(values: Sequence[float]) -> tuple[list[int], list[float]]:
    """The mean of each full window of episodes, at the window's last episode."""
    means = _moving(values, WINDOW)[WINDOW - 1 :]
    return list(range(WINDOW - 1, len(values))), means


def _band(axis: Any, result: dict[str, Any], same: Sequence[str] = ()) -> None:
    """A reference row as a band: its own moving mean, with a 95% interval for a mean of
    that many episodes (over all seeds), so every row is read against the same boards.
    ``same`` names the rows whose curve is this one's, drawn by it."""
    colour, name = _REFERENCES[result["condition"]]
    name = _joined([name, *same])
    xs, means = _windowed([float(e["success"]) for e in result["curve"]])
    n = WINDOW * len(result.get("seeds") or [result.get("seed")])
    spread = [1.96 * math.sqrt(max(m * (1 - m), 0.01) / n) for m in means]
    low = [m - s for m, s in zip(means, spread, strict=True)]
    high = [m + s for m, s in zip(means, spread, strict=True)]
    axis.fill_between(xs, low, high, color=colour, alpha=0.2, linewidth=0)
    rate = result["success_rate"]
    axis.plot(
        xs, means, color=colour, linestyle=(0, (6, 3)), linewidth=1.2, label=f"{name} ({rate:.0%})"
    )


def _learning(
    results: Sequence[dict[str, Any]], levels: Sequence[str], rows: Sequence[str], plt: Any
) -> Any:
    from matplotlib.ticker import MaxNLocator, PercentFormatter

    figure, axes = plt.subplots(
        2,
        len(levels),
        figsize=(5.6 * len(levels), 7.4),
        squeeze=False,
        sharex="col",
        layout="constrained",
    )
    for column, level in enumerate(levels):
        top, bottom = axes[0][column], axes[1][column]
        cell = [r for r in results if r["difficulty"] == level]
        references = [r for r in cell if r["condition"] in _REFERENCES]
        curves = {c: [e["success"] for e in r["curve"]] for r in cell for c in [r["condition"]]}
        shown = [r for r in cell if r["condition"] in rows]
        for result in references:
            same = [
                r["condition"]
                for r in shown
                if curves[r["condition"]] == curves[result["condition"]]
            ]
            _band(top, result, same)
            shown = [r for r in shown if r["condition"] not in same]
        for name, values in _groups(shown, "success"):
            rate = statistics.fmean(values)
            top.plot(*_windowed(values), label=f"{name} ({rate:.0%})", **_look(name))
        ruled = [r for r in cell if r["condition"] in (*rows, CEILING)]
        for name, values in _groups(ruled, "principles"):
            if not any(values):
                continue
            look = _look(name)
            if name.split(" = ")[0].split()[0] == CEILING:
                look = {
                    "color": _REFERENCES[CEILING][0],
                    "linestyle": (0, (6, 3)),
                    "linewidth": 1.2,
                }
                name = _joined([_REFERENCES[CEILING][1], *name.split(" = ")[1:]])
            bottom.plot(*_windowed(values), label=name, **look)
        for result in cell:
            if result.get("drift"):
                for axis in (top, bottom):
                    axis.axvline(result["drift"]["drift_at"], color="black", linestyle=":")
        top.set_title(f"{level}: success, mean of the last {WINDOW} episodes")
        top.set_ylim(0, 1.02)
        top.yaxis.set_major_formatter(PercentFormatter(1.0))
        bottom.set_title(f"{level}: principles served to an episode, mean of {WINDOW}")
        bottom.set_xlabel("episode")
        bottom.set_ylim(bottom=0)
        bottom.yaxis.set_major_locator(MaxNLocator(integer=True))
        for axis in (top, bottom):
            axis.xaxis.set_major_locator(MaxNLocator(integer=True))
            axis.grid(alpha=0.25)
            if axis.get_legend_handles_labels()[0]:
                axis.legend(
                    fontsize=7,
                    loc="upper center",
                    bbox_to_anchor=(0.5, -0.2 if axis is bottom else -0.04),
                    ncol=2,
                    frameon=False,
                )
    return figure


def write_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    folder.mkdir(parents=True, exist_ok=True)
    levels = [lv for lv in LEVELS if any(r["difficulty"] == lv for r in results)]
    written: list[Path] = []

    rows = [c for c in dict.fromkeys(r["condition"] for r in results) if c not in _REFERENCES]
    figures = {"learning": rows}
    if len(rows) > MAX_LINES:  # the ablations get a figure of their own, beside the full system
        figures = {
            "learning": [c for c in rows if c not in (*ABLATION_ROWS, *LOOP_ROWS)],
            "ablations": [c for c in ("physmem", *ABLATION_ROWS) if c in rows],
            "hindsight": [c for c in ("physmem", *LOOP_ROWS) if c in rows],
        }
        figures = {name: shown for name, shown in figures.items() if len(shown) > 1}
    for name, rows in figures.items():
        figure = _learning(results, levels, rows, plt)
        path = folder / f"{stem}-{name}.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        written.append(path)

    learners = [r for r in results if any(e["rho"] is not None for e in r["curve"])]
    if learners:
        figure, axes = plt.subplots(1, len(levels), figsize=(5 * len(levels), 3.6), squeeze=False)
        for axis, level in zip(axes[0], levels, strict=True):
            cell = [r for r in learners if r["difficulty"] == level]
            for name, values in _groups(cell, "rho"):
                axis.plot(_moving(values, 10), label=name, **_look(name.split(" = ")[0]))
            axis.set_title(f"{level}: resonance rho (moving mean of 10)")
            axis.set_xlabel("episode")
            axis.set_ylim(0, 1.02)
            axis.xaxis.set_major_locator(MaxNLocator(integer=True))
            axis.grid(alpha=0.25)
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
                count = round(episode["principles"])  # a mean over seeds, once merged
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
