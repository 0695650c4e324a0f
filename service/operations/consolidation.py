"""One consolidation cycle for a space: read in one transaction, decide with the loop, write
the decisions in a second, short one. A rule an operator edited meanwhile is left alone until
the next cycle, so the loop never overwrites a person's change."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.db.session import Database
from service.embedding import embed_cases
from service.errors import NotFound
from service.loop.attribution import Record
from service.loop.cycle import CycleSettings, Held, Judged, Stored, draft, judge
from service.loop.rules import fingerprint
from service.loop.verification import Thresholds, Verdict
from service.models import ConsolidationReport, Experience, Rule, Space
from service.operations.common import config_of, new_rule_id, space_for
from service.operations.episodes import collect_episodic
from service.operations.rules import record_change, snapshot, view
from service.reflection.base import Case, Draft
from service.reflection.registry import drafter_for
from service.repositories.experiences import ExperienceRepository
from service.repositories.reports import ReportRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.space import SpaceConfig

READ_LIMIT = 20_000
_CHANGE = {Verdict.PROMOTE: "promote", Verdict.REFUTE: "refute", Verdict.DEMOTE: "demote"}


def cycle_settings(config: SpaceConfig) -> CycleSettings:
    return CycleSettings(
        thresholds=Thresholds(
            promote_confidence=config.promote_confidence,
            promote_support=config.promote_support,
            promote_accuracy=config.promote_accuracy,
            promote_evidence_z=config.promote_evidence_z,
            refute_confidence=config.refute_confidence,
            refute_contradictions=config.refute_contradictions,
            demote_window=config.demote_window,
            demote_contradictions=config.demote_contradictions,
        ),
        cluster_min_size=config.cluster_min_size,
        cluster_similarity=config.cluster_similarity,
        hypotheses_per_cluster=config.hypotheses_per_cluster,
        initial_confidence=config.initial_confidence,
        hypothesis_ttl_episodes=config.hypothesis_ttl_episodes,
        resonance=config.resonance,
        verification=config.verification,
        folding=config.folding,
        episodic=config.episodic,
    )


def _case(row: Experience) -> Case:
    return Case(
        id=row.id,
        action_type=row.action_type,
        state=row.symbolic_state,
        success=row.success,
        fail_tag=row.fail_tag,
        text=str(row.action.get("text", "")),
    )


def _held(rule: Rule) -> Held:
    record = Record(
        confidence=rule.confidence,
        support=rule.support,
        contradict=rule.contradict,
        recent=tuple(bool(x) for x in rule.recent),
        evidence=tuple(int(x) for x in rule.evidence_ids),
    )
    return Held(
        view=view(rule),
        record=record,
        attributed_through=rule.attributed_through,
        pinned=rule.pinned,
        created_episode=rule.created_episode,
    )


@dataclass
class _Reading:
    space_id: int
    episode: int
    surprises: int
    fresh_after: int
    newest: int
    config: SpaceConfig
    task: dict[str, Any]
    versions: dict[str, int]
    judged: list[Judged]
    drafts: list[Draft]
    clusters: int
    drafted_from: int
    experiences: int
    read_ms: float
    think_ms: float


def _read_and_decide(session: Session, space: Space) -> _Reading:
    started = time.perf_counter()
    config = config_of(space)
    settings = cycle_settings(config)
    rules = RuleRepository(session)
    # What a cycle attributes is what is served: hypotheses under test, active principles.
    held_rules = list(rules.served(space.id))
    oldest = min((r.attributed_through for r in held_rules), default=space.consolidated_through)
    rows = ExperienceRepository(session).for_cycle(space.id, oldest, READ_LIMIT)
    stored = [Stored(_case(r), r.surprise) for r in rows]
    fingerprints = frozenset(rules.fingerprints(space.id))
    statements = rules.statements(space.id)
    read_ms = (time.perf_counter() - started) * 1000
    started = time.perf_counter()
    held = [_held(r) for r in held_rules]
    judged = judge(held, stored, space.episodes_ended, settings)
    folded_now = {eid for j in judged for eid in j.fold}
    unfolded = [s for s, row in zip(stored, rows, strict=True) if not row.folded]
    drafter = drafter_for(config.reflection)
    clusters, used, drafts = draft(
        unfolded,
        space.consolidated_through,
        lambda cases: embed_cases(config.embedder, cases),
        drafter.draft,
        space.task,
        statements,
        fingerprints,
        settings,
        folded_now,
    )
    return _Reading(
        space_id=space.id,
        episode=space.episodes_ended,
        surprises=space.pending_surprises,
        fresh_after=space.consolidated_through,
        newest=max((r.id for r in rows), default=space.consolidated_through),
        config=config,
        task=space.task,
        versions={r.id: r.version for r in held_rules},
        judged=judged,
        drafts=drafts,
        clusters=clusters,
        drafted_from=used,
        experiences=len(rows),
        read_ms=read_ms,
        think_ms=(time.perf_counter() - started) * 1000,
    )


def _apply_judgement(session: Session, reading: _Reading) -> dict[str, int]:
    counts = {"promoted": 0, "refuted": 0, "demoted": 0, "folded": 0, "skipped": 0}
    experiences = ExperienceRepository(session)
    rules = RuleRepository(session).locked([j.id for j in reading.judged])
    now = utcnow()
    for judged in reading.judged:
        rule = rules.get(judged.id)
        if rule is None or rule.version != reading.versions.get(judged.id):
            counts["skipped"] += 1  # deleted or edited by an operator since the read
            continue
        before = snapshot(rule) if judged.verdict is not Verdict.KEEP else None
        record = judged.record
        rule.confidence, rule.support, rule.contradict = (
            record.confidence,
            record.support,
            record.contradict,
        )
        rule.recent, rule.evidence_ids = list(record.recent), list(record.evidence)
        rule.attributed_through = judged.attributed_through
        if judged.verdict is Verdict.PROMOTE:
            rule.tier, rule.status, rule.promoted_episode = "principle", "active", reading.episode
            rule.reinforced_episode = reading.episode
            counts["promoted"] += 1
        elif judged.verdict is Verdict.REFUTE:
            rule.status = "refuted"
            counts["refuted"] += 1
        elif judged.verdict is Verdict.DEMOTE:
            rule.tier, rule.status = "hypothesis", "testing"
            rule.created_episode = reading.episode  # its time in working memory starts again
            counts["demoted"] += 1
        if before is not None:
            rule.version += 1
            rule.updated_at = now
            session.flush()
            record_change(session, rule, _CHANGE[judged.verdict], None, before, now)
        if judged.fold:
            counts["folded"] += experiences.fold(reading.space_id, rule.id, judged.fold)
    return counts


def _store_drafts(session: Session, space: Space, reading: _Reading, source: str) -> int:
    rules = RuleRepository(session)
    known = set(rules.fingerprints(space.id))
    direct = not reading.config.verification
    stored = 0
    for made in reading.drafts:
        printed = fingerprint(made.type, made.actions, made.when, made.expect)
        if printed in known:
            continue
        known.add(printed)
        now = utcnow()
        rule = rules.add(
            Rule(
                id=new_rule_id(),
                space_id=space.id,
                tier="principle" if direct else "hypothesis",
                status="active" if direct else "testing",
                pinned=False,
                type=made.type,
                statement=made.statement,
                trigger_conditions=made.trigger_conditions,
                evidence=made.evidence,
                actions=list(made.actions),
                when=made.when,
                expect=made.expect,
                arms=[],
                fingerprint=printed,
                confidence=reading.config.initial_confidence,
                importance=1.0,
                support=0,
                contradict=0,
                evidence_ids=[],
                recent=[],
                source=source,
                attributed_through=reading.newest,
                created_episode=reading.episode,
                reinforced_episode=reading.episode,
                reinforcements=0,
                promoted_episode=reading.episode if direct else None,
                version=1,
                created_at=now,
                updated_at=now,
            )
        )
        record_change(session, rule, "draft", None, None, now)
        stored += 1
    return stored


def run_cycle(database: Database, space_name: str, trigger: str) -> ConsolidationReport:
    """Read, decide, write. The caller holds the space's consolidation lock."""
    started = time.perf_counter()
    with database.unit_of_work(write=False) as session:
        space = SpaceRepository(session).by_name(space_name)
        if space is None:
            raise NotFound(f"no space {space_name!r}")
        reading = _read_and_decide(session, space)
        source = drafter_for(reading.config.reflection).name
    write_started = time.perf_counter()
    with database.unit_of_work() as session:
        space = SpaceRepository(session).by_name(space_name)
        if space is None or space.id != reading.space_id:
            raise NotFound(f"space {space_name!r} went away during consolidation")
        counts = _apply_judgement(session, reading)
        drafted = _store_drafts(session, space, reading, source)
        if reading.judged or drafted:
            SpaceRepository(session).touch_rules(space.id)
        collected = 0
        if reading.config.forgetting:
            collected = collect_episodic(
                session,
                space,
                space.episodes_ended,
                reading.config.n_max,
                reading.config.folded_ttl_episodes,
            )
        SpaceRepository(session).mark_consolidated(
            space.id, space.episodes_ended, reading.surprises, reading.newest, utcnow()
        )
        report = ReportRepository(session).add(
            ConsolidationReport(
                space_id=space.id,
                trigger=trigger,
                episode=space.episodes_ended,
                clusters=reading.clusters,
                drafted=drafted,
                promoted=counts["promoted"],
                refuted=counts["refuted"],
                demoted=counts["demoted"],
                folded=counts["folded"],
                collected=collected,
                duration_ms=(time.perf_counter() - started) * 1000,
                details={
                    "surprises": reading.surprises,
                    "experiences_read": reading.experiences,
                    "clusters_with_news": reading.drafted_from,
                    "rules_judged": len(reading.judged),
                    "skipped_edited": counts["skipped"],
                    "drafter": source,
                    "read_ms": round(reading.read_ms, 3),
                    "think_ms": round(reading.think_ms, 3),
                    "write_ms": round((time.perf_counter() - write_started) * 1000, 3),
                },
            )
        )
        session.expunge(report)
    return report


def authorize(session: Session, principal: Principal, space_name: str) -> Space:
    return space_for(session, principal, space_name, Permission.CONSOLIDATE)
