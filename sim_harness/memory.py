"""Memory conditions, each behind the same small interface, all through the HTTP client.

Every condition answers one question for the planner: for this candidate action, in the state
it would act in, what does memory say? The answer is a list of votes (expects success or
failure, with a weight), so conditions differ only in what memory gives, never in how much the
planner trusts it.

- ``none``: nothing.
- ``direct``: the k stored experiences most similar to the candidate (same action type), used
  as they are: each votes for its own outcome, weighted by similarity.
- ``token``: the full history of the last episodes in the context: every past step with the
  same action text votes.
- ``reflexion``: after each episode a free-form reflection on it (its most common failure, or
  what worked); the last three are applied unverified.
- ``physmem`` and its ablations: the service's context before each decision.
- ``principles``: a fixed set of prior principles, imported once and never tested.
"""

from __future__ import annotations

import json
import math
from collections import Counter, deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from physmem_client import MemoryClient
from physmem_client.models import Action as WireAction
from physmem_client.models import Experience, Outcome, TaskCard, Transfer
from physmem_client.predicates import compile_predicate

PRIOR_PRINCIPLES = Path(__file__).parent / "data" / "prior_principles.json"
TASK = TaskCard(
    name="brick-insertion",
    description="Insert every brick into its slot in the board; some bricks block others.",
    actions=["pick", "putdown", "reorient", "insert", "done"],
    key_properties=["target_blocked_by_colors", "dependencies_satisfied", "target_orientation"],
)
ABLATIONS: dict[str, dict[str, Any]] = {
    "physmem": {},
    "no-resonance": {"resonance": False},
    "no-verification": {"verification": False},
    "no-forgetting": {"forgetting": False},
    "no-working-memory": {"working_memory": False},
    "no-folding": {"folding": False},
    "no-episodic": {"episodic": False},
}
CONDITIONS = ("none", "direct", "token", "reflexion", *ABLATIONS, "principles")
WORDS_PER_TOKEN = 0.75


def tokens(text: str) -> int:
    return math.ceil(len(text.split()) / WORDS_PER_TOKEN)


@dataclass(frozen=True)
class Vote:
    expect: str  # "success" or "failure"
    weight: float  # confidence or similarity, 0..1
    testing: bool = False  # a hypothesis still under test
    rule_id: str | None = None
    tier: str | None = None


@dataclass(frozen=True)
class Step:
    episode: str
    number: int
    action_type: str
    action_text: str
    state: dict[str, Any]
    success: bool
    error_code: int
    fail_tag: str | None
    applied: tuple[tuple[str, str], ...] = ()  # (tier, rule id) of the rules that were used


class Memory:
    """No memory: the base of every condition."""

    name = "none"
    context: Any = None  # the service's context, for memories that have one

    def begin(self, episode: str) -> None:
        return None

    def votes(self, action_type: str, action_text: str, state: Mapping[str, Any]) -> list[Vote]:
        return []

    def prompt_text(self) -> str:
        """Memory as a language-model planner reads it."""
        return ""

    def served(self) -> list[tuple[str, str, dict[str, Any]]]:
        """The rules served right now: (tier, id, when); empty for memories without rules."""
        return []

    def decided(self) -> None:
        """One decision is over (memories that gather per decision start again)."""
        return None

    def observe(self, step: Step) -> None:
        return None

    def end(self, episode: str, success: bool) -> None:
        return None

    def close(self) -> None:
        return None


@dataclass(frozen=True)
class _Rule:
    actions: frozenset[str]
    matches: Callable[[Mapping[str, Any]], bool]
    expect: str | None
    confidence: float
    tier: str
    rule_id: str
    text: str


def _rule(data: Any) -> _Rule:
    return _Rule(
        actions=frozenset(data.actions),
        matches=compile_predicate(data.when),
        expect=data.expect,
        confidence=float(data.confidence),
        tier=data.tier,
        rule_id=data.id,
        text=data.statement,
    )


def _rule_votes(rules: Sequence[_Rule], action_type: str, state: Mapping[str, Any]) -> list[Vote]:
    found = []
    for rule in rules:
        if rule.expect is None or (rule.actions and action_type not in rule.actions):
            continue
        if rule.matches(state):
            testing = rule.tier == "hypothesis"
            found.append(Vote(rule.expect, rule.confidence, testing, rule.rule_id, rule.tier))
    return found


def _experience(step: Step, client_prefix: str) -> Experience:
    return Experience(
        client_id=f"{client_prefix}-{step.episode}-{step.number}",
        episode=step.episode,
        step=step.number,
        action=WireAction(type=step.action_type, text=step.action_text),
        outcome=Outcome(success=step.success, fail_tag=step.fail_tag, error_code=step.error_code),
        symbolic_state=step.state,
        applied_principles=[rid for tier, rid in step.applied if tier == "principle"],
        applied_hypotheses=[rid for tier, rid in step.applied if tier == "hypothesis"],
    )


