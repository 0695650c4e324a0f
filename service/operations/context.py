"""The context a planner reads before a decision: ranked rules and the prompt block."""

from __future__ import annotations

import heapq
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.embedding import Embedder, embedder_for
from service.errors import Invalid
from service.loop.forgetting import importance_at
from service.loop.retrieval import (
    Line,
    ProbeLine,
    confidence_tier,
    estimate_tokens,
    failing,
    prompt_block,
    score,
)
from service.loop.rules import RuleView, expectation
from service.loop.specificity import narrower
from service.operations.common import allowed, config_of, head_for
from service.operations.probes import Candidate, ProbeDesk
from service.operations.served import ServedCache, ServedRuleData, Snapshot, SpaceHeads
from service.repositories.spaces import SpaceHead
from service.schemas.common import MAX_STATE_DEPTH
from service.schemas.context import ContextRead, Probe, ServedRule
from service.schemas.jsontext import BadJSON, loads, located
from service.schemas.space import SpaceConfig


def parse_state(text: str | None) -> dict[str, Any] | None:
    """The planner's symbolic state, held to the depth an experience's state may have."""
    if text is None:
        return None
    try:
        state = loads(text, MAX_STATE_DEPTH)
    except BadJSON as error:
        raise Invalid(located("state", error)) from None
    except ValueError:
        raise Invalid("state: not valid JSON") from None
    if not isinstance(state, dict):
        raise Invalid("state: expected a JSON object")
    return state


def _applies(rule: RuleView, action_type: str | None, state: Mapping[str, Any] | None) -> bool:
    if action_type is not None and rule.actions and action_type not in rule.actions:
        return False
    if state is None:
        return True
    if rule.expect is None and not rule.arms:
        return rule.when(state)  # GENERAL: no expectation, but its condition still filters
    return expectation(rule, action_type or next(iter(rule.actions), ""), state) is not None


def _served(rule: ServedRuleData, rule_score: float, importance: float) -> ServedRule:
    return ServedRule(
        id=rule.id,
        tier=rule.tier,
        type=rule.type,
        statement=rule.statement,
        actions=list(rule.actions),
        when=rule.when,
        expect=rule.expect,
        confidence=rule.confidence,
        confidence_tier=confidence_tier(rule.confidence),
        importance=round(importance, 6),
        score=round(rule_score, 6),
    )


# The similarity of a query to each of some rules' statements.
Relate = Callable[[str, Sequence[ServedRuleData]], NDArray[np.float32]]


def _relate(snapshot: Snapshot, embedder: Embedder) -> Relate:
    """The hashing embedder scores the query against the snapshot's statement vectors (made
    once per revision of the rules, the query once per read); a sentence model keeps its
    own cache of statement vectors."""
    if embedder.name != "hashing":
        return lambda q, rules: embedder.similarity(q, [r.statement for r in rules])
    scores: dict[str, NDArray[np.float32]] = {}

    def relate(q: str, rules: Sequence[ServedRuleData]) -> NDArray[np.float32]:
        if q not in scores:
            scores[q] = snapshot.similarity(q)
        return scores[q][[snapshot.rows[r.id] for r in rules]]

    return relate


def _rank(
    rules: Sequence[ServedRuleData],
    q: str | None,
    k: int,
    resonance: bool,
    importance: Callable[[ServedRuleData], float],
    similarity: Relate,
) -> list[ServedRule]:
    """Score every candidate, then build answers for the top k only."""
    if k <= 0 or not rules:
        return []
    relevance = [1.0] * len(rules)
    if q:
        # An unrelated statement keeps a floor: it already passed the symbolic filter.
        relevance = [0.25 + 0.75 * float(s) for s in similarity(q, rules)]
    scored = [
        (score(rel, r.confidence, importance(r), r.recent if resonance else ()), n, r)
        for n, (r, rel) in enumerate(zip(rules, relevance, strict=True))
    ]
    # Equal scores keep the served order (the order rules were stored in), not their ids:
    # ids are random, and a tie broken by them would make the same history serve different
    # rules from one run to the next.
    top = heapq.nsmallest(k, scored, key=lambda item: (-item[0], item[1]))
    return [_served(rule, rule_score, importance(rule)) for rule_score, _, rule in top]


# A context answered on the event loop must stay cheap: with more candidate rules than this,
# or with a sentence model to run, it is answered on a worker thread instead.
INLINE_CANDIDATES = 256


@dataclass(frozen=True, slots=True)
class Question:
    """What a planner asks before a decision (the query string of GET .../context)."""

    k: int | None = None
    action_type: str | None = None
    q: str | None = None
    state: str | None = None  # the symbolic state as JSON text


def build(
    session: Session,
    principal: Principal,
    space_name: str,
    question: Question,
    cache: ServedCache,
    heads: SpaceHeads,
) -> ContextRead:
    """The context from the database, keeping the space row and its rules for later reads."""
    ticket = heads.ticket()
    space = head_for(session, principal, space_name, Permission.CONTEXT_READ)
    heads.keep(space, ticket)
    state = parse_state(question.state)
    snapshot = cache.get(session, space)
    candidates = snapshot.candidates(question.action_type, state)
    return _answer(space, config_of(space), snapshot, candidates, question, state, cache.probes)


