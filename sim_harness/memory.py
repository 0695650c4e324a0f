"""Memory conditions, each behind the same small interface, all through the HTTP client.

Every condition answers one question for the planner: for this candidate action, in the state
it would act in, what does memory say? The answer is a list of votes (expects success or
failure, with a weight), so conditions differ only in what memory gives, never in how much the
planner trusts it.

- ``none``: nothing.
- ``direct``, ``token``, ``reflexion``: the baselines, in :mod:`sim_harness.baselines`.
- ``physmem`` and its ablations: the service's context for each state a decision's candidates
  act in, read once per distinct state within an episode.
- ``physmem-50``, ``physmem-25``: PhysMem using only that share of the experience (a fixed
  draw of steps; the rest never reach the service), the paper's utilisation levels.
- ``principles``: a fixed set of prior principles, imported once and never tested.
- ``oracle-rules``: the true laws of the task, imported the same way: the upper bound.
- ``transfer`` and ``transfer-adapt``: the principles a PhysMem run learned on the task's
  in-distribution level, imported into a space of the level under test; ``transfer`` serves them
  as they came (prior knowledge, no adaptation), ``transfer-adapt`` runs the loop on them (prior
  knowledge and test-time adaptation: they are tested, and new rules are drafted).
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, NamedTuple

from physmem_client import MemoryClient
from physmem_client.models import Action as WireAction
from physmem_client.models import Context, Experience, Outcome, ServedRule, TaskCard, Transfer
from physmem_client.predicates import compile_predicate

from sim_harness.consequences import Blame

PRIOR_PRINCIPLES = Path(__file__).parent / "data" / "prior_principles.json"
ORACLE_RULES = Path(__file__).parent / "data" / "oracle_rules.json"
# Conditions that serve a fixed set of rules, imported once, never tested nor changed.
FIXED_RULES = {"principles": PRIOR_PRINCIPLES, "oracle-rules": ORACLE_RULES}
TASK = TaskCard(
    name="brick-insertion",
    description="Insert every brick into its slot in the board; some bricks block others.",
    actions=["pick", "putdown", "reorient", "insert", "done"],
    key_properties=["target_blocked_by_colors", "dependencies_satisfied", "target_orientation"],
)
# How a memory condition's experiences carry their consequences: links the robot reports
# (sim_harness/consequences.py), links the service infers from the blocked bricks a failure
# names (the space's ``hindsight`` option), or none at all.
Links = Literal["reported", "inferred", "none"]
HINDSIGHT = {"blame_key": "target_blocked_by_colors", "object_key": "color"}
ABLATIONS: dict[str, dict[str, Any]] = {
    "physmem": {},
    "no-resonance": {"resonance": False},
    "no-verification": {"verification": False},
    "no-forgetting": {"forgetting": False},
    "no-working-memory": {"working_memory": False},
    "no-folding": {"folding": False},
    "no-episodic": {"episodic": False},
    "no-probes": {"probes": False},
    "no-hindsight": {},
    "inferred-hindsight": {},
}
# The experience utilisation levels (the paper's Figure 5): PhysMem recording only this share
# of the steps (every step is still acted on and counted; the rest never reach the service).
SHARES = {"physmem-25": 0.25, "physmem-50": 0.5}
# How each PhysMem condition's experiences carry their consequences (default: "reported").
LINKS: dict[str, Links] = {"no-hindsight": "none", "inferred-hindsight": "inferred"}
# Conditions that start from the principles of a run on another level (the transfer table).
TRANSFER = ("transfer", "transfer-adapt")
CONDITIONS = ("none", "direct", "token", "reflexion", *ABLATIONS, *FIXED_RULES)
# What the scored tasks run: no memory, PhysMem and its ablations, the shares, the transfers.
SCORED_CONDITIONS = ("none", *ABLATIONS, *SHARES, *TRANSFER)
# Served as imported: nothing is drafted, tested or forgotten.
FROZEN = {"episodic": False, "verification": False, "forgetting": False}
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
    probe_of: str | None = None  # the rule whose probe this step took
    # A brick taken out of the board: the missing bricks whose way it blocked.
    in_the_way_of: tuple[str, ...] = ()
    args: dict[str, Any] | None = None  # the action's arguments, when they are not a colour

    @property
    def client_id(self) -> str:
        return f"sim-{self.episode}-{self.number}"

    @property
    def color(self) -> str:
        words = self.action_text.split()
        return words[-1] if len(words) > 1 else ""


class Served(NamedTuple):
    """A rule as it reached an episode's decisions."""

    tier: str
    rule_id: str
    when: dict[str, Any]
    expect: str | None
    actions: tuple[str, ...]