class _Recorded(Memory):
    """Conditions whose experiences are kept by the service, in a space of their own."""

    def __init__(self, client: MemoryClient, config: Mapping[str, Any]) -> None:
        self.client = client
        client.create_space(client.space, TASK, dict(config))
        self.buffer: list[Step] = []
        self.last_rho: float | None = None

    def observe(self, step: Step) -> None:
        self.buffer.append(step)

    def record(self) -> list[Any]:
        results = self.client.record_many([_experience(s, "sim") for s in self.buffer])
        self.buffer = []
        return results

    def _finish(self, episode: str, success: bool) -> list[Any]:
        """Record the episode's steps in one batch and end it; the record results."""
        results = self.record()
        self.last_rho = self.client.end_episode(episode, success).mean_rho
        return results

    def end(self, episode: str, success: bool) -> None:
        self._finish(episode, success)

    def close(self) -> None:
        self.client.close()


class PhysMem(_Recorded):
    """The service's memory: the context before each decision, a cycle after each episode."""

    def __init__(
        self,
        client: MemoryClient,
        name: str,
        config: Mapping[str, Any],
        learn: bool = True,
        cycle_every: int = 5,
    ) -> None:
        super().__init__(client, config)
        self.name = name
        self.learn = learn
        self.cycle_every = cycle_every
        self._since_cycle = 0
        self._surprised = False
        self._rules: list[_Rule] = []
        self._served: list[tuple[str, str, dict[str, Any]]] = []
        self._block = ""

    def begin(self, episode: str) -> None:
        # Rules change only when a cycle runs, and the harness runs cycles between episodes:
        # one read per episode serves the planner what one per decision would.
        context = self.client.context()
        self._served = [(r.tier, r.id, r.when) for r in (*context.principles, *context.hypotheses)]
        self._rules = [_rule(r) for r in (*context.principles, *context.hypotheses)]
        self._block = context.prompt_block
        self.context = context

    def served(self) -> list[tuple[str, str, dict[str, Any]]]:
        return list(self._served)

    def prompt_text(self) -> str:
        return self._block

    def votes(self, action_type: str, action_text: str, state: Mapping[str, Any]) -> list[Vote]:
        return _rule_votes(self._rules, action_type, state)

    def end(self, episode: str, success: bool) -> None:
        results = self._finish(episode, success)
        # What the scheduler does, on the episode clock: a cycle once surprises are pending
        # and ``cycle_every`` episodes have passed since the last (its debounce).
        self._surprised |= any(r.surprise for r in results)
        self._since_cycle += 1
        if self.learn and self._surprised and self._since_cycle >= self.cycle_every:
            self.client.consolidate()
            self._since_cycle, self._surprised = 0, False


class Direct(_Recorded):
    """Top-k raw experiences by state similarity, fetched back from the service."""

    name = "direct"

    def __init__(self, client: MemoryClient, k: int = 5) -> None:
        super().__init__(client, {"episodic": False})
        self.k = k
        self.seen: list[tuple[str, frozenset[str], bool, str]] = []
        self._lines: set[str] = set()

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        for stored in self.client.experiences(episode=episode, limit=500):
            features = frozenset(_features(stored.symbolic_state))
            worked = bool(stored.outcome.get("success"))
            self.seen.append(
                (stored.action["type"], features, worked, stored.action.get("text", ""))
            )

    def votes(self, action_type: str, action_text: str, state: Mapping[str, Any]) -> list[Vote]:
        mine = frozenset(_features(state))
        scored = []
        for kind, features, success, text in self.seen:
            if kind != action_type:
                continue
            union = len(mine | features) or 1
            scored.append((len(mine & features) / union, success, text))
        scored.sort(key=lambda item: -item[0])
        top = scored[: self.k]
        self._lines.update(f"- {t}: {'worked' if ok else 'failed'}" for _, ok, t in top)
        # k experiences together weigh as much as one rule: their mean outcome, by similarity.
        share = 1 / max(1, len(top))
        return [Vote("success" if ok else "failure", sim * share) for sim, ok, _ in top]

    def begin(self, episode: str) -> None:
        self._lines = set()

    def decided(self) -> None:
        self._lines = set()

    def prompt_text(self) -> str:
        return "Similar past attempts:\n" + "\n".join(sorted(self._lines)) if self._lines else ""


