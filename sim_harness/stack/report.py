"""The stacking task's table and learning curves (sim_harness/scored.py), with the paper's
stacking figures beside ours."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim_harness.scored import LABELS, scored_table, write_scored_plots

# The paper's only stacking figures given as numbers (its Table 2, unseen stones): no prior
# and no adaptation (no memory) 6.7 and 4/10; adaptation alone (memory from scratch) 8.3, 7/10.
PAPER = {"none": (6.7, 0.4), "physmem": (8.3, 0.7)}


def _paper(stones: str, condition: str) -> tuple[str, str | None]:
    paper = PAPER.get(condition)
    return ("-", None) if paper is None else (f"{paper[0]}", f"{paper[1]:.0%}")


def stack_table(results: Sequence[dict[str, Any]]) -> str:
    return scored_table(results, "stones", _paper, paper_success=True)


def write_stack_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    lines = {LABELS[condition]: score for condition, (score, _) in PAPER.items()}
    return write_scored_plots(results, folder, stem, "Balanced stacking", lines)
