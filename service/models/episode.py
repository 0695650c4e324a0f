from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Boolean, Float, ForeignKey, Index, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


class Episode(Base):
    """An ended episode: its place on the space's episode clock and what its end did."""

    __tablename__ = "episodes"
    __table_args__ = (
        Index("uq_episodes_space_label", "space_id", "label", unique=True),
        Index("ix_episodes_space_number", "space_id", "number"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"))
    label: Mapped[str] = mapped_column(String(100))
    number: Mapped[int] = mapped_column(Integer)
    success: Mapped[bool] = mapped_column(Boolean)
    score: Mapped[float | None] = mapped_column(Float)
    experiences: Mapped[int] = mapped_column(Integer, default=0)
    mean_rho: Mapped[float | None] = mapped_column(Float)
    result: Mapped[dict[str, Any]]
    ended_at: Mapped[datetime] = mapped_column(default=utcnow)
