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
from service.embedding import embedder_for
from service.errors import Invalid
from service.loop.forgetting import importance_at
from service.loop.retrieval import (
    Line,
    confidence_tier,
    estimate_tokens,
    failing,
    prompt_block,
    score,
)
from service.loop.rules import RuleView, expectation
from service.operations.common import allowed, config_of, head_for
from service.operations.served import ServedCache, ServedRuleData, SpaceHeads
from service.repositories.spaces import SpaceHead
from service.schemas.common import MAX_STATE_DEPTH
from service.schemas.context import ContextRead, ServedRule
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


def _rank(
    rules: Sequence[ServedRuleData],
    q: str | None,
    k: int,
    resonance: bool,
    importance: Callable[[ServedRuleData], float],
    similarity: Callable[[str, Sequence[str]], NDArray[np.float32]],
) -> list[ServedRule]:
    """Score every candidate, then build answers for the top k only."""
    if k <= 0 or not rules:
        return []
    relevance = [1.0] * len(rules)
    if q:
        # An unrelated statement keeps a floor: it already passed the symbolic filter.
        relevance = [0.25 + 0.75 * float(s) for s in similarity(q, [r.statement for r in rules])]
    scored = [
        (score(rel, r.confidence, importance(r), r.recent if resonance else ()), r)
        for r, rel in zip(rules, relevance, strict=True)
    ]
    top = heapq.nsmallest(k, scored, key=lambda pair: (-pair[0], pair[1].id))
    return [_served(rule, rule_score, importance(rule)) for rule_score, rule in top]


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
    candidates = cache.get(session, space).candidates(question.action_type, state)
    return _answer(space, config_of(space), candidates, question, state)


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
    return _answer(space, config, candidates, question, state)


def _answer(
    space: SpaceHead,
    config: SpaceConfig,
    candidates: Sequence[ServedRuleData],
    question: Question,
    state: Mapping[str, Any] | None,
) -> ContextRead:
    action_type, q, k = question.action_type, question.q, question.k
    principles: list[ServedRuleData] = []
    hypotheses: list[ServedRuleData] = []
    for rule in candidates:
        if not _applies(rule.view, action_type, state):
            continue
        if rule.tier == "principle":
            principles.append(rule)
        elif not failing(rule.recent, config.demote_window, config.demote_contradictions):
            hypotheses.append(rule)
    clock, gamma = space.episodes_ended, config.decay_gamma if config.forgetting else 1.0

    def importance(rule: ServedRuleData) -> float:
        if rule.tier != "principle":
            return rule.importance
        return importance_at(rule.importance, rule.reinforced_episode, clock, gamma, rule.pinned)

    relate = embedder_for(config.embedder).similarity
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
    block = prompt_block(
        [Line(p.type, p.statement, p.confidence) for p in top],
        [Line(h.type, h.statement, h.confidence) for h in testing],
    )
    return ContextRead(
        principles=top,
        hypotheses=testing,
        prompt_block=block,
        token_estimate=estimate_tokens(block),
    )
