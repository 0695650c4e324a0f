from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


class Space(Base):
    """One deployment context of one task; owns its memory, task card and config."""

    __tablename__ = "spaces"
    # SQLite would otherwise hand a deleted space's id to the next one, and with it whatever
    # still keys on the id (keyframe folders, other replicas' caches). PostgreSQL's sequence
    # never goes back.
    __table_args__ = {"sqlite_autoincrement": True}  # noqa: RUF012  (SQLAlchemy reads it)

    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(64), unique=True)
    task: Mapped[dict[str, Any]]
    config: Mapped[dict[str, Any]]
    version: Mapped[int] = mapped_column(Integer, default=1)
    # Episodes ended so far: the clock that decay, TTL and the consolidation interval count in.
    episodes_ended: Mapped[int] = mapped_column(Integer, default=0)
    last_consolidated_episode: Mapped[int] = mapped_column(Integer, default=0)
    pending_surprises: Mapped[int] = mapped_column(Integer, default=0)
    last_surprise_at: Mapped[datetime | None]
    # Bumped by every change to the space's rules; in-process caches of served rules key on it.
    rules_revision: Mapped[int] = mapped_column(Integer, default=0)
    # The newest experience the last consolidation cycle read, and when it ran.
    consolidated_through: Mapped[int] = mapped_column(Integer, default=0)
    last_consolidated_at: Mapped[datetime | None]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow, onupdate=utcnow)