class TokenMemory(_Recorded):
    """The whole recent history in the context: every past step with the same words votes."""

    name = "token"

    def __init__(self, client: MemoryClient, window: int = 20) -> None:
        super().__init__(client, {"episodic": False})
        self.history: deque[list[tuple[str, bool]]] = deque(maxlen=window)
        self._current: list[tuple[str, bool]] = []

    def observe(self, step: Step) -> None:
        super().observe(step)
        self._current.append((step.action_text, step.success))

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        self.history.append(self._current)
        self._current = []

    def votes(self, action_type: str, action_text: str, state: Mapping[str, Any]) -> list[Vote]:
        outcomes = [ok for steps in self.history for text, ok in steps if text == action_text]
        # The history together weighs as much as one rule: the mean outcome of these words.
        share = 1 / max(1, len(outcomes))
        return [Vote("success" if ok else "failure", share) for ok in outcomes]

    def prompt_text(self) -> str:
        episodes = [
            f"Episode {n}: " + "; ".join(f"{t} ({'ok' if ok else 'failed'})" for t, ok in steps)
            for n, steps in enumerate(self.history, 1)
        ]
        return "\n".join(episodes)


class Reflexion(_Recorded):
    """A reflection after each episode, kept unverified; the last three are applied."""

    name = "reflexion"

    def __init__(self, client: MemoryClient, keep: int = 3) -> None:
        super().__init__(client, {"episodic": False})
        self.reflections: deque[_Rule] = deque(maxlen=keep)
        self._episode: list[Step] = []

    def observe(self, step: Step) -> None:
        super().observe(step)
        self._episode.append(step)

    def end(self, episode: str, success: bool) -> None:
        super().end(episode, success)
        reflection = _reflect(self._episode, success)
        if reflection is not None:
            self.reflections.append(reflection)
        self._episode = []

    def votes(self, action_type: str, action_text: str, state: Mapping[str, Any]) -> list[Vote]:
        return _rule_votes(list(self.reflections), action_type, state)

    def prompt_text(self) -> str:
        return "\n".join(f"- {r.text}" for r in self.reflections)


def _reflect(steps: Sequence[Step], success: bool) -> _Rule | None:
    """What a model reflecting on one episode would write: the failure it saw most, tied to
    the shape it saw it with; or, after a success, what its first good insert looked like."""
    failures = Counter(
        (s.action_type, s.state.get("target_signature", "")) for s in steps if not s.success
    )
    if failures:
        (kind, shape), _ = failures.most_common(1)[0]
        when = {"key": "target_signature", "op": "eq", "value": shape}
        text = f"{kind} failed with the {shape}; avoid {kind} with it."
        return _Rule(
            frozenset({kind}), compile_predicate(when), "failure", 0.7, "principle", "", text
        )
    if success:
        good = next((s for s in steps if s.action_type == "insert" and s.success), None)
        if good is not None:
            shape = good.state.get("target_signature", "")
            when = {"key": "target_signature", "op": "eq", "value": shape}
            text = f"Inserting the {shape} worked; prefer it."
            return _Rule(
                frozenset({"insert"}),
                compile_predicate(when),
                "success",
                0.7,
                "principle",
                "",
                text,
            )
    return None


def _features(state: Mapping[str, Any]) -> list[str]:
    found = []
    for key, value in sorted(state.items()):
        if isinstance(value, list):
            found.append(f"{key}:{'some' if value else 'none'}")
            found.extend(f"{key}={item}" for item in value)
        else:
            found.append(f"{key}={value}")
    return found


@dataclass
class Factory:
    """Makes the memory of one condition, in a space named for the run."""

    server: str
    key: str
    prefix: str
    config: Mapping[str, Any] = field(default_factory=dict)

    def client(self, space: str) -> MemoryClient:
        return MemoryClient(self.server, self.key, space, timeout=60.0)

    def make(self, condition: str) -> Memory:
        space = f"{self.prefix}-{condition}"
        if condition == "none":
            return Memory()
        if condition == "direct":
            return Direct(self.client(space))
        if condition == "token":
            return TokenMemory(self.client(space))
        if condition == "reflexion":
            return Reflexion(self.client(space))
        if condition == "principles":
            memory = PhysMem(
                self.client(space),
                "principles",
                {**self.config, "episodic": False, "verification": False, "forgetting": False},
                learn=False,
            )
            prior = json.loads(PRIOR_PRINCIPLES.read_text())
            memory.client.import_rules(Transfer.model_validate({"principles": prior["principles"]}))
            return memory
        if condition in ABLATIONS:
            return PhysMem(self.client(space), condition, {**self.config, **ABLATIONS[condition]})
        raise ValueError(
            f"unknown condition {condition!r}; expected one of {', '.join(CONDITIONS)}"
        )
