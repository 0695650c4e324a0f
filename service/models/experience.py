from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Boolean, Float, ForeignKey, Index, Integer, LargeBinary, String
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


class Experience(Base):
    """Tier 1, episodic memory: one attempted action and what came of it."""

    __tablename__ = "experiences"
    __table_args__ = (
        Index("uq_experiences_space_client", "space_id", "client_id", unique=True),
        Index("ix_experiences_space_episode", "space_id", "episode"),
        Index("ix_experiences_space_action", "space_id", "action_type"),
        Index("ix_experiences_space_success", "space_id", "success"),
        Index("ix_experiences_space_folded", "space_id", "folded"),
        Index("ix_experiences_space_rejudge", "space_id", "rejudge"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"))
    client_id: Mapped[str | None] = mapped_column(String(200))
    body_hash: Mapped[str] = mapped_column(String(64))
    episode: Mapped[str] = mapped_column(String(100))
    step: Mapped[int] = mapped_column(Integer, default=0)
    # The space's episode clock when this was recorded; ages are counted against it.
    recorded_episode: Mapped[int] = mapped_column(Integer, default=0)
    action_type: Mapped[str] = mapped_column(String(100))
    action: Mapped[dict[str, Any]]
    success: Mapped[bool] = mapped_column(Boolean)
    # False once it or an experience it caused (directly or down a chain) has failed.
    eventual_success: Mapped[bool] = mapped_column(Boolean)
    # Set when a consequence turned a success that a cycle may have judged into a failure;
    # the next cycle takes back what it concluded and clears it.
    rejudge: Mapped[bool] = mapped_column(Boolean, default=False)
    probe_of: Mapped[str | None] = mapped_column(String(32))
    reward: Mapped[float | None] = mapped_column(Float)
    fail_tag: Mapped[str | None] = mapped_column(String(100))
    error_code: Mapped[int | None] = mapped_column(Integer)
    outcome: Mapped[dict[str, Any]]
    context: Mapped[dict[str, Any]]
    symbolic_state: Mapped[dict[str, Any]]
    observation: Mapped[dict[str, Any]]
    # What the client said it applied, and the rules resonance was computed over.
    applied: Mapped[dict[str, Any]]
    active_rules: Mapped[list[str]]
    rho: Mapped[float] = mapped_column(Float, default=0.0)
    surprise: Mapped[bool] = mapped_column(Boolean, default=True)
    folded: Mapped[bool] = mapped_column(Boolean, default=False)
    folded_into: Mapped[str | None] = mapped_column(String(32))
    embedding: Mapped[bytes | None] = mapped_column(LargeBinary)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Consequence(Base):
    """A link from an experience to an earlier one of the same episode whose action its
    outcome is blamed on: reported by the client (``caused_by``) or inferred by the service
    (the space's ``hindsight`` option); or one whose effect it reverses (``undoes``)."""

    __tablename__ = "consequences"
    __table_args__ = (
        Index("uq_consequences_cause_effect", "cause_id", "effect_id", unique=True),
        Index("ix_consequences_effect", "effect_id"),
    )

    id: Mapped[int] = mapped_column(primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"), index=True)
    cause_id: Mapped[int] = mapped_column(ForeignKey("experiences.id", ondelete="CASCADE"))
    effect_id: Mapped[int] = mapped_column(ForeignKey("experiences.id", ondelete="CASCADE"))
    inferred: Mapped[bool] = mapped_column(Boolean, default=False)
    # The effect reverses the cause (``undoes``) rather than being blamed on it.
    undoes: Mapped[bool] = mapped_column(Boolean, default=False)
