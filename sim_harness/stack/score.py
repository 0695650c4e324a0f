"""The task's score, placement by placement, and when an episode ends (the paper's
Balanced Stacking rules: +i for a stone that stays on layer i, -2 for each stone that falls).

An episode ends when all five stones stand (a success), when a placement makes any stone
fall (the tower is not standing as built: the collapse ends it, as the paper's safety
monitor does), or after ``MAX_INVALID`` outputs in a row that name no offered placement.
"""

from __future__ import annotations

from dataclasses import dataclass

STONES = 5
MAX_INVALID = 3
FALL_PENALTY = 2


@dataclass(frozen=True)
class PlacementEvents:
    """What one output of the planner came to."""

    layer: int  # the layer the stone was placed on (1: the base)
    fallen: int = 0  # stones that fell, the placed one included
    invalid: bool = False  # not one of the offered placements: nothing was placed


def step_score(events: PlacementEvents) -> int:
    if events.invalid:
        return 0
    if events.fallen:
        return -FALL_PENALTY * events.fallen
    return events.layer


def finished(events: PlacementEvents, invalid_in_a_row: int) -> bool:
    return (
        bool(events.fallen)
        or (not events.invalid and events.layer >= STONES)
        or invalid_in_a_row >= MAX_INVALID
    )


def succeeded(events: PlacementEvents) -> bool:
    return not events.invalid and not events.fallen and events.layer >= STONES
