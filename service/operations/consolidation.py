"""One consolidation cycle for a space: read in one transaction, decide with the loop, write
the decisions in a second, short one. A rule an operator edited meanwhile is left alone until
the next cycle, so the loop never overwrites a person's change."""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.db.base import utcnow
from service.db.session import Database
from service.embedding import embedder_for
from service.errors import NotFound
from service.loop.attribution import drafted
from service.loop.clustering import Similarities
from service.loop.cycle import CycleSettings, Drafting, Judged, draft, judge
from service.loop.rules import fingerprint
from service.loop.verification import Thresholds, Verdict
from service.models import ConsolidationReport, Rule, Space
from service.operations.common import new_rule_id, space_for
from service.operations.cycle_reading import Snapshot, embedding, read
from service.operations.episodes import collect_episodic
from service.operations.rules import keep_record, record_change, record_columns
from service.operations.rules import snapshot as snapshot_of
from service.reflection.base import Drafter, Usage
from service.reflection.chat import ImageLoader
from service.reflection.registry import drafter_for
from service.repositories.experiences import ExperienceRepository
from service.repositories.reports import ReportRepository
from service.repositories.rules import RuleRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.space import SpaceConfig

_CHANGE = {Verdict.PROMOTE: "promote", Verdict.REFUTE: "refute", Verdict.DEMOTE: "demote"}


def cycle_settings(config: SpaceConfig) -> CycleSettings:
    return CycleSettings(
        thresholds=Thresholds(
            promote_confidence=config.promote_confidence,
            promote_support=config.promote_support,
            promote_accuracy=config.promote_accuracy,
            promote_evidence_z=config.promote_evidence_z,
            test=config.promotion_test,
            promote_bayes_factor=config.promote_bayes_factor,
            refute_belief=config.refute_belief,
            demote_belief=config.demote_belief,
            refute_confidence=config.refute_confidence,
            refute_contradictions=config.refute_contradictions,
            demote_window=config.demote_window,
            demote_contradictions=config.demote_contradictions,
        ),
        cluster_min_size=config.cluster_min_size,
        cluster_similarity=config.cluster_similarity,
        hypotheses_per_cluster=config.hypotheses_per_cluster,
        draft_accuracy=config.draft_accuracy,
        initial_confidence=config.initial_confidence,
        hypothesis_ttl_episodes=config.hypothesis_ttl_episodes,
        reliability_memory=config.reliability_memory,
        resonance=config.resonance,
        verification=config.verification,
        folding=config.folding,
        episodic=config.episodic,
    )


@dataclass
class _Reading:
    snapshot: Snapshot
    judged: list[Judged]
    drafting: Drafting
    usage: Usage
    source: str
    new_vectors: dict[int, bytes]
    think_ms: float


# The similarities of each recently consolidated space's distinct states, kept from one of
# its cycles to the next (loop/clustering.py); a few spaces at a time, at most 16 MB each.
_KEPT: OrderedDict[tuple[int, str], Similarities] = OrderedDict()
KEPT_SPACES = 4
_KEPT_LOCK = threading.Lock()


def _similarities(space_id: int, embedder: str) -> Similarities:
    with _KEPT_LOCK:
        kept = _KEPT.pop((space_id, embedder), None) or Similarities()
        _KEPT[(space_id, embedder)] = kept
        while len(_KEPT) > KEPT_SPACES:
            _KEPT.popitem(last=False)
        return kept