# What a decision offers: each candidate action's text, the state it would act in, and (for a
# pick off the table) the state the insert after it would act in.
Candidate = tuple[str, dict[str, Any], dict[str, Any] | None]


class Memory:
    """No memory: the base of every condition."""

    name = "none"

    def begin(self, episode: str) -> None:
        return None

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        """What memory says of an action in ``state``: retrieval uses the state as the robot
        records it; the planner applies what it gets to ``seen``, the state as it reads it
        (the same unless it misreads)."""
        return []

    def prompt_text(self, candidates: Sequence[Candidate]) -> str:
        """Memory as the prompt of a decision among ``candidates`` would carry it."""
        return ""

    def decision_context(self, candidates: Sequence[Candidate]) -> Context | None:
        """The service's context for a decision, for memories that have one."""
        return None

    def probe(self, action_type: str, state: Mapping[str, Any]) -> str | None:
        """The rule memory asks to test by taking this action in this state, if any."""
        return None

    def served(self) -> list[Served]:
        """The rules served to this episode's decisions so far; empty for memories without
        rules."""
        return []

    def decided(self) -> None:
        """One decision is over (memories that gather per decision start again)."""
        return None

    def learned(self) -> list[dict[str, Any]]:
        """The principles memory holds at the end of a run, for the results; empty for
        memories without rules."""
        return []

    def observe(self, step: Step) -> None:
        return None

    def end(self, episode: str, success: bool) -> None:
        return None

    def close(self) -> None:
        return None


@dataclass(frozen=True)
class MemoryRule:
    actions: frozenset[str]
    matches: Callable[[Mapping[str, Any]], bool]
    expect: str | None
    confidence: float
    tier: str
    rule_id: str
    text: str


def _rule(data: Any) -> MemoryRule:
    return MemoryRule(
        actions=frozenset(data.actions),
        matches=compile_predicate(data.when),
        expect=data.expect,
        confidence=float(data.confidence),
        tier=data.tier,
        rule_id=data.id,
        text=data.statement,
    )


def rule_votes(
    rules: Sequence[MemoryRule], action_type: str, state: Mapping[str, Any]
) -> list[Vote]:
    found = []
    for rule in rules:
        if rule.expect is None or (rule.actions and action_type not in rule.actions):
            continue
        if rule.matches(state):
            testing = rule.tier == "hypothesis"
            found.append(Vote(rule.expect, rule.confidence, testing, rule.rule_id, rule.tier))
    return found


def _experience(
    step: Step, caused_by: Sequence[str] = (), undoes: Sequence[str] = ()
) -> Experience:
    return Experience(
        client_id=step.client_id,
        episode=step.episode,
        step=step.number,
        action=WireAction(
            type=step.action_type,
            text=step.action_text,
            args=step.args
            if step.args is not None
            else ({"color": step.color} if step.color else {}),
        ),
        outcome=Outcome(success=step.success, fail_tag=step.fail_tag, error_code=step.error_code),
        symbolic_state=step.state,
        applied_principles=[rid for tier, rid in step.applied if tier == "principle"],
        applied_hypotheses=[rid for tier, rid in step.applied if tier == "hypothesis"],
        caused_by=list(caused_by),
        undoes=list(undoes),
        probe_of=step.probe_of,
    )


