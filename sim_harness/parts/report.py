"""The parts task's table and learning curves (sim_harness/scored.py), with the paper's
figures beside ours."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim_harness.scored import scored_table, write_scored_plots

# The paper's parts figures (its Figure 5): flat near 0 without memory; with full memory
# from -1 in the first episodes to 9.7 at the end.
PAPER = {"none": "~0", "physmem": "-1 -> 9.7"}
PAPER_LINES = {"No Memory": 0.0, "PhysMem, end": 9.7}


def _paper(tray: str, condition: str) -> tuple[str, str | None]:
    return (PAPER.get(condition, "-") if tray == "standard" else "-"), None


def parts_table(results: Sequence[dict[str, Any]]) -> str:
    return scored_table(results, "tray", _paper)


def write_parts_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    return write_scored_plots(results, folder, stem, "Parts organization", PAPER_LINES)
