"""Operator work on hypotheses and principles; every change leaves a history row."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import replace
from datetime import datetime
from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.errors import Conflict, Invalid, NotFound
from service.loop.attribution import Record, seeded
from service.loop.forgetting import importance_at
from service.loop.gates import gates_of
from service.loop.probes import probe_reason
from service.loop.retrieval import confidence_tier, recent_resonance
from service.loop.rules import Arm, RuleView, fingerprint, matcher_for, required_equalities
from service.models import Rule, RuleChange, Space
from service.operations.common import (
    config_of,
    decode_cursor,
    encode_cursor,
    int_cursor,
    new_rule_id,
    space_for,
)
from service.operations.spaces import check_if_match
from service.repositories.rules import RuleHistoryRepository, RuleRepository, sort_value
from service.repositories.spaces import SpaceRepository
from service.schemas.common import Page
from service.schemas.rule import RuleChangeRead, RuleCreate, RuleRead, RuleUpdate

TIER_STATUSES = {
    "hypothesis": {"testing", "promoted", "refuted"},
    "principle": {"active", "retired"},
}
DEFAULT_STATUS = {"hypothesis": "testing", "principle": "active"}
DEFAULT_CONFIDENCE = {"hypothesis": 0.5, "principle": 0.8}


def current_importance(rule: Rule) -> float:
    """The stored importance decayed to the space's clock (decay is lazy, see
    loop.forgetting.importance_at); the stored value itself for a rule outside a session."""
    if rule.tier != "principle" or rule.status != "active":
        return rule.importance
    session = Session.object_session(rule)
    space = session.get(Space, rule.space_id) if session is not None else None
    if space is None:
        return rule.importance
    config = config_of(space)
    if not config.forgetting:
        return rule.importance
    return importance_at(
        rule.importance,
        rule.reinforced_episode,
        space.episodes_ended,
        config.decay_gamma,
        rule.pinned,
    )


def read(rule: Rule, probe_due: str | None = None) -> RuleRead:
    total = rule.support + rule.contradict
    return RuleRead(
        id=rule.id,
        tier=rule.tier,
        type=rule.type,
        statement=rule.statement,
        trigger_conditions=rule.trigger_conditions,
        evidence=rule.evidence,
        actions=list(rule.actions),
        when=rule.when,
        expect=rule.expect,
        arms=list(rule.arms),
        confidence=rule.confidence,
        confidence_tier=confidence_tier(rule.confidence),
        importance=current_importance(rule),
        status=rule.status,
        pinned=rule.pinned,
        support=rule.support,
        contradict=rule.contradict,
        accuracy=rule.support / total if total else None,
        recent_resonance=recent_resonance(rule.recent) if rule.recent else None,
        reinforcements=rule.reinforcements,
        evidence_ids=list(rule.evidence_ids)[-50:],
        source=rule.source,
        version=rule.version,
        created_at=rule.created_at,
        updated_at=rule.updated_at,
        probe_due=probe_due,
    )


def view(rule: Rule) -> RuleView:
    """The loop's plain picture of a stored rule."""
    return RuleView(
        id=rule.id,
        tier=rule.tier,
        type=rule.type,
        actions=frozenset(rule.actions),
        when=matcher_for(rule.when),
        expect=rule.expect,
        confidence=rule.confidence,
        importance=rule.importance,
        arms=tuple(Arm(matcher_for(a.get("when")), str(a["expect"])) for a in rule.arms),
        recent=tuple(bool(x) for x in rule.recent),
        requires=required_equalities(rule.when),
        gates=gates_of(rule.when),
    )


def record_of(rule: Rule) -> Record:
    """The loop's picture of a stored rule's track record."""
    return Record(
        confidence=rule.confidence,
        support=rule.support,
        contradict=rule.contradict,
        hits=rule.hits,
        misses=rule.misses,
        prior=(rule.prior_hits, rule.prior_misses),
        base=(rule.base_hits, rule.base_misses),
        alone=(rule.alone_hits, rule.alone_misses),
        recent=tuple(bool(x) for x in rule.recent),
        evidence=tuple(int(x) for x in rule.evidence_ids),
    )