def kept(client_id: str, share: float) -> bool:
    """Whether a step is among the ``share`` of experience a memory uses: a fixed draw per
    step, the same in every run, so a run that uses half its experience is repeatable."""
    return share >= 1.0 or zlib.crc32(client_id.encode()) % 10_000 < share * 10_000


class Recorded(Memory):
    """Conditions whose experiences are kept by the service, in a space of their own."""

    def __init__(
        self,
        client: MemoryClient,
        config: Mapping[str, Any],
        links: Links = "reported",
        card: TaskCard = TASK,
        share: float = 1.0,
    ) -> None:
        self.client = client
        self.links = links
        self.share = share
        if links == "inferred":
            config = {**config, "hindsight": HINDSIGHT}
        client.create_space(client.space, card, dict(config))
        self.buffer: list[Experience] = []
        self.last_rho: float | None = None
        self._blame = Blame()
        self._kept: set[str] = set()  # this episode's steps that are recorded

    def begin(self, episode: str) -> None:
        self._blame = Blame()
        self._kept = set()

    def observe(self, step: Step) -> None:
        caused_by: list[str] = []
        undoes: list[str] = []
        if self.links == "reported":
            facts = (step.action_type, step.color, step.state, step.success)
            caused_by = self._blame.causes(*facts)
            undoes = self._blame.undone(*facts, step.in_the_way_of)
        from_board = step.state.get("target_location") == "board"
        self._blame.note(
            step.client_id,
            step.action_type,
            step.color,
            step.success,
            from_board,
            step.in_the_way_of,
        )
        if not kept(step.client_id, self.share):
            return
        self._kept.add(step.client_id)
        caused_by = [c for c in caused_by if c in self._kept]
        undoes = [u for u in undoes if u in self._kept]
        self.buffer.append(_experience(step, caused_by, undoes))

    def record(self) -> list[Any]:
        results = self.client.record_many(self.buffer)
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


class InProcessRules(Memory):
    """The rules of a file (as ``FIXED_RULES`` holds them) evaluated in this process, as the
    service serves them for a state: every rule that holds in it. For the calibration search
    and the tests; no benchmark condition uses it (they all go through the service)."""

    name = "in-process"

    def __init__(self, path: Path) -> None:
        self.rules = [
            MemoryRule(
                frozenset(rule["actions"]),
                compile_predicate(rule["when"]),
                rule["expect"],
                float(rule["confidence"]),
                "principle",
                str(number),
                rule["statement"],
            )
            for number, rule in enumerate(json.loads(path.read_text())["principles"])
        ]

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        served = [r for r in self.rules if r.matches(state)]
        return rule_votes(served, action_type, state if seen is None else seen)


def state_key(action_type: str, state: Mapping[str, Any]) -> tuple[str, str]:
    return action_type, json.dumps(state, sort_keys=True, separators=(",", ":"))


def _block(principles: Sequence[ServedRule], hypotheses: Sequence[ServedRule]) -> str:
    """The memory section of a prompt, in the shape of the service's ``prompt_block``."""
    parts = []
    if principles:
        rows = [
            f"{n}. [{round(r.confidence * 100)}%] [{r.type}] {r.statement}"
            for n, r in enumerate(principles, 1)
        ]
        parts.append("## Learned Principles (Apply these!)\n\n" + "\n".join(rows))
    if hypotheses:
        rows = [f"{n}. [TESTING] {r.statement}" for n, r in enumerate(hypotheses, 1)]
        parts.append("## Hypotheses (Consider but verify)\n\n" + "\n".join(rows))
    return "\n\n".join(parts) + ("\n" if parts else "")


@dataclass(frozen=True)
class _Read:
    """One context answer, and its rules compiled for the planner's votes."""

    context: Context
    rules: tuple[MemoryRule, ...]


