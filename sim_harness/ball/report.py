"""The ball task's table and learning curves (sim_harness/scored.py), with the paper's
no-memory and full-memory figures beside ours."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim_harness.scored import LABELS, scored_table, write_scored_plots

# The paper's ball figures (its Figure 5): mean score without memory, with half of the
# experience, and with all of it.
PAPER_SCORE = {"none": 0.7, "physmem-50": 11.0, "physmem": 14.7}


def _paper(ball: str, condition: str) -> tuple[str, str | None]:
    score = PAPER_SCORE.get(condition) if ball == "soccer" else None
    return ("-" if score is None else str(score)), None


def ball_table(results: Sequence[dict[str, Any]]) -> str:
    return scored_table(results, "ball", _paper)


def write_ball_plots(results: Sequence[dict[str, Any]], folder: Path, stem: str) -> list[Path]:
    lines = {LABELS[condition]: score for condition, score in PAPER_SCORE.items()}
    return write_scored_plots(results, folder, stem, "Ball navigation", lines)