def from_memory(
    principal: Principal,
    space_name: str,
    question: Question,
    cache: ServedCache,
    heads: SpaceHeads,
) -> ContextRead | None:
    """The context without touching the database, when this process holds a fresh copy of
    the space and its rules and the answer is cheap to compute; otherwise None."""
    allowed(principal, space_name, Permission.CONTEXT_READ)
    space = heads.fresh(space_name)
    snapshot = None if space is None else cache.peek(space)
    if space is None or snapshot is None:
        return None
    config = config_of(space)
    if question.q and config.embedder != "hashing":
        return None
    state = parse_state(question.state)
    candidates = snapshot.candidates(question.action_type, state)
    if len(candidates) > INLINE_CANDIDATES:
        return None
    return _answer(space, config, snapshot, candidates, question, state, cache.probes)


def _speaks_of(rule: ServedRuleData, action_type: str | None) -> str:
    return action_type or next(iter(rule.actions), "")


def _without_conflicts(
    rules: Sequence[ServedRuleData], action_type: str | None, state: Mapping[str, Any]
) -> list[ServedRuleData]:
    """Rules that predict opposite outcomes for the same action in this state are not served
    side by side: the one with the stronger evidence about this state stays, the others
    wait. A principle whose condition is narrower than an opposite rule's is the exception
    to it: its record is about states like this one, where the broad rule's is mostly about
    others, so the broad rule does not compete with it (``loop/specificity.py``)."""
    predicted: dict[str, dict[str, list[ServedRuleData]]] = {}
    for rule in rules:
        action = _speaks_of(rule, action_type)
        outcome = expectation(rule.view, action, state)
        if outcome is not None:
            predicted.setdefault(action, {}).setdefault(outcome, []).append(rule)
    dropped: set[str] = set()
    order = {rule.id: n for n, rule in enumerate(rules)}
    for outcomes in predicted.values():
        if len(outcomes) < 2:
            continue
        sides = [(outcome, rule) for outcome, side in outcomes.items() for rule in side]
        standing = [
            rule
            for outcome, rule in sides
            if not any(_excepts(other, rule) for o, other in sides if o != outcome)
        ]
        # Equal evidence: the rule stored first stays (not the larger of two random ids).
        strongest = max(
            standing or [r for _, r in sides], key=lambda r: (*_strength(r), -order[r.id])
        )
        for outcome, side in outcomes.items():
            if outcome != expectation(strongest.view, _speaks_of(strongest, action_type), state):
                dropped.update(r.id for r in side)
    return [rule for rule in rules if rule.id not in dropped]


def _excepts(exception: ServedRuleData, rule: ServedRuleData) -> bool:
    """Whether ``exception``, predicting the opposite of ``rule``, stands over it here."""
    return (
        exception.tier == "principle"
        and not exception.view.arms
        and not rule.view.arms
        and narrower(exception.when, rule.when)
    )


def _strength(rule: ServedRuleData) -> tuple[bool, int, float]:
    return (rule.tier == "principle", rule.support - rule.contradict, rule.confidence)


def _probe_candidates(
    rules: Sequence[ServedRuleData], action_type: str | None, state: Mapping[str, Any] | None
) -> list[Candidate]:
    """The served principles a read could test: they predict an outcome for its action in
    its state (a read without a state can test only rules without a condition)."""
    found = []
    for rule in rules:
        if rule.tier != "principle" or rule.pinned or rule.expect is None or rule.view.arms:
            continue
        if state is None and rule.when:
            continue
        action = _speaks_of(rule, action_type)
        if state is not None and expectation(rule.view, action, state) is None:
            continue
        found.append(Candidate(rule.id, action, rule.statement, rule.tried_episode, rule.recent))
    return found


def _answer(
    space: SpaceHead,
    config: SpaceConfig,
    snapshot: Snapshot,
    candidates: Sequence[ServedRuleData],
    question: Question,
    state: Mapping[str, Any] | None,
    desk: ProbeDesk,
) -> ContextRead:
    action_type, q, k = question.action_type, question.q, question.k
    applying = [rule for rule in candidates if _applies(rule.view, action_type, state)]
    if state is not None:
        applying = _without_conflicts(applying, action_type, state)
    principles: list[ServedRuleData] = []
    hypotheses: list[ServedRuleData] = []
    for rule in applying:
        if rule.tier == "principle":
            principles.append(rule)
        elif not failing(rule.recent, config.demote_window, config.demote_contradictions):
            hypotheses.append(rule)
    clock, gamma = space.episodes_ended, config.decay_gamma if config.forgetting else 1.0

    def importance(rule: ServedRuleData) -> float:
        if rule.tier != "principle":
            return rule.importance
        return importance_at(rule.importance, rule.reinforced_episode, clock, gamma, rule.pinned)

    relate = _relate(snapshot, embedder_for(config.embedder))
    top = _rank(
        principles,
        q,
        config.principles_in_prompt if k is None else k,
        config.resonance,
        importance,
        relate,
    )
    testing = _rank(
        hypotheses,
        q,
        config.hypotheses_in_prompt if config.working_memory else 0,
        config.resonance,
        importance,
        relate,
    )
    probes: list[Probe] = []
    if config.probes and config.verification:
        probes = desk.offer(
            space.id,
            (space.rules_revision, space.consolidated_through),
            clock,
            config.probe_share,
            config.probe_after_episodes,
            _probe_candidates(principles, action_type, state),
        )
    block = prompt_block(
        [Line(p.type, p.statement, p.confidence) for p in top],
        [Line(h.type, h.statement, h.confidence) for h in testing],
        [ProbeLine(p.action_type, p.statement, p.reason) for p in probes],
    )
    return ContextRead(
        principles=top,
        hypotheses=testing,
        probes=probes,
        prompt_block=block,
        token_estimate=estimate_tokens(block),
    )