class PhysMem(Recorded):
    """The service's memory: for every state a decision's candidates act in, the context the
    service serves for that state (its top k are the rules relevant to it); a cycle after
    every ``cycle_every`` episodes that held a surprise.

    Rules change when a cycle runs or an episode ends, both between episodes, and when a
    recorded experience demotes a principle. So a state's answer is read once per episode and
    kept, and a step that contradicts a principle served this episode is recorded at once
    (with the steps buffered before it). If the service answers that it demoted a principle,
    a cycle runs then, as the scheduler's next tick would run one on the surprise (it
    attributes the new experiences, so the demoted rule is not served again as a hypothesis
    while its window fails), and the answers kept so far are read again."""

    def __init__(
        self,
        client: MemoryClient,
        name: str,
        config: Mapping[str, Any],
        learn: bool = True,
        cycle_every: int = 1,
        links: Links = "reported",
        card: TaskCard = TASK,
        share: float = 1.0,
    ) -> None:
        super().__init__(client, config, links, card, share)
        self.name = name
        self.learn = learn
        self.cycle_every = cycle_every
        self._since_cycle = 0
        self._surprised = False
        self._reads: dict[tuple[str, str], _Read] = {}
        self._served: dict[str, Served] = {}
        self._principles: dict[str, MemoryRule] = {}  # served this episode as principles
        self._probed: set[str] = set()
        self._results: list[Any] = []  # record results of this episode's early flushes
        self.context_reads = 0  # answers fetched from the service over the whole run
        self.probes_taken = 0
        self.demotions_seen = 0  # principles the service demoted as a step was recorded

    def begin(self, episode: str) -> None:
        super().begin(episode)
        self._reads = {}
        self._served = {}
        self._principles = {}
        self._probed = set()
        self._results = []

    def probe(self, action_type: str, state: Mapping[str, Any]) -> str | None:
        """A probe the service offered for this action in this state, once per episode and
        rule: the read that carried it is kept for the episode, the probe is taken once."""
        for probe in self.read(action_type, state).context.probes:
            if probe.action_type == action_type and probe.rule_id not in self._probed:
                self._probed.add(probe.rule_id)
                self.probes_taken += 1
                return probe.rule_id
        return None

    def read(self, action_type: str, state: Mapping[str, Any]) -> _Read:
        """The service's context for an action in a state, fetched once per episode."""
        key = state_key(action_type, state)
        found = self._reads.get(key)
        if found is None:
            context = self.client.context(action_type=action_type, state=state)
            rules = tuple(_rule(r) for r in (*context.principles, *context.hypotheses))
            found = self._reads[key] = _Read(context, rules)
            self.context_reads += 1
            self._principles.update((r.rule_id, r) for r in rules if r.tier == "principle")
        for rule in (*found.context.principles, *found.context.hypotheses):
            if rule.id not in self._served:
                self._served[rule.id] = Served(
                    rule.tier, rule.id, rule.when, rule.expect, tuple(rule.actions)
                )
        return found

    def votes(
        self,
        action_type: str,
        action_text: str,
        state: Mapping[str, Any],
        seen: Mapping[str, Any] | None = None,
    ) -> list[Vote]:
        rules = self.read(action_type, state).rules
        return rule_votes(rules, action_type, state if seen is None else seen)

    def decision_context(self, candidates: Sequence[Candidate]) -> Context:
        """The rules served for every state the candidates act in, as one context."""
        principles: dict[str, ServedRule] = {}
        hypotheses: dict[str, ServedRule] = {}
        for action_type, state in asked(candidates):
            context = self.read(action_type, state).context
            principles.update((r.id, r) for r in context.principles)
            hypotheses.update((r.id, r) for r in context.hypotheses)
        block = _block(list(principles.values()), list(hypotheses.values()))
        return Context(
            principles=list(principles.values()),
            hypotheses=list(hypotheses.values()),
            prompt_block=block,
            token_estimate=math.ceil(len(block) / 4),
        )

    def prompt_text(self, candidates: Sequence[Candidate]) -> str:
        return self.decision_context(candidates).prompt_block

    def served(self) -> list[Served]:
        return list(self._served.values())

    def learned(self) -> list[dict[str, Any]]:
        return [
            {
                "statement": rule.statement,
                "type": rule.type,
                "actions": rule.actions,
                "when": rule.when,
                "confidence": round(rule.confidence, 3),
                "support": rule.support,
                "contradict": rule.contradict,
                "source": rule.source,
            }
            for rule in self.client.rules("principle", status="active")
        ]

    def observe(self, step: Step) -> None:
        super().observe(step)
        if not self.learn or not self.buffer or self.buffer[-1].client_id != step.client_id:
            return  # nothing recorded for this step, or a memory that does not learn
        if not any(
            _contradicts(rule, step.action_type, step.state, step.success)
            for rule in self._principles.values()
        ):
            return
        results = self.record()
        self._results.extend(results)
        demoted = {rid for r in results for rid in r.demoted}
        if demoted:
            self.demotions_seen += len(demoted)
            self.client.consolidate()
            self._results, self._surprised = [], False
            self._reads = {}
            self._principles = {k: v for k, v in self._principles.items() if k not in demoted}

    def end(self, episode: str, success: bool) -> None:
        results = [*self._results, *self._finish(episode, success)]
        self._results = []
        # What the scheduler does, on the episode clock: a cycle once surprises are pending
        # and ``cycle_every`` episodes have passed since the last (its debounce).
        self._surprised |= any(r.surprise for r in results)
        self._since_cycle += 1
        if self.learn and self._surprised and self._since_cycle >= self.cycle_every:
            self.client.consolidate()
            self._since_cycle, self._surprised = 0, False


