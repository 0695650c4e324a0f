"""`prior` for ball navigation: a frozen push policy standing in for a vision-language planner.

Without memory it pushes the way such a planner does before it knows the ball: hard (it
prefers high speed and the full stroke), straight at what it wants (the hole, the target)
rather than by the waypoints the course needs, and it does not always notice that a push's
point lies in the safety mask or that an obstacle stands in the way. It knows nothing of how
far this ball rolls.

It reads memory as the brick planner does: each candidate push gets the votes of the rules
served for the state it would act in (``memory_factor``), with the same grounding noise and
compliance.
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from sim_harness.memory import Memory
from sim_harness.planners.prior import Choice, PriorParams, memory_factor, reading_of

DIRECT_AIMS = ("hole", "target")


@dataclass(frozen=True)
class BallPriorParams:
    """The documented calibration (sim_harness/README.md): with no memory, on the soccer ball,
    through these decision errors alone the planner lands near the paper's no-memory ball
    figures. The last five are how it reads memory, as in ``PriorParams``."""

    high_speed: float = 3.0  # weight of a high-speed push (low: 1)
    medium_speed: float = 1.5
    full_stroke: float = 2.0  # weight of the full 150 mm stroke (short: 1)
    direct_aim: float = 3.0  # weight of aiming straight at the hole or the target (else 1)
    notice_unsafe: float = 0.1  # sees that a push's point is in the safety mask
    notice_blocked: float = 0.1  # sees that an obstacle stands between the ball and the aim
    grounding_noise: float = 0.05
    compliance: float = 0.9
    strength: float = 2.5
    prefer_weight: float = 0.3
    testing_weight: float = 0.5

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def reading(self) -> PriorParams:
        """How it weighs memory's votes (the brick planner's parameters of the same name)."""
        return reading_of(self)


def _misread(state: Mapping[str, Any], noise: float, rng: random.Random) -> dict[str, Any]:
    """The state as the planner reads it: each feature misjudged with probability ``noise``
    (a distance off by up to a third, a yes taken for a no)."""
    seen: dict[str, Any] = {}
    for key, value in state.items():
        if key == "action_type" or rng.random() >= noise:
            seen[key] = value
        elif isinstance(value, bool):
            seen[key] = not value
        elif isinstance(value, int) and key.endswith("_mm"):
            seen[key] = int(value * rng.uniform(0.67, 1.33))
        else:
            seen[key] = value
    return seen


class BallPriorPlanner:
    name = "prior"

    def __init__(self, params: BallPriorParams | None = None) -> None:
        self.params = params or BallPriorParams()
        self._reading = self.params.reading()

    def _base(self, state: Mapping[str, Any], notices: bool, sees_blocks: bool) -> float:
        p = self.params
        speed = {"high": p.high_speed, "medium": p.medium_speed}.get(str(state.get("speed")), 1.0)
        weight = speed * (p.full_stroke if state.get("stroke_mm") == 150 else 1.0)
        weight *= p.direct_aim if state.get("aim") in DIRECT_AIMS else 1.0
        if notices and not state.get("points_safe", True):
            weight *= 0.05
        if sees_blocks and not state.get("path_clear", True):
            weight *= 0.1
        return weight

    def choose(
        self,
        candidates: Sequence[tuple[str, dict[str, Any], dict[str, Any] | None]],
        history: Sequence[tuple[str, bool]],
        memory: Memory,
        rng: random.Random,
    ) -> Choice:
        """One push from ``candidates`` (text, the state it acts in, unused)."""
        p = self.params
        notices = rng.random() < p.notice_unsafe
        sees_blocks = rng.random() < p.notice_blocked
        listens = rng.random() < p.compliance
        if listens:
            for text, state, _ in candidates:
                probe = memory.probe("push", state)
                if probe is not None:
                    return Choice(text, (), probe)
        weights: list[float] = []
        applied: list[list[tuple[str, str]]] = []
        for text, state, _ in candidates:
            weight = self._base(state, notices, sees_blocks)
            used: list[tuple[str, str]] = []
            if listens:
                seen = _misread(state, p.grounding_noise, rng)
                votes = memory.votes("push", text, state, seen)
                weight *= memory_factor(votes, self._reading)
                used = [(v.tier, v.rule_id) for v in votes if v.rule_id and v.tier]
            weights.append(weight)
            applied.append(used)
        index = rng.choices(range(len(candidates)), weights=weights, k=1)[0]
        return Choice(candidates[index][0], tuple(dict.fromkeys(applied[index])))
