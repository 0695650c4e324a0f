"""The task's score, placement by placement, and when an episode ends (the paper's
Balanced Stacking rules: +i for a stone that stays on layer i, -2 for each stone that falls).

A stone that falls alone (the tower under it stands) is taken back to the table and may be
tried again. An episode ends when all five stones stand (a success), when a placement makes a
stone of the tower fall (a collapse: the paper's safety monitor ends the episode), after
``MAX_PLACEMENTS`` placements, or after ``MAX_INVALID`` outputs in a row that name no
offered placement.
"""

from __future__ import annotations

from dataclasses import dataclass

STONES = 5
MAX_PLACEMENTS = 8  # five stones and three falls
MAX_INVALID = 3
FALL_PENALTY = 2


@dataclass(frozen=True)
class PlacementEvents:
    """What one output of the planner came to."""

    layer: int  # the layer the stone was placed on (1: the base)
    fallen: int = 0  # stones that fell, the placed one included
    invalid: bool = False  # not one of the offered placements: nothing was placed
    collapsed: bool = False  # a stone of the tower under it fell too
    placements: int = 1  # placements so far in the episode, this one included


def step_score(events: PlacementEvents) -> int:
    if events.invalid:
        return 0
    if events.fallen:
        return -FALL_PENALTY * events.fallen
    return events.layer


def finished(events: PlacementEvents, invalid_in_a_row: int) -> bool:
    return (
        events.collapsed
        or succeeded(events)
        or events.placements >= MAX_PLACEMENTS
        or invalid_in_a_row >= MAX_INVALID
    )


def succeeded(events: PlacementEvents) -> bool:
    return not events.invalid and not events.fallen and events.layer >= STONES