def _decide(snapshot: Snapshot, drafter: Drafter) -> _Reading:
    started = time.perf_counter()
    settings = cycle_settings(snapshot.config)
    judged = judge(snapshot.held, snapshot.stored, snapshot.episode, settings)
    folded_now = {eid for j in judged for eid in j.fold}
    unfolded = [s for s in snapshot.stored if s.case.id not in snapshot.folded]
    new_vectors: dict[int, bytes] = {}
    embedder = embedder_for(snapshot.config.embedder)
    drafting = draft(
        unfolded,
        snapshot.fresh_after,
        embedding(embedder, snapshot.vectors, new_vectors),
        drafter.draft,
        snapshot.task,
        snapshot.statements,
        snapshot.fingerprints,
        settings,
        folded_now,
        snapshot.known,
        snapshot.refuted,
        None if embedder.centre else _similarities(snapshot.space_id, snapshot.config.embedder),
        snapshot.aside,
    )
    return _Reading(
        snapshot=snapshot,
        judged=judged,
        drafting=drafting,
        usage=drafter.usage,
        source=drafter.name,
        new_vectors=new_vectors,
        think_ms=(time.perf_counter() - started) * 1000,
    )


def _served_fields(rule: Rule) -> tuple[object, ...]:
    """What a served snapshot holds of a rule that judgement may change."""
    return (
        rule.tier,
        rule.status,
        rule.confidence,
        rule.support,
        rule.contradict,
        tuple(rule.recent),
        rule.tried_episode,
        rule.reinforced_episode,
    )


def _apply_judgement(session: Session, reading: _Reading) -> dict[str, int]:
    """Writes the verdicts; ``counts["served"]`` says how many rules changed in a way a
    served snapshot shows (the rest keep every replica's snapshot of the space current)."""
    counts = {"promoted": 0, "refuted": 0, "demoted": 0, "folded": 0, "skipped": 0, "served": 0}
    snapshot = reading.snapshot
    experiences = ExperienceRepository(session)
    rules = RuleRepository(session).locked([j.id for j in reading.judged])
    now = utcnow()
    for judged in reading.judged:
        rule = rules.get(judged.id)
        if rule is None or rule.version != snapshot.versions.get(judged.id):
            counts["skipped"] += 1  # deleted or edited by an operator since the read
            continue
        before = snapshot_of(rule) if judged.verdict is not Verdict.KEEP else None
        seen = (rule.confidence, rule.support, rule.contradict)
        served = _served_fields(rule)
        keep_record(rule, judged.record)
        rule.attributed_through = judged.attributed_through
        if judged.tried_episode is not None:
            rule.tried_episode = max(rule.tried_episode, judged.tried_episode)
        if judged.verdict is Verdict.PROMOTE:
            rule.tier, rule.status, rule.promoted_episode = "principle", "active", snapshot.episode
            rule.reinforced_episode = snapshot.episode
            counts["promoted"] += 1
        elif judged.verdict is Verdict.REFUTE:
            rule.status = "refuted"
            counts["refuted"] += 1
        elif judged.verdict is Verdict.DEMOTE:
            rule.tier, rule.status = "hypothesis", "testing"
            rule.created_episode = snapshot.episode  # its time in working memory starts again
            counts["demoted"] += 1
        if before is not None or seen != (rule.confidence, rule.support, rule.contradict):
            # Every change a client can see changes the rule's ETag.
            rule.version += 1
            rule.updated_at = now
        if _served_fields(rule) != served:
            counts["served"] += 1
        if before is not None:
            # The cycle marks the space's rules changed once, after all its writes.
            record_change(session, rule, _CHANGE[judged.verdict], None, before, now, touch=False)
        if judged.fold:
            counts["folded"] += experiences.fold(snapshot.space_id, rule.id, judged.fold)
    return counts


def _store_drafts(session: Session, space: Space, reading: _Reading) -> int:
    rules = RuleRepository(session)
    snapshot = reading.snapshot
    known = set(rules.fingerprints(space.id))
    direct = not snapshot.config.verification
    settings = cycle_settings(snapshot.config)
    stored = 0
    for made in reading.drafting.drafts:
        printed = fingerprint(made.type, made.actions, made.when, made.expect)
        if printed in known:
            continue
        known.add(printed)
        now = utcnow()
        record = drafted(
            snapshot.config.initial_confidence,
            made.seen,
            made.outside,
            settings.reliability_memory,
            settings.paper_update,
        )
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
                **record_columns(record),
                importance=1.0,
                source=made.source or reading.source,
                attributed_from=snapshot.newest,
                attributed_through=snapshot.newest,
                tried_episode=snapshot.episode,
                created_episode=snapshot.episode,
                reinforced_episode=snapshot.episode,
                reinforcements=0,
                promoted_episode=snapshot.episode if direct else None,
                version=1,
                created_at=now,
                updated_at=now,
            )
        )
        record_change(session, rule, "draft", None, None, now, touch=False)
        stored += 1
    return stored


