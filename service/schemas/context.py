"""What the planner reads before a decision."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field


class ServedRule(BaseModel):
    id: str
    tier: Literal["hypothesis", "principle"]
    type: str
    statement: str
    actions: list[str]
    when: dict[str, Any]
    expect: str | None
    confidence: float
    confidence_tier: Literal["HIGH", "MEDIUM", "LOW"]
    importance: float
    score: float = Field(description="relevance x confidence x importance x recent resonance")


class Probe(BaseModel):
    """A principle to test once on purpose: take ``action_type`` here although it says
    otherwise, and report the experience with ``probe_of``."""

    rule_id: str
    action_type: str
    statement: str
    reason: str


class ContextRead(BaseModel):
    principles: list[ServedRule]
    hypotheses: list[ServedRule]
    probes: list[Probe] = Field(
        default_factory=list, description="Usually empty; at most a small share of reads"
    )
    prompt_block: str
    token_estimate: int
