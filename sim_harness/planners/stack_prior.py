"""`prior` for balanced stacking: a frozen stacking policy standing in for a vision-language
planner.

Without memory it stacks the way such a planner does before it has touched these stones: big
stones first whatever their surface (it does not know the friction order), on the middle of
the top stone mostly but not always, half as likely to try again a placement that has just
fallen as another, and it only sometimes notices that a stone's round or
ridged top can carry nothing (an egg, a branch, a standing bar) or that a pentagon's top
slopes. It knows nothing of where a stone's mass sits.

It reads memory as the brick and ball planners do: each candidate placement gets the votes of
the rules served for the state it would act in (``memory_factor``), with the same grounding
noise and compliance; a placement also hears, at ``lookahead`` weight, what memory says of
setting a stone on the one it places (so a rule against stacking on eggs keeps eggs out of
the base).
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from sim_harness.memory import Memory
from sim_harness.planners.prior import Choice, PriorParams, memory_factor, reading_of
from sim_harness.stack.score import STONES
from sim_harness.stack.stones import TOP, lean_after_deg, shape_key, top_area_cm2

CARRIES_NOTHING = ("curved", "ridge")


@dataclass(frozen=True)
class StackPriorParams:
    """The documented calibration (sim_harness/README.md): with no memory, on the seen
    stones, through these decision errors alone the planner lands near the paper's only
    no-memory stacking figure. The last six are how it reads memory, as in ``PriorParams``."""

    large_first: float = 3.0  # weight of a large stone (medium: ``medium_first``, small: 1)
    medium_first: float = 1.7
    off_centre: float = 0.15  # weight of a 15 mm offset (the middle: 1)
    far_off_centre: float = 0.05  # of a 30 mm offset
    notice_top: float = 0.9  # sees that a stone's top can carry nothing, or slopes
    retry_fallen: float = 0.5  # weight of trying again the very placement that just fell
    grounding_noise: float = 0.05
    compliance: float = 0.9
    strength: float = 2.5
    prefer_weight: float = 0.3
    testing_weight: float = 0.5
    lookahead: float = 0.5

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def reading(self) -> PriorParams:
        """How it weighs memory's votes (the brick planner's parameters of the same name)."""
        return reading_of(self)


def _misread(state: Mapping[str, Any], noise: float, rng: random.Random) -> dict[str, Any]:
    """The state as the planner reads it: each number misjudged with probability ``noise``
    (off by up to a third); names are read right."""
    seen: dict[str, Any] = {}
    for key, value in state.items():
        if rng.random() >= noise or isinstance(value, (bool, str)):
            seen[key] = value
        elif isinstance(value, int):
            seen[key] = round(value * rng.uniform(0.67, 1.33))
        elif isinstance(value, float):
            seen[key] = round(value * rng.uniform(0.67, 1.33), 2)
        else:
            seen[key] = value
    return seen


class StackPriorPlanner:
    name = "prior"

    def __init__(self, params: StackPriorParams | None = None) -> None:
        self.params = params or StackPriorParams()
        self._reading = self.params.reading()

    def _base(self, state: Mapping[str, Any], notices: bool) -> float:
        top = TOP.get(shape_key(str(state.get("shape")), str(state.get("orientation"))))
        more = int(state.get("layer", STONES)) < STONES
        p = self.params
        size = {"L": p.large_first, "M": p.medium_first}.get(str(state.get("size")), 1.0)
        offset = {15: p.off_centre, 30: p.far_off_centre}.get(int(state.get("offset_mm", 0)), 1.0)
        weight = size * offset
        if notices and more and top in CARRIES_NOTHING:
            weight *= 0.05
        if notices and more and top == "tilted":
            weight *= 0.3
        return weight

    def _then(self, state: Mapping[str, Any]) -> dict[str, Any] | None:
        """What a stone set on this one would act in, as far as it is known before that
        stone is chosen (None: this is the last); its lean is added by ``_leaning``."""
        layer = int(state.get("layer", STONES))
        if layer >= STONES or "shape" not in state:
            return None
        shape, orientation = str(state["shape"]), str(state["orientation"])
        return {
            "action_type": "stack",
            "layer": layer + 1,
            "offset_mm": 0,
            "offset_share": 0.0,
            "support_surface": state["surface"],
            "support_shape": shape,
            "support_top": TOP[shape_key(shape, orientation)],
            "support_top_area_cm2": top_area_cm2(shape, orientation, str(state["size"])),
        }

    @staticmethod
    def _leaning(then: Mapping[str, Any], state: Mapping[str, Any]) -> dict[str, Any]:
        """``then`` with the lean the next stone would meet, judged from ``state`` (the
        tower's lean as the planner reads it now, and this stone's top), so a rule that
        speaks of the lean a stone meets (a slippery stone on a leaning top) also reaches
        back to the stone that makes it lean. Added after the misreading: the planner reads
        the lean once per decision, not once more per guess."""
        lean = lean_after_deg(
            float(state.get("tower_tilt_deg", 0)), str(state["shape"]), str(state["orientation"])
        )
        return {**then, "tower_tilt_deg": round(lean)}

    def choose(
        self,
        candidates: Sequence[tuple[str, dict[str, Any], dict[str, Any] | None]],
        history: Sequence[tuple[str, bool]],
        memory: Memory,
        rng: random.Random,
    ) -> Choice:
        """One placement from ``candidates`` (text, the state it acts in, unused)."""
        p = self.params
        notices = rng.random() < p.notice_top
        listens = rng.random() < p.compliance
        if listens:
            for text, state, _ in candidates:
                probe = memory.probe("stack", state)
                if probe is not None:
                    return Choice(text, (), probe)
        weights: list[float] = []
        applied: list[list[tuple[str, str]]] = []
        last, worked = history[-1] if history else ("", True)
        for text, state, _ in candidates:
            weight = self._base(state, notices)
            if text == last and not worked:
                weight *= p.retry_fallen
            used: list[tuple[str, str]] = []
            if listens:
                seen = _misread(state, p.grounding_noise, rng)
                votes = memory.votes("stack", text, state, seen)
                weight *= memory_factor(votes, self._reading)
                used = [(v.tier, v.rule_id) for v in votes if v.rule_id and v.tier]
                then = self._then(state)
                if then is not None:
                    read = self._leaning(_misread(then, p.grounding_noise, rng), seen)
                    then = self._leaning(then, state)
                    ahead = memory.votes("stack", "", then, read)
                    weight *= memory_factor(ahead, self._reading, p.lookahead)
            weights.append(weight)
            applied.append(used)
        index = rng.choices(range(len(candidates)), weights=weights, k=1)[0]
        return Choice(candidates[index][0], tuple(dict.fromkeys(applied[index])))
