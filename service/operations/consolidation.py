"""One consolidation cycle for a space, and its report."""

from __future__ import annotations

import time

from sqlalchemy.orm import Session

from service.auth import Permission, Principal
from service.models import ConsolidationReport, Space
from service.operations.common import space_for
from service.repositories.reports import ReportRepository
from service.repositories.spaces import SpaceRepository
from service.schemas.report import ConsolidationReportRead


def run_cycle(session: Session, space: Space, trigger: str) -> ConsolidationReport:
    started = time.perf_counter()
    surprises = space.pending_surprises
    SpaceRepository(session).mark_consolidated(space.id, space.episodes_ended, surprises)
    return ReportRepository(session).add(
        ConsolidationReport(
            space_id=space.id,
            trigger=trigger,
            episode=space.episodes_ended,
            clusters=0,
            drafted=0,
            promoted=0,
            refuted=0,
            demoted=0,
            folded=0,
            collected=0,
            duration_ms=(time.perf_counter() - started) * 1000,
            details={"surprises": surprises},
        )
    )


def consolidate(session: Session, principal: Principal, space_name: str) -> ConsolidationReportRead:
    space = space_for(session, principal, space_name, Permission.CONSOLIDATE)
    report = run_cycle(session, space, "manual")
    return ConsolidationReportRead.model_validate(report, from_attributes=True)
