"""`prior`: a frozen stochastic policy standing in for a vision-language planner.

Its base behaviour is what such a planner does on this task without memory: it picks bricks in
no particular order, often misses that a brick lies on its side, retries an insert that just
failed, rarely thinks of taking a brick back out (and having done so, sometimes puts it
straight back in), and now and then declares itself done too early. It knows nothing of the
dependency graph.

It reads memory the way a planner reads a prompt: every candidate action gets the votes of
memory on the state that action would act in (a pick also hears what memory says of inserting
that brick next, at half weight). A vote that expects failure lowers the candidate, one that
expects success raises it, by the vote's weight; a hypothesis under test counts half. Two
imperfections are parameters: each feature of a state is misread with ``grounding_noise``, and
a decision follows memory only with probability ``compliance``.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

from sim_harness.bricks.board import COLORS
from sim_harness.memory import Memory, Vote


@dataclass(frozen=True)
class PriorParams:
    """The documented calibration (sim_harness/README.md), set once and not to be touched:
    with no memory, through its own decision errors, the planner lands near the paper's
    no-memory rates (easy 83%, medium 53%, hard 28%) within the step limit of
    ``sim_harness.bricks.generator``. The last four are how it reads memory, the same for
    every condition."""

    notice_lying: float = 0.15  # reorients a lying brick in hand before inserting it
    retry_failed: float = 0.75  # tries again an insert that has just failed
    remove_when_stuck: float = 0.6  # weight of taking a brick out after a failure
    remove_otherwise: float = 0.02
    keep_removed: float = 2.0  # weight of putting down a brick just taken out (putting it back: 1)
    revisit: float = 0.35  # weight of picking the brick it has just put down
    done_early: float = 0.004  # probability, per decision with the hand empty, of "done"
    grounding_noise: float = 0.05
    compliance: float = 0.9
    strength: float = 2.5  # how far one full-weight vote moves a candidate (log odds)
    prefer_weight: float = 0.3  # a vote for success counts this much of a warning
    testing_weight: float = 0.5
    lookahead: float = 0.5

    def as_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def reading_of(params: Any) -> PriorParams:
    """How a task's prior planner weighs memory's votes: its parameters that share a name
    with the brick planner's, the brick planner's defaults for the rest."""
    names = {f.name for f in fields(PriorParams)}
    return PriorParams(
        **{f.name: getattr(params, f.name) for f in fields(params) if f.name in names}
    )


@dataclass(frozen=True)
class Choice:
    text: str
    applied: tuple[tuple[str, str], ...]
    probe_of: str | None = None  # the rule whose probe this action takes


def _misread(state: Mapping[str, Any], noise: float, rng: random.Random) -> dict[str, Any]:
    if noise <= 0:
        return dict(state)
    seen: dict[str, Any] = {}
    for key, value in state.items():
        if key == "action_type" or rng.random() >= noise:
            seen[key] = value
        elif isinstance(value, bool):
            seen[key] = not value
        elif isinstance(value, list):
            seen[key] = [] if value else [rng.choice(COLORS)]
        elif value in ("lying", "upright"):
            seen[key] = "upright" if value == "lying" else "lying"
        else:
            seen[key] = value
    return seen


def memory_factor(votes: Sequence[Vote], params: PriorParams, scale: float = 1.0) -> float:
    total = 0.0
    for vote in votes:
        sign = params.prefer_weight if vote.expect == "success" else -1.0
        weight = vote.weight * (params.testing_weight if vote.testing else 1.0)
        total += sign * weight
    return math.exp(params.strength * scale * max(-3.0, min(3.0, total)))


class PriorPlanner:
    name = "prior"

    def __init__(self, params: PriorParams | None = None) -> None:
        self.params = params or PriorParams()
        self._lifted = ""  # the brick its last choice took out of the board, if any

    def _base(
        self,
        text: str,
        state: Mapping[str, Any],
        history: Sequence[tuple[str, bool]],
        lying_in_hand: bool,
        notices: bool,
    ) -> float:
        p = self.params
        kind = str(state["action_type"])
        last_text, last_ok = history[-1] if history else ("", True)
        failed_recently = any(not ok for _, ok in history[-3:])
        if kind == "insert":
            if lying_in_hand and notices:
                return 0.1
            return p.retry_failed if (last_text == text and not last_ok) else 1.0
        if kind == "reorient":
            return 3.0 if lying_in_hand and notices else 0.03
        if kind == "putdown":
            if last_text.startswith("insert") and not last_ok:
                return 1 - p.retry_failed
            return p.keep_removed if last_ok and last_text == f"pick up {self._lifted}" else 0.08
        if kind == "pick":
            if state.get("target_location") == "board":
                return p.remove_when_stuck if failed_recently else p.remove_otherwise
            color = text.split()[-1]
            return p.revisit if last_text == f"put down {color}" else 1.0
        return 0.01

    def choose(
        self,
        candidates: Sequence[tuple[str, dict[str, Any], dict[str, Any] | None]],
        history: Sequence[tuple[str, bool]],
        memory: Memory,
        rng: random.Random,
    ) -> Choice:
        """One action from ``candidates`` (text, state it acts in, state of the insert a pick
        would lead to); ``history`` is this episode's (action, worked) so far."""
        p = self.params
        lying_in_hand = any(
            s["action_type"] == "reorient" and s.get("target_orientation") == "lying"
            for _, s, _ in candidates
        )
        notices = rng.random() < p.notice_lying
        listens = rng.random() < p.compliance
        # Declaring "done" is a belief about the whole board, not a move that competes with
        # the others: it has a probability of its own, which memory can lower or raise, and
        # does not grow because memory warns against every other move.
        done = [c for c in candidates if c[1]["action_type"] == "done"]
        if done:
            text, state, _ = done[0]
            votes = memory.votes("done", text, state) if listens else []
            if rng.random() < min(1.0, p.done_early * memory_factor(votes, p)):
                return Choice(
                    text, tuple((v.tier, v.rule_id) for v in votes if v.rule_id and v.tier)
                )
            candidates = [c for c in candidates if c[1]["action_type"] != "done"]
        if listens:
            # Memory asks for a targeted test: the planner that follows memory takes it.
            for text, state, _ in candidates:
                probe = memory.probe(str(state["action_type"]), state)
                if probe is not None:
                    self._lifted = (
                        text.split()[-1] if state.get("target_location") == "board" else ""
                    )
                    return Choice(text, (), probe)
        weights: list[float] = []
        applied: list[list[tuple[str, str]]] = []
        for text, state, then in candidates:
            weight = self._base(text, state, history, lying_in_hand, notices)
            used: list[tuple[str, str]] = []
            if listens:
                seen = _misread(state, p.grounding_noise, rng)
                votes = memory.votes(str(state["action_type"]), text, state, seen)
                weight *= memory_factor(votes, p)
                used = [(v.tier, v.rule_id) for v in votes if v.rule_id and v.tier]
                if then is not None:
                    ahead = _misread(then, p.grounding_noise, rng)
                    votes = memory.votes("insert", "", then, ahead)
                    weight *= memory_factor(votes, p, p.lookahead)
            weights.append(weight)
            applied.append(used)
        index = rng.choices(range(len(candidates)), weights=weights, k=1)[0]
        text, state, _ = candidates[index]
        self._lifted = text.split()[-1] if state.get("target_location") == "board" else ""
        return Choice(text, tuple(dict.fromkeys(applied[index])))