def _contradicts(
    rule: MemoryRule, action_type: str, state: Mapping[str, Any], success: bool
) -> bool:
    """Whether an outcome went against what ``rule`` predicts for this action in this state."""
    if rule.expect is None or (rule.actions and action_type not in rule.actions):
        return False
    return rule.matches(state) and success != (rule.expect == "success")


def asked(candidates: Sequence[Candidate]) -> list[tuple[str, dict[str, Any]]]:
    """Every (action type, state) a decision among ``candidates`` asks memory about."""
    asked = []
    for _, state, then in candidates:
        asked.append((str(state["action_type"]), state))
        if then is not None:
            asked.append(("insert", then))
    return asked


@dataclass
class Factory:
    """Makes the memory of one condition, in a space named for the run."""

    server: str
    key: str
    prefix: str
    config: Mapping[str, Any] = field(default_factory=dict)
    card: TaskCard = field(default_factory=lambda: TASK)  # the task card of its spaces

    def client(self, space: str) -> MemoryClient:
        return MemoryClient(self.server, self.key, space, timeout=60.0)

    def make(self, condition: str, prior: Transfer | None = None) -> Memory:
        """The memory of ``condition``; the transfer conditions start from ``prior``."""
        from sim_harness.baselines import Direct, Reflexion, TokenMemory

        space = f"{self.prefix}-{condition}"
        if condition == "none":
            return Memory()
        if condition == "direct":
            return Direct(self.client(space))
        if condition == "token":
            return TokenMemory(self.client(space))
        if condition == "reflexion":
            return Reflexion(self.client(space))
        if condition in FIXED_RULES:
            memory = PhysMem(self.client(space), condition, {**self.config, **FROZEN}, learn=False)
            rules = json.loads(FIXED_RULES[condition].read_text())
            memory.client.import_rules(Transfer.model_validate({"principles": rules["principles"]}))
            return memory
        if condition in TRANSFER:
            if prior is None:
                raise ValueError(f"the {condition} condition needs the principles to start from")
            adapt = condition == "transfer-adapt"
            config = dict(self.config) if adapt else {**self.config, **FROZEN}
            memory = PhysMem(self.client(space), condition, config, learn=adapt, card=self.card)
            if prior.principles:
                memory.client.import_rules(prior)
            return memory
        if condition in SHARES:
            return PhysMem(
                self.client(space), condition, self.config, card=self.card, share=SHARES[condition]
            )
        if condition in ABLATIONS:
            config = {**self.config, **ABLATIONS[condition]}
            links = LINKS.get(condition, "reported")
            return PhysMem(self.client(space), condition, config, links=links, card=self.card)
        raise ValueError(
            f"unknown condition {condition!r}; expected one of {', '.join(CONDITIONS)}"
        )
