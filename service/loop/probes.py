"""Targeted tests (DESIGN 3b): when a principle should be tried once more on purpose.

A principle that forbids an action keeps the planner from the very observation that could
refute it. So a principle whose condition has not been tried for a while, or whose last
observation contradicted it, is offered as a probe on a context read it applies to; a small
budget keeps probes a small share of what the planner is told.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

BUDGET_WINDOW = 100


def probe_reason(
    tried_episode: int, recent: Sequence[bool], clock: int, after_episodes: int
) -> str | None:
    """Why a principle wants a probe now, or None."""
    if recent and not recent[-1]:
        return "its last observation contradicted it"
    idle = clock - tried_episode
    if idle >= after_episodes:
        return f"not tried for {idle} episode{'' if idle == 1 else 's'}"
    return None


class Budget:
    """At most ``share`` of any ``window`` consecutive reads carry a probe."""

    def __init__(self, share: float, window: int = BUDGET_WINDOW) -> None:
        self.quota = math.floor(share * window + 1e-9)
        self._carried: deque[bool] = deque(maxlen=window)

    def allows(self) -> bool:
        return sum(self._carried) < self.quota

    def note(self, carried: bool) -> None:
        self._carried.append(carried)
