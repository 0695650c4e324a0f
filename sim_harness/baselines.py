"""The baselines the paper compares PhysMem with, behind the same interface as every memory.

- ``direct``: the k stored experiences most similar to the candidate (same action type), used
  as they are: each votes for its own outcome, weighted by similarity.
- ``token``: the full history of the last episodes in the context: every past step with the
  same action text votes.
- ``reflexion``: after each episode a reflection on it, as a model would write it: the full
  condition of its most common failure (or of what worked); the last three are applied
  unverified.
"""

from __future__ import annotations

import json
from collections import Counter, deque
from collections.abc import Mapping, Sequence
from typing import Any

from physmem_client import MemoryClient
from physmem_client.predicates import compile_predicate

from sim_harness.memory import (
    Candidate,
    MemoryRule,
    Recorded,
    Step,
    Vote,
    asked,
    rule_votes,
    state_key,
)


class Direct(Recorded):
    """Top-k raw experiences by state similarity, fetched back from the service."""

    name = "direct"

    def __init__(self, client: MemoryClient, k: int = 5) -> None:
        super().__init__(client, {"episodic": False}, links="none")
        self.k = k
        self.seen: list[tuple[str, frozenset[str], bool, str]] = []
        self._nearest: dict[tuple[str, str], list[tuple[frozenset[str], bool, str]]] = {}

    def begin(self, episode: str) -> None:
        self._nearest = {}  # what is stored changes only when an episode ends

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        for stored in self.client.experiences(episode=episode, limit=500):
            features = frozenset(_features(stored.symbolic_state))
            worked = bool(stored.outcome.get("success"))
            self.seen.append(
                (stored.action["type"], features, worked, stored.action.get("text", ""))
            )

    def nearest(
        self, action_type: str, state: Mapping[str, Any]
    ) -> list[tuple[frozenset[str], bool, str]]:
        """The k stored experiences of this action type most similar to ``state``."""
        key = state_key(action_type, state)
        found = self._nearest.get(key)
        if found is None:
            mine = frozenset(_features(state))
            scored = [
                (len(mine & features) / (len(mine | features) or 1), features, success, text)
                for kind, features, success, text in self.seen
                if kind == action_type
            ]
            scored.sort(key=lambda item: -item[0])
            found = self._nearest[key] = [(f, ok, text) for _, f, ok, text in scored[: self.k]]
        return found

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        top = self.nearest(action_type, state)
        # The planner weighs each by how alike it looks to the state as it reads it; k
        # experiences together weigh as much as one rule: their mean outcome, by similarity.
        mine = frozenset(_features(state if seen is None else seen))
        share = 1 / max(1, len(top))
        return [
            Vote("success" if ok else "failure", share * len(mine & f) / (len(mine | f) or 1))
            for f, ok, _ in top
        ]

    def prompt_text(self, candidates: Sequence[Candidate]) -> str:
        lines = {
            f"- {text}: {'worked' if ok else 'failed'}"
            for action_type, state in asked(candidates)
            for _, ok, text in self.nearest(action_type, state)
        }
        return "Similar past attempts:\n" + "\n".join(sorted(lines)) if lines else ""


class TokenMemory(Recorded):
    """The whole recent history in the context: every past step with the same words votes."""

    name = "token"

    def __init__(self, client: MemoryClient, window: int = 20) -> None:
        super().__init__(client, {"episodic": False}, links="none")
        self.history: deque[list[tuple[str, bool]]] = deque(maxlen=window)
        self._current: list[tuple[str, bool]] = []

    def observe(self, step: Step) -> None:
        super().observe(step)
        self._current.append((step.action_text, step.success))

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        self.history.append(self._current)
        self._current = []

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        outcomes = [ok for steps in self.history for text, ok in steps if text == action_text]
        # The history together weighs as much as one rule: the mean outcome of these words.
        share = 1 / max(1, len(outcomes))
        return [Vote("success" if ok else "failure", share) for ok in outcomes]

    def prompt_text(self, candidates: Sequence[Candidate]) -> str:
        episodes = [
            f"Episode {n}: " + "; ".join(f"{t} ({'ok' if ok else 'failed'})" for t, ok in steps)
            for n, steps in enumerate(self.history, 1)
        ]
        return "\n".join(episodes)