def keep_record(rule: Rule, record: Record) -> None:
    """Store a track record the loop worked out."""
    rule.confidence, rule.support, rule.contradict = (
        record.confidence,
        record.support,
        record.contradict,
    )
    rule.hits, rule.misses = record.hits, record.misses
    rule.prior_hits, rule.prior_misses = record.prior
    rule.base_hits, rule.base_misses = record.base
    rule.alone_hits, rule.alone_misses = record.alone
    rule.recent, rule.evidence_ids = list(record.recent), list(record.evidence)


def record_columns(record: Record) -> dict[str, Any]:
    """A track record as the column values of a new rule."""
    return {
        "confidence": record.confidence,
        "support": record.support,
        "contradict": record.contradict,
        "hits": record.hits,
        "misses": record.misses,
        "prior_hits": record.prior[0],
        "prior_misses": record.prior[1],
        "base_hits": record.base[0],
        "base_misses": record.base[1],
        "alone_hits": record.alone[0],
        "alone_misses": record.alone[1],
        "recent": list(record.recent),
        "evidence_ids": list(record.evidence),
    }


def snapshot(rule: Rule) -> dict[str, Any]:
    return read(rule).model_dump(mode="json", exclude={"probe_due"})


def etag(rule: Rule) -> str:
    """Changes with everything a client can read of the rule, not only with the edits that
    bump its version: reinforcement, decay and the loop's updates of confidence and counts
    all change it, so an If-Match from a stale read is refused."""
    seen = json.dumps(snapshot(rule), sort_keys=True, separators=(",", ":"))
    return f'"{rule.id}.{rule.version}.{hashlib.sha256(seen.encode()).hexdigest()[:16]}"'


def record_change(
    session: Session,
    rule: Rule,
    change: str,
    key_id: str | None,
    before: dict[str, Any] | None,
    at: datetime | None = None,
    touch: bool = True,
) -> None:
    """Keep a rule's change in its history and (unless ``touch`` is false: a caller that
    records many changes touches the space once) mark the space's rules as changed."""
    after = None if change == "delete" else snapshot(rule)
    RuleHistoryRepository(session).add(
        RuleChange(
            space_id=rule.space_id,
            rule_id=rule.id,
            change=change,
            key_id=key_id,
            before=before,
            after=after,
            at=at or utcnow(),
        )
    )
    if touch:
        SpaceRepository(session).touch_rules(rule.space_id)


def row_values(space: Space, tier: str, body: RuleCreate, source: str) -> dict[str, Any]:
    """Column values of a new rule, validated against the tier it goes into."""
    status = body.status or DEFAULT_STATUS[tier]
    if status not in TIER_STATUSES[tier]:
        raise Invalid(f"status: a {tier} is one of {sorted(TIER_STATUSES[tier])}")
    arms = [a.model_dump(mode="json") for a in body.arms]
    now = utcnow()
    confidence = body.confidence if body.confidence is not None else DEFAULT_CONFIDENCE[tier]
    seed = replace(
        seeded(confidence, body.support + body.contradict),
        support=body.support,
        contradict=body.contradict,
    )
    return {
        "id": new_rule_id(),
        "space_id": space.id,
        "tier": tier,
        "status": status,
        "pinned": body.pinned,
        "type": body.type,
        "statement": body.statement,
        "trigger_conditions": body.trigger_conditions,
        "evidence": body.evidence,
        "actions": list(body.actions),
        "when": body.when,
        "expect": body.expect,
        "arms": arms,
        "fingerprint": fingerprint(body.type, body.actions, body.when, body.expect, arms),
        **record_columns(seed),
        "importance": body.importance,
        "source": source,
        "attributed_from": 0,
        "attributed_through": 0,
        "tried_episode": space.episodes_ended,
        "created_episode": space.episodes_ended,
        "reinforced_episode": space.episodes_ended,
        "reinforcements": 0,
        "promoted_episode": None,
        "version": 1,
        "created_at": now,
        "updated_at": now,
    }


def create(
    session: Session, principal: Principal, space_name: str, tier: str, body: RuleCreate
) -> Rule:
    space = space_for(session, principal, space_name, Permission.RULE_WRITE)
    values = row_values(space, tier, body, "operator")
    repository = RuleRepository(session)
    duplicate = repository.with_fingerprint(space.id, values["fingerprint"])
    if duplicate is not None:
        raise Conflict(f"rule {duplicate} already says this (same type, actions and predicate)")
    rule = repository.add(Rule(**values))
    record_change(session, rule, "create", principal.key_id, None)
    return rule


