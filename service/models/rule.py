from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import Boolean, Float, ForeignKey, Index, Integer, String, Text
from sqlalchemy.orm import Mapped, mapped_column

from service.db.base import Base, utcnow


class Rule(Base):
    """A hypothesis (tier 2, working memory) or a principle (tier 3, long-term memory).

    Both tiers share one table: promotion and demotion move a rule between tiers while it keeps
    its id, counts and history.
    """

    __tablename__ = "rules"
    __table_args__ = (
        Index("ix_rules_space_tier_status", "space_id", "tier", "status"),
        Index("ix_rules_space_fingerprint", "space_id", "fingerprint"),
        Index("ix_rules_space_created", "space_id", "created_at", "id"),
    )

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"))
    tier: Mapped[str] = mapped_column(String(16))  # hypothesis | principle
    status: Mapped[str] = mapped_column(String(16))  # testing promoted refuted | active retired
    pinned: Mapped[bool] = mapped_column(Boolean, default=False)
    type: Mapped[str] = mapped_column(String(16))
    statement: Mapped[str] = mapped_column(Text)
    trigger_conditions: Mapped[str] = mapped_column(Text, default="")
    evidence: Mapped[str] = mapped_column(Text, default="")
    actions: Mapped[list[str]]
    when: Mapped[dict[str, Any]]
    expect: Mapped[str | None] = mapped_column(String(16))
    arms: Mapped[list[Any]]
    fingerprint: Mapped[str] = mapped_column(String(64))
    confidence: Mapped[float] = mapped_column(Float)
    importance: Mapped[float] = mapped_column(Float, default=1.0)
    support: Mapped[int] = mapped_column(Integer, default=0)
    contradict: Mapped[int] = mapped_column(Integer, default=0)
    # Discounted evidence (service.loop.attribution.Record): outcomes inside the condition
    # that were (hits) or were not (misses) the predicted one, the prior they add to, and the
    # same action's outcomes outside the condition (the base rate the rule is tested against).
    hits: Mapped[float] = mapped_column(Float, default=0.0)
    misses: Mapped[float] = mapped_column(Float, default=0.0)
    prior_hits: Mapped[float] = mapped_column(Float, default=0.5)
    prior_misses: Mapped[float] = mapped_column(Float, default=0.5)
    base_hits: Mapped[float] = mapped_column(Float, default=0.0)
    base_misses: Mapped[float] = mapped_column(Float, default=0.0)
    # Inside the condition, where no other principle explains the outcome.
    alone_hits: Mapped[float] = mapped_column(Float, default=0.0)
    alone_misses: Mapped[float] = mapped_column(Float, default=0.0)
    evidence_ids: Mapped[list[Any]]
    # The outcomes (consistent or not) of the last matching experiences, newest last.
    recent: Mapped[list[Any]]
    source: Mapped[str] = mapped_column(String(32), default="operator")
    # The rule has been judged on the experiences with ids in (attributed_from,
    # attributed_through].
    attributed_from: Mapped[int] = mapped_column(Integer, default=0)
    attributed_through: Mapped[int] = mapped_column(Integer, default=0)
    # The space's episode clock when its action was last taken where its condition held.
    tried_episode: Mapped[int] = mapped_column(Integer, default=0)
    created_episode: Mapped[int] = mapped_column(Integer, default=0)
    reinforced_episode: Mapped[int] = mapped_column(Integer, default=0)
    reinforcements: Mapped[int] = mapped_column(Integer, default=0)
    # Set when a hypothesis became a principle by verification or an operator's promotion.
    promoted_episode: Mapped[int | None] = mapped_column(Integer)
    version: Mapped[int] = mapped_column(Integer, default=1)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(default=utcnow, onupdate=utcnow)


class RuleChange(Base):
    """One change to a rule: who (key), when, what it was before and after.

    Not tied to the rule by a foreign key, so the record of a deleted rule survives it.
    """

    __tablename__ = "rule_history"
    __table_args__ = (Index("ix_rule_history_rule", "rule_id", "id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    space_id: Mapped[int] = mapped_column(ForeignKey("spaces.id", ondelete="CASCADE"), index=True)
    rule_id: Mapped[str] = mapped_column(String(32))
    change: Mapped[str] = mapped_column(String(32))
    key_id: Mapped[str | None] = mapped_column(String(32))
    before: Mapped[dict[str, Any] | None]
    after: Mapped[dict[str, Any] | None]
    at: Mapped[datetime] = mapped_column(default=utcnow)
