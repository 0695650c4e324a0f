"""Promotion, refutation and demotion: what a rule's record means for its tier."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from service.loop.attribution import Record


class Verdict(StrEnum):
    KEEP = "keep"
    PROMOTE = "promote"
    REFUTE = "refute"
    DEMOTE = "demote"


@dataclass(frozen=True, slots=True)
class Thresholds:
    promote_confidence: float = 0.8
    promote_support: int = 3
    promote_accuracy: float = 0.85
    refute_confidence: float = 0.3
    refute_contradictions: int = 2
    demote_window: int = 5
    demote_contradictions: int = 3
    # Promotion asks the accuracy's lower confidence bound (Wilson, this many standard
    # errors) to clear promote_accuracy, so a lucky streak of three does not make a principle.
    # 0 compares the raw accuracy, as the paper does.
    promote_evidence_z: float = 1.64


def lower_bound(successes: int, total: int, z: float) -> float:
    """Wilson score interval's lower end for a share of ``successes`` in ``total``."""
    if total == 0:
        return 0.0
    if z <= 0:
        return successes / total
    share = successes / total
    spread = z * math.sqrt(share * (1 - share) / total + z * z / (4 * total * total))
    return (share + z * z / (2 * total) - spread) / (1 + z * z / total)


def judge_hypothesis(record: Record, t: Thresholds) -> Verdict:
    if (
        record.confidence >= t.promote_confidence
        and record.support >= t.promote_support
        and lower_bound(record.support, record.support + record.contradict, t.promote_evidence_z)
        >= t.promote_accuracy
        and record.contradictions_in(t.demote_window) < t.demote_contradictions
    ):
        return Verdict.PROMOTE
    if record.confidence <= t.refute_confidence and record.contradict >= t.refute_contradictions:
        return Verdict.REFUTE
    return Verdict.KEEP


def judge_principle(record: Record, t: Thresholds) -> Verdict:
    """A principle falls back to working memory when it reaches the refutation line, or as
    soon as enough of its last matching experiences contradict it (stale knowledge)."""
    if record.confidence <= t.refute_confidence and record.contradict >= t.refute_contradictions:
        return Verdict.DEMOTE
    if record.contradictions_in(t.demote_window) >= t.demote_contradictions:
        return Verdict.DEMOTE
    return Verdict.KEEP


def demoted(record: Record, t: Thresholds, initial_confidence: float) -> Record:
    """A demoted rule starts over in working memory below the promotion line; its counts and
    its recent window stay, so it is not served while it keeps failing."""
    ceiling = min(initial_confidence, t.promote_confidence - 0.1)
    return Record(
        confidence=min(record.confidence, ceiling),
        support=record.support,
        contradict=record.contradict,
        recent=record.recent,
        evidence=record.evidence,
    )
