from __future__ import annotations

from datetime import datetime, timedelta
from typing import Any

from sqlalchemy import Float, ForeignKey, Index, Integer, String
from sqlalchemy.engine.default import DefaultExecutionContext
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


def _cycle_start(context: DefaultExecutionContext) -> datetime:
    """A report is written as its cycle ends, ``duration_ms`` after the cycle began."""
    parameters: dict[str, Any] = context.get_current_parameters()  # type: ignore[no-untyped-call]
    elapsed = parameters.get("duration_ms") or 0.0
    return utcnow() - timedelta(milliseconds=float(elapsed))


class ConsolidationReport(Base):
    """What one consolidation cycle did to a space."""

    __tablename__ = "consolidation_reports"
    __table_args__ = (Index("ix_consolidation_reports_space", "space_id", "id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"))
    trigger: Mapped[str] = mapped_column(String(16))
    episode: Mapped[int] = mapped_column(Integer)
    clusters: Mapped[int] = mapped_column(Integer, default=0)
    drafted: Mapped[int] = mapped_column(Integer, default=0)
    promoted: Mapped[int] = mapped_column(Integer, default=0)
    refuted: Mapped[int] = mapped_column(Integer, default=0)
    demoted: Mapped[int] = mapped_column(Integer, default=0)
    folded: Mapped[int] = mapped_column(Integer, default=0)
    collected: Mapped[int] = mapped_column(Integer, default=0)
    duration_ms: Mapped[float] = mapped_column(Float, default=0.0)
    details: Mapped[dict[str, Any]]
    started_at: Mapped[datetime] = mapped_column(default=_cycle_start)
