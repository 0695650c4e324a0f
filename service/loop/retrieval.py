"""Retrieval: rank the rules that apply to a query and write the planner's prompt block."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

ConfidenceTier = Literal["HIGH", "MEDIUM", "LOW"]


def confidence_tier(confidence: float) -> ConfidenceTier:
    if confidence >= 0.85:
        return "HIGH"
    if confidence >= 0.60:
        return "MEDIUM"
    return "LOW"


def recent_resonance(recent: Sequence[bool]) -> float:
    """Consistent share of a rule's recent matches; a rule nothing has tested yet scores 1."""
    return sum(recent) / len(recent) if recent else 1.0


def failing(recent: Sequence[bool], window: int, contradictions: int) -> bool:
    """A rule whose last matches mostly contradict it: a demoted principle that keeps failing
    is not shown to the planner, not even as a hypothesis."""
    return sum(1 for ok in recent[-window:] if not ok) >= contradictions


def score(relevance: float, confidence: float, importance: float, recent: Sequence[bool]) -> float:
    return relevance * confidence * importance * recent_resonance(recent)


@dataclass(frozen=True, slots=True)
class Line:
    type: str
    statement: str
    confidence: float


@dataclass(frozen=True, slots=True)
class ProbeLine:
    action_type: str
    statement: str
    reason: str


def prompt_block(
    principles: Sequence[Line], hypotheses: Sequence[Line], probes: Sequence[ProbeLine] = ()
) -> str:
    """The memory section of the planner's prompt; empty when memory has nothing to say."""
    parts: list[str] = []
    if principles:
        rows = [
            f"{n}. [{round(p.confidence * 100)}%] [{p.type}] {p.statement}"
            for n, p in enumerate(principles, 1)
        ]
        parts.append("## Learned Principles (Apply these!)\n\n" + "\n".join(rows))
    if hypotheses:
        rows = [f"{n}. [TESTING] {h.statement}" for n, h in enumerate(hypotheses, 1)]
        parts.append("## Hypotheses (Consider but verify)\n\n" + "\n".join(rows))
    if probes:
        rows = [
            f"{n}. Take {p.action_type} once here, though memory says: {p.statement} "
            f"({p.reason}); report it as a probe."
            for n, p in enumerate(probes, 1)
        ]
        parts.append("## Test once (to check it still holds)\n\n" + "\n".join(rows))
    return "\n\n".join(parts) + ("\n" if parts else "")


def estimate_tokens(text: str) -> int:
    """About four characters a token for English prose, as most tokenizers land."""
    return math.ceil(len(text) / 4)