def get(session: Session, principal: Principal, space_name: str, tier: str, rule_id: str) -> Rule:
    space = space_for(session, principal, space_name, Permission.RULE_READ)
    rule = RuleRepository(session).get(space.id, rule_id)
    if rule is None or rule.tier != tier:
        raise NotFound(f"no {tier} {rule_id!r} in space {space_name!r}")
    return rule


def page(
    session: Session,
    principal: Principal,
    space_name: str,
    tier: str,
    status: str | None,
    action_type: str | None,
    cursor: str | None,
    limit: int,
    sort: str = "created",
) -> Page[RuleRead]:
    space = space_for(session, principal, space_name, Permission.RULE_READ)
    after = _after(decode_cursor(cursor), sort)
    rows = RuleRepository(session).page(space.id, tier, status, action_type, after, limit + 1, sort)
    more = len(rows) > limit
    rows = list(rows[:limit])
    last = rows[-1] if rows else None
    due = _probe_due(space)
    return Page[RuleRead](
        items=[read(r, due(r)) for r in rows],
        next_cursor=encode_cursor(_key(last, sort)) if more and last else None,
    )


def _key(rule: Rule, sort: str) -> list[Any]:
    """The cursor after ``rule`` in ``sort`` order: the order's value and the id (a listing in
    creation order keeps the cursor shape it always had)."""
    value = sort_value(rule, sort)
    if isinstance(value, datetime):
        value = value.isoformat()
    return [value, rule.id] if sort == "created" else [sort, value, rule.id]


def _after(raw: Any, sort: str) -> tuple[Any, str] | None:
    """The (value, id) a cursor resumes after, checked against the order it is used with."""
    if raw is None:
        return None
    try:
        if sort == "created":
            return datetime.fromisoformat(raw[0]), str(raw[1])
        if len(raw) != 3 or raw[0] != sort:
            raise Invalid(f"cursor: issued for another sort than {sort!r}")
        value = raw[1]
        if sort == "updated":
            value = datetime.fromisoformat(value)
        elif sort in ("support", "contradict"):
            value = int(value)
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(value)
        return value, str(raw[2])
    except (TypeError, ValueError, IndexError, KeyError):
        raise Invalid("cursor: not a cursor this service issued") from None


def detail(session: Session, rule: Rule) -> RuleRead:
    """One rule as a listing shows it, with whether a probe of it is due."""
    space = session.get(Space, rule.space_id)
    return read(rule, None if space is None else _probe_due(space)(rule))


def _probe_due(space: Space) -> Callable[[Rule], str | None]:
    """Why each principle would be offered as a probe on its next matching read (DESIGN 3b),
    by the same test the context read uses; None for rules the loop does not probe."""
    config = config_of(space)
    if not config.probes:
        return lambda rule: None
    clock, after = space.episodes_ended, config.probe_after_episodes

    def due(rule: Rule) -> str | None:
        if rule.tier != "principle" or rule.status != "active" or rule.pinned:
            return None
        if rule.expect is None or rule.arms:
            return None
        return probe_reason(rule.tried_episode, list(rule.recent), clock, after)

    return due


def _settle_decay(rule: Rule, clock: int) -> None:
    """Store the importance the operator saw as the value as of now. Decay is lazy (counted
    from ``reinforced_episode``), so an edit on top of the old reference episode would be
    decayed at once by every episode since: a new importance shrunk as soon as it is set, an
    old principle unpinned and retired at the next episode end. The importance read does
    not change; only the episode decay counts from does."""
    if rule.reinforced_episode < clock:
        rule.importance = current_importance(rule)
        rule.reinforced_episode = clock


MOVES = {
    "hypothesis": {"testing", "refuted", "promoted"},
    "principle": {"active", "retired", "testing"},
}


