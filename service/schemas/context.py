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


class ContextRead(BaseModel):
    principles: list[ServedRule]
    hypotheses: list[ServedRule]
    prompt_block: str
    token_estimate: int
