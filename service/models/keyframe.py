from __future__ import annotations

from sqlalchemy import ForeignKey, Index, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base


class StoredKeyframe(Base):
    """One keyframe file of a space (named by its content) and how many experiences refer
    to it. A file whose count falls to zero is removed by the sweep (service.jobs.keyframes).
    """

    __tablename__ = "keyframes"
    __table_args__ = (Index("ix_keyframes_refs", "refs"),)

    space_id: Mapped[int] = mapped_column(
        ForeignKey("spaces.id", ondelete="CASCADE"), primary_key=True
    )
    name: Mapped[str] = mapped_column(String(80), primary_key=True)
    refs: Mapped[int] = mapped_column(Integer, default=0)