def _details(reading: _Reading, skipped: int, write_ms: float) -> dict[str, Any]:
    snapshot, drafting = reading.snapshot, reading.drafting
    return {
        "surprises": snapshot.surprises,
        "experiences_read": len(snapshot.stored),
        "clusters_with_news": drafting.used,
        "rules_judged": len(reading.judged),
        "skipped_edited": skipped,
        "drafter": reading.source,
        "draft_failures": len(drafting.failures),
        "embedded": len(reading.new_vectors),
        "llm": reading.usage.as_dict(),
        "read_ms": round(snapshot.read_ms, 3),
        "think_ms": round(reading.think_ms, 3),
        "llm_ms": round(reading.usage.seconds * 1000, 3),
        "write_ms": round(write_ms, 3),
    }


def run_cycle(
    database: Database,
    space_name: str,
    trigger: str,
    load_image: ImageLoader | None = None,
) -> ConsolidationReport:
    """Read, decide (with no transaction open, as a model may take seconds), write.
    The caller holds the space's consolidation lock."""
    started = time.perf_counter()
    with database.unit_of_work(write=False) as session:
        space = SpaceRepository(session).by_name(space_name)
        if space is None:
            raise NotFound(f"no space {space_name!r}")
        snapshot = read(session, space)
    drafter = drafter_for(snapshot.config, space_name, load_image)
    reading = _decide(snapshot, drafter)
    write_started = time.perf_counter()
    with database.unit_of_work() as session:
        # The space's row before any rule's: records and episode ends take it first and then
        # update rules, so the other order deadlocks with them on PostgreSQL.
        space = SpaceRepository(session).by_name(space_name, lock=True)
        if space is None or space.id != snapshot.space_id:
            raise NotFound(f"space {space_name!r} went away during consolidation")
        counts = _apply_judgement(session, reading)
        drafted = _store_drafts(session, space, reading)
        if reading.new_vectors:
            ExperienceRepository(session).store_embeddings(reading.new_vectors)
        if snapshot.rejudged:
            ExperienceRepository(session).rejudged(snapshot.space_id, snapshot.rejudged)
        if counts.pop("served") or drafted:
            SpaceRepository(session).touch_rules(space.id)
        collected = 0
        if snapshot.config.forgetting:
            collected = collect_episodic(
                session,
                space,
                space.episodes_ended,
                snapshot.config.n_max,
                snapshot.config.folded_ttl_episodes,
            )
        # A cluster whose drafter failed keeps its news (and one pending surprise, so the
        # scheduler comes back to it) for the next cycle.
        retry = reading.drafting.retry_after
        SpaceRepository(session).mark_consolidated(
            space.id,
            space.episodes_ended,
            snapshot.surprises,
            snapshot.newest if retry is None else min(snapshot.newest, retry),
            utcnow(),
            keep_pending=retry is not None,
        )
        report = ReportRepository(session).add(
            ConsolidationReport(
                space_id=space.id,
                trigger=trigger,
                episode=space.episodes_ended,
                clusters=reading.drafting.clusters,
                drafted=drafted,
                promoted=counts["promoted"],
                refuted=counts["refuted"],
                demoted=counts["demoted"],
                folded=counts["folded"],
                collected=collected,
                duration_ms=(time.perf_counter() - started) * 1000,
                details=_details(
                    reading, counts["skipped"], (time.perf_counter() - write_started) * 1000
                ),
            )
        )
        session.expunge(report)
    return report


def authorize(session: Session, principal: Principal, space_name: str) -> Space:
    return space_for(session, principal, space_name, Permission.CONSOLIDATE)