def _move(rule: Rule, status: str, episode: int) -> str:
    """Apply a status change an operator asked for; returns the history verb."""
    if status not in MOVES[rule.tier]:
        raise Invalid(f"status: a {rule.tier} can be set to one of {sorted(MOVES[rule.tier])}")
    if rule.tier == "hypothesis" and status == "promoted":
        rule.tier, rule.status, rule.promoted_episode = "principle", "active", episode
        return "promote"
    if rule.tier == "principle" and status == "testing":
        rule.tier, rule.status, rule.pinned = "hypothesis", "testing", False
        return "demote"
    rule.status = status
    return {"retired": "retire", "refuted": "refute"}.get(status, "update")


def update(
    session: Session,
    principal: Principal,
    space_name: str,
    tier: str,
    rule_id: str,
    body: RuleUpdate,
    if_match: str | None,
) -> Rule:
    # The space's row before the rule's, in the order records take them (they lock the space,
    # then reinforce rules): the other order can deadlock with a record on PostgreSQL.
    space = space_for(session, principal, space_name, Permission.RULE_WRITE, lock=True)
    repository = RuleRepository(session)
    rule = repository.get(space.id, rule_id, lock=True)
    if rule is None or rule.tier != tier:
        raise NotFound(f"no {tier} {rule_id!r} in space {space_name!r}")
    check_if_match(if_match, etag(rule))
    before = snapshot(rule)
    _settle_decay(rule, space.episodes_ended)
    fields = body.model_dump(exclude_unset=True, exclude={"status"})
    for name, value in fields.items():
        if value is None:
            raise Invalid(f"{name}: may not be null")
        setattr(rule, name, value)
    if "confidence" in fields:
        # The operator vouches for this reliability, with the weight of what it has seen.
        held = record_of(rule)
        weight = held.prior[0] + held.prior[1] + held.hits + held.misses
        reseeded = replace(
            held,
            hits=0.0,
            misses=0.0,
            alone=(0.0, 0.0),
            prior=(rule.confidence * weight, (1.0 - rule.confidence) * weight),
        )
        keep_record(rule, reseeded)
    change = "update"
    if body.status is not None:
        change = _move(rule, body.status, space.episodes_ended)
    rule.fingerprint = fingerprint(rule.type, rule.actions, rule.when, rule.expect, rule.arms)
    if "when" in fields or "actions" in fields:
        duplicate = repository.with_fingerprint(space.id, rule.fingerprint, other_than=rule.id)
        if duplicate is not None:
            raise Conflict(f"rule {duplicate} already says this (same type, actions and predicate)")
    rule.version += 1
    rule.updated_at = utcnow()
    session.flush()
    record_change(session, rule, change, principal.key_id, before)
    return rule


def delete(
    session: Session,
    principal: Principal,
    space_name: str,
    tier: str,
    rule_id: str,
    if_match: str | None,
) -> None:
    # The space's row before the rule's, in the order records take them (they lock the space,
    # then reinforce rules): the other order can deadlock with a record on PostgreSQL.
    space = space_for(session, principal, space_name, Permission.RULE_WRITE, lock=True)
    repository = RuleRepository(session)
    rule = repository.get(space.id, rule_id, lock=True)
    if rule is None or rule.tier != tier:
        raise NotFound(f"no {tier} {rule_id!r} in space {space_name!r}")
    check_if_match(if_match, etag(rule))
    record_change(session, rule, "delete", principal.key_id, snapshot(rule))
    repository.delete(rule)


def history(
    session: Session,
    principal: Principal,
    space_name: str,
    rule_id: str,
    cursor: str | None,
    limit: int,
) -> Page[RuleChangeRead]:
    space = space_for(session, principal, space_name, Permission.RULE_READ)
    repository = RuleHistoryRepository(session)
    after = int_cursor(cursor)
    if RuleRepository(session).get(space.id, rule_id) is None and not repository.exists_for(
        space.id, rule_id
    ):
        raise NotFound(f"no rule {rule_id!r} in space {space_name!r}")
    rows = repository.page(space.id, rule_id, after, limit + 1)
    more = len(rows) > limit
    rows = list(rows[:limit])
    imported = repository.imported([r.id for r in rows])
    return Page[RuleChangeRead](
        items=[
            RuleChangeRead(
                id=r.id,
                rule_id=r.rule_id,
                change=r.change,
                key_id=r.key_id,
                before=r.before,
                after=r.after,
                at=r.at,
                imported=r.id in imported,
            )
            for r in rows
        ],
        next_cursor=encode_cursor(rows[-1].id) if more else None,
    )
