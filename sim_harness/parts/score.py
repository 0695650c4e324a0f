"""The parts task's scoring: feedback per placement, the failure limits, and the packing
score at the end (the paper's normalised occupancy)."""

from __future__ import annotations

SAFE = 1  # placed in a safe configuration
COLLISION = -1  # a valid plan that met another part (or did not settle flat)
INVALID = -2  # cells off the grid, not the part's shape, or outside the window
PART_FAILURES = 3  # after this many failures on one part, it is skipped
EPISODE_FAILURES = 5  # the episode ends at this many failures
PACKING_MAX = 5.0


def feedback(tag: str | None) -> int:
    if tag is None:
        return SAFE
    return INVALID if tag == "invalid" else COLLISION


def packing_score(occupied: int, least: int, most: int) -> float:
    """5 for the least occupancy a packing can reach, 0 for the most, linear between."""
    share = (occupied - least) / (most - least)
    return PACKING_MAX - PACKING_MAX * min(1.0, max(0.0, share))
