"""The tables and the learning curve of a run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

from sim_harness.report import _learning, drift, halves, headroom, table, waste, write_plots

matplotlib.use("Agg")


def _cell(condition: str, difficulty: str, successes: list[bool], served: int) -> dict[str, Any]:
    return {
        "task": "brick",
        "difficulty": difficulty,
        "condition": condition,
        "planner": "prior",
        "executor": "symbolic",
        "episodes": len(successes),
        "seed": 1,
        "success_rate": sum(successes) / len(successes),
        "prompt_tokens": 100.0,
        "memory_tokens": 10.0,
        "curve": [
            {"index": i, "success": s, "rho": None, "principles": served}
            for i, s in enumerate(successes)
        ],
    }


NONE = [True, False] * 20
RUN = [
    _cell("none", "medium", NONE, 0),
    _cell("physmem", "medium", [True, True, False, True] * 10, 3),
    _cell("no-episodic", "medium", NONE, 0),  # no memory by construction: the same curve
    _cell("oracle-rules", "medium", [True] * 36 + [False] * 4, 9),
]


def test_the_upper_bound_is_the_last_row_and_the_empty_ablation_is_marked() -> None:
    lines = table(list(RUN)).splitlines()
    rows = [line for line in lines[2:] if line.startswith("| ")]
    assert rows[0].startswith("| No Memory |")
    assert rows[3].startswith("| Oracle rules (upper bound) | 90%")
    assert rows[2].startswith("| w/o Episodic * |")
    assert any(line.startswith("\\* w/o Episodic: no experiences") for line in lines)


def test_each_row_reads_as_a_share_of_the_headroom() -> None:
    shares = headroom(RUN).splitlines()
    assert shares[0] == "| share of the headroom | medium |"
    assert "| PhysMem (full) | 62% |" in shares  # (75 - 50) / (90 - 50), rounded to even
    assert "| w/o Episodic * | 0% |" in shares


def test_identical_curves_are_drawn_once_and_the_references_as_bands(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    figure = _learning(RUN, ["medium"], ["physmem", "no-episodic"], plt)
    labels = figure.axes[0].get_legend_handles_labels()[1]
    plt.close(figure)
    assert labels == ["no memory = no-episodic (50%)", "oracle rules (upper bound) (90%)",
                      "physmem (75%)"]  # fmt: skip
    written = write_plots(RUN, tmp_path, "run")
    assert [p.name for p in written] == ["run-learning.png", "run-scaling.png"]


def test_the_halves_show_when_a_row_learns() -> None:
    lines = halves(RUN).splitlines()
    assert lines[0] == "| condition | medium 1-20 | medium 21-40 | probes, medium |"
    assert "| PhysMem (full) | 75% | 75% | - |" in lines
    late = _cell("physmem", "medium", [False] * 20 + [True] * 20, 3)
    late["probe_share"] = 0.012
    assert "| PhysMem (full) | 0% | 100% | 1.2% |" in halves([late])


def test_waste_counts_the_kinds_some_row_wastes_actions_on() -> None:
    rows = [dict(c) for c in RUN]
    for row, blocked in zip(rows, (4.9, 0.7, 4.9, 0.5), strict=True):
        row["failures"] = {"insert_blocked": blocked, "done_not_finished": 0.01}
        row["mean_steps"] = 20.0 - blocked
    lines = waste(rows, "medium").splitlines()
    assert lines[0] == "| medium: condition | blocked insert | steps | success |"
    assert lines[-1] == "| Oracle rules (upper bound) | 0.50 | 19.5 | 90% |"
    assert waste(rows, "hard") == ""
    assert waste(RUN, "medium") == ""


def test_the_drift_table_reads_each_seed_and_marks_what_never_happened() -> None:
    def report(stale: int, until: int | None, count: int, worst: int) -> dict[str, Any]:
        return {
            "stale_principles_at_drift": stale,
            "episodes_until_no_stale_principle": until,
            "contradictions_until_no_stale_principle": count,
            "contradictions_per_stale_principle": {"a": worst, "b": 0} if stale else {},
            "episodes_until_stale_unserved": until,
            "contradictions_until_stale_unserved": count,
            "success_before": 0.9,
            "success_after": 0.675,
            "probe_share_before": 0.016,
        }

    learner = {**RUN[1], "drift_by_seed": [report(2, 1, 4, 3), report(1, None, 40, 40)]}
    floor = {**RUN[0], "drift_by_seed": [report(0, 0, 0, 0), report(0, 0, 0, 0)]}
    lines = drift([floor, learner, RUN[3]]).splitlines()
    assert len(lines) == 4  # the head, its rule and the two rows with drift reports
    assert lines[2].startswith("| No Memory | 0 / 0 | - / - | - / - | - / - | 90% / 90% |")
    assert lines[3] == (
        "| PhysMem (full) | 2 / 1 | 1 (4) / never (40) | 3 / 40 | 1 (4) / never (40) "
        "| 90% / 90% | 68% / 68% | 1.6% / 1.6% |"
    )
    assert drift(RUN) == ""