class Reflexion(Recorded):
    """A reflection after each episode, kept unverified; the last three are applied."""

    name = "reflexion"

    def __init__(self, client: MemoryClient, keep: int = 3) -> None:
        super().__init__(client, {"episodic": False}, links="none")
        self.reflections: deque[MemoryRule] = deque(maxlen=keep)
        self._episode: list[Step] = []

    def observe(self, step: Step) -> None:
        super().observe(step)
        self._episode.append(step)

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        reflection = reflect(self._episode, success)
        if reflection is not None:
            self.reflections.append(reflection)
        self._episode = []

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        return rule_votes(list(self.reflections), action_type, state if seen is None else seen)

    def prompt_text(self, candidates: Sequence[Candidate]) -> str:
        return "\n".join(f"- {r.text}" for r in self.reflections)


def _condition(state: Mapping[str, Any]) -> tuple[list[dict[str, Any]], list[str]]:
    """What a reflection reads off a state: where the brick was, how it was turned, whether
    something blocked it and whether its dependencies were in, as conditions and as words."""
    if not state.get("target_signature"):
        pieces = state.get("remaining_pieces")
        if pieces:
            return [{"key": "remaining_pieces", "op": "nonempty"}], ["pieces were left"]
        return [], []
    location = state.get("target_location", "")
    orientation = state.get("target_orientation", "")
    blocked = bool(state.get("target_blocked_by_colors"))
    ready = bool(state.get("dependencies_satisfied"))
    conditions = [
        {"key": "target_location", "op": "eq", "value": location},
        {"key": "target_orientation", "op": "eq", "value": orientation},
        {"key": "target_blocked_by_colors", "op": "nonempty" if blocked else "empty"},
        {"key": "dependencies_satisfied", "op": "eq", "value": ready},
    ]
    words = [
        f"the brick was {'in the ' + location if location != 'table' else 'on the table'}",
        f"{orientation}",
        "with a brick above it" if blocked else "with nothing above it",
        "and the bricks it depends on were in"
        if ready
        else "and a brick it depends on was missing",
    ]
    return conditions, words


def reflect(steps: Sequence[Step], success: bool) -> MemoryRule | None:
    """What a model reflecting on one episode would write: the full condition of the failure
    it saw most (the action, with where the brick was, how it was turned, what blocked it and
    whether its dependencies were in, as the state showed them); or, after a clean success,
    the condition of its first good insert."""
    failures: Counter[tuple[str, str]] = Counter()
    examples: dict[tuple[str, str], Step] = {}
    for s in steps:
        if s.success:
            continue
        key = (s.action_type, json.dumps(_condition(s.state)[0], sort_keys=True))
        failures[key] += 1
        examples.setdefault(key, s)
    if failures:
        chosen = examples[failures.most_common(1)[0][0]]
        kind, expect = chosen.action_type, "failure"
        conditions, words = _condition(chosen.state)
        text = f"{kind} failed when {', '.join(words)}; avoid {kind} then."
    elif success:
        good = next((s for s in steps if s.action_type == "insert" and s.success), None)
        if good is None:
            return None
        kind, expect = "insert", "success"
        conditions, words = _condition(good.state)
        text = f"Inserting worked when {', '.join(words)}; prefer it then."
    else:
        return None
    when = {"all": conditions} if conditions else {}
    return MemoryRule(
        frozenset({kind}), compile_predicate(when), expect, 0.7, "principle", "", text
    )


def _features(state: Mapping[str, Any]) -> list[str]:
    found = []
    for key, value in sorted(state.items()):
        if isinstance(value, list):
            found.append(f"{key}:{'some' if value else 'none'}")
            found.extend(f"{key}={item}" for item in value)
        else:
            found.append(f"{key}={value}")
    return found
