"""`prior` for parts organization: a frozen placement policy standing in for a
vision-language planner.

Without memory it packs the way such a planner does before it has handled these parts: it
fills the tray from the left, keeps the part as it comes (rotation 0) more often than not,
and, told that parts may share cells, reaches over cells already covered to save space
without knowing which shapes can interlock; now and then it misreads the grid and gives
cells off its edge or past the selectable window. It knows nothing of the parts' height
profiles.

It reads memory as the brick and ball planners do: each candidate placement gets the votes
of the rules served for the state it would act in (``memory_factor``), with the same
grounding noise and compliance.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from sim_harness.memory import Memory
from sim_harness.planners.prior import Choice, PriorParams, memory_factor, reading_of


@dataclass(frozen=True)
class PartsPriorParams:
    """The documented calibration (sim_harness/README.md): with no memory, on the standard
    tray, through these decision errors alone the planner lands near the paper's no-memory
    parts score. The last five are how it reads memory, as in ``PriorParams``."""

    leftmost: float = 0.5  # log weight lost per column to the right
    keep_rotation: float = 3.0  # weight of rotation 0 (the others: 1)
    overlap: float = 0.15  # weight per cell shared with a part already placed
    notice_invalid: float = 0.7  # checks its cells against the grid and the window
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
    (a yes taken for a no, a count or a height one off)."""
    seen: dict[str, Any] = {}
    for key, value in state.items():
        if key == "action_type" or rng.random() >= noise:
            seen[key] = value
        elif isinstance(value, bool):
            seen[key] = not value
        elif isinstance(value, int) and key != "rotation":
            seen[key] = max(0, value + rng.choice((-1, 1)))
        else:
            seen[key] = value
    return seen


class PartsPriorPlanner:
    name = "prior"

    def __init__(self, params: PartsPriorParams | None = None) -> None:
        self.params = params or PartsPriorParams()
        self._reading = self.params.reading()

    def _base(self, state: Mapping[str, Any], checks: bool) -> float:
        p = self.params
        weight = math.exp(-p.leftmost * (int(state.get("column", 1)) - 1))
        weight *= p.keep_rotation if state.get("rotation") == 0 else 1.0
        weight *= p.overlap ** int(state.get("shared_cells", 0))
        if checks and not state.get("in_window", True):
            weight *= 0.02
        return weight

    def choose(
        self,
        candidates: Sequence[tuple[str, dict[str, Any], dict[str, Any] | None]],
        history: Sequence[tuple[str, bool]],
        memory: Memory,
        rng: random.Random,
    ) -> Choice:
        """One placement from ``candidates`` (text, the state it acts in, unused)."""
        p = self.params
        checks = rng.random() < p.notice_invalid
        listens = rng.random() < p.compliance
        tried = {text for text, worked in history if not worked}
        if listens:
            for text, state, _ in candidates:
                probe = memory.probe("place", state)
                if probe is not None:
                    return Choice(text, (), probe)
        weights: list[float] = []
        applied: list[list[tuple[str, str]]] = []
        for text, state, _ in candidates:
            # It does not give the very plan that has just failed again.
            weight = 0.0 if text in tried else self._base(state, checks)
            used: list[tuple[str, str]] = []
            if listens and weight > 0:
                seen = _misread(state, p.grounding_noise, rng)
                votes = memory.votes("place", text, state, seen)
                weight *= memory_factor(votes, self._reading)
                used = [(v.tier, v.rule_id) for v in votes if v.rule_id and v.tier]
            weights.append(weight)
            applied.append(used)
        if not any(weights):
            weights = [1.0] * len(candidates)
        index = rng.choices(range(len(candidates)), weights=weights, k=1)[0]
        return Choice(candidates[index][0], tuple(dict.fromkeys(applied[index])))
