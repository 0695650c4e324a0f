"""The task's score, step by step, and when an episode ends (the paper's Appendix F rules)."""

from __future__ import annotations

from dataclasses import dataclass

MAX_STEPS = 6
UNSAFE_IN_A_ROW = 3
MOVED_MM = 10.0  # a ball that travelled less did not move


@dataclass(frozen=True)
class StepEvents:
    """What one output of the planner came to."""

    step: int  # 1-based
    unsafe: bool  # a start or end point in the safety mask: the push was not run
    travelled_mm: float = 0.0
    collided: bool = False
    through_hole: bool = False  # past the archway for the first time in the episode
    on_target: bool = False
    off_table: bool = False
    stuck: bool = False


def step_score(events: StepEvents) -> int:
    """+1 the ball moved, -2 a collision, -2 an unsafe point, +3 through the hole, and on
    reaching the target at step i, +5 plus 2 (6 - i)."""
    if events.unsafe:
        return -2
    score = 0
    if events.travelled_mm >= MOVED_MM:
        score += 1
    if events.collided:
        score -= 2
    if events.through_hole:
        score += 3
    if events.on_target:
        score += 5 + 2 * (MAX_STEPS - events.step)
    return score


def finished(events: StepEvents, unsafe_in_a_row: int) -> bool:
    """The episode ends on the target, after three unsafe outputs in a row, at the step
    limit, with the ball off the table, or stuck on the bottom block (out of reach)."""
    return (
        events.on_target
        or unsafe_in_a_row >= UNSAFE_IN_A_ROW
        or events.step >= MAX_STEPS
        or events.off_table
        or events.stuck
    )
