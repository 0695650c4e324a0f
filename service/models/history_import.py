from __future__ import annotations

from datetime import datetime

from sqlalchemy import ForeignKey, String
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


class ImportedChange(Base):
    """Marks a history row that came in with an import: its key and time are what the file
    said, not a change made here. The key that imported it and when are kept beside it."""

    __tablename__ = "rule_history_imports"

    history_id: Mapped[int] = mapped_column(
        ForeignKey("rule_history.id", ondelete="CASCADE"), primary_key=True
    )
    imported_by: Mapped[str | None] = mapped_column(String(32))
    imported_at: Mapped[datetime] = mapped_column(default=utcnow)
