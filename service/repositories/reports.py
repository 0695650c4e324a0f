from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from service.models import ConsolidationReport


class ReportRepository:
    def __init__(self, session: Session) -> None:
        self.session = session

    def add(self, report: ConsolidationReport) -> ConsolidationReport:
        self.session.add(report)
        self.session.flush()
        return report

    def latest(self, space_id: int, limit: int) -> Sequence[ConsolidationReport]:
        rows = self.session.scalars(
            select(ConsolidationReport)
            .where(ConsolidationReport.space_id == space_id)
            .order_by(ConsolidationReport.id.desc())
            .limit(limit)
        ).all()
        return list(reversed(rows))
