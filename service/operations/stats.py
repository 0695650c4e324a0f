from __future__ import annotations

from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.operations.common import space_for
from service.repositories.consequences import ConsequenceRepository
from service.repositories.episodes import EpisodeRepository
from service.repositories.experiences import ExperienceRepository
from service.repositories.reports import ReportRepository
from service.repositories.rules import RuleRepository
from service.schemas.report import ConsolidationReportRead
from service.schemas.stats import EpisodeResonance, ReflectionUsage, StatsRead, TierCounts

EPISODES_SHOWN = 200
REPORTS_SHOWN = 50


def stats(session: Session, principal: Principal, space_name: str) -> StatsRead:
    space = space_for(session, principal, space_name, Permission.STATS_READ)
    total, folded = ExperienceRepository(session).counts(space.id)
    links, inferred = ConsequenceRepository(session).counts(space.id)
    rules = RuleRepository(session)
    counts = rules.counts(space.id)
    tiers = TierCounts(
        experiences=total,
        experiences_folded=folded,
        hypotheses_testing=counts.get(("hypothesis", "testing"), 0),
        hypotheses_promoted=rules.promoted_count(space.id),
        hypotheses_refuted=counts.get(("hypothesis", "refuted"), 0),
        principles_active=counts.get(("principle", "active"), 0),
        principles_retired=counts.get(("principle", "retired"), 0),
        principles_pinned=rules.pinned_count(space.id),
        consequences=links,
        consequences_inferred=inferred,
        probes_taken=ExperienceRepository(session).probes(space.id),
    )
    episodes = EpisodeRepository(session).latest(space.id, EPISODES_SHOWN)
    reports = ReportRepository(session).latest(space.id, REPORTS_SHOWN)
    return StatsRead(
        space=space.name,
        episodes_ended=space.episodes_ended,
        pending_surprises=space.pending_surprises,
        tiers=tiers,
        resonance=[
            EpisodeResonance(
                episode=e.label,
                number=e.number,
                success=e.success,
                experiences=e.experiences,
                mean_rho=e.mean_rho,
            )
            for e in episodes
        ],
        reports=[ConsolidationReportRead.model_validate(r, from_attributes=True) for r in reports],
        reflection=reflection_usage([r.details for r in reports]),
    )


def reflection_usage(details: Sequence[Mapping[str, Any]]) -> ReflectionUsage:
    totals: dict[str, Any] = {"requests": 0, "prompt_tokens": 0, "completion_tokens": 0}
    totals |= {"images": 0, "seconds": 0.0, "fallbacks": 0}
    rejected: Counter[str] = Counter()
    failed: Counter[str] = Counter()
    for detail in details:
        llm = detail.get("llm") or {}
        for name in totals:
            totals[name] += llm.get(name, 0)
        rejected.update(llm.get("rejected") or {})
        failed.update(llm.get("failed") or {})
    return ReflectionUsage(
        cycles=len(details),
        rejected=dict(rejected),
        failed=dict(failed),
        **{**totals, "seconds": round(totals["seconds"], 3)},
    )
