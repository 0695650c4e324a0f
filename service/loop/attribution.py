"""Action-level attribution (the paper's Appendix A): judge a rule only by the experiences
where the action it speaks about was attempted in the state it names."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

EVIDENCE_KEPT = 500


def updated_confidence(confidence: float, r_a: float) -> float:
    """The piecewise update: a clear agreement or disagreement moves confidence by up to 0.1,
    a mixed round nudges it by 0.02 toward the side it leans. Rounded to six places, so that
    three clean rounds from 0.5 reach the 0.8 line instead of 0.7999999999999999."""
    return round(_step(confidence, r_a), 6)


def _step(confidence: float, r_a: float) -> float:
    if r_a >= 0.7:
        return min(1.0, confidence + 0.1 * r_a)
    if r_a <= 0.3:
        return max(0.0, confidence - 0.1 * (1.0 - r_a))
    if r_a > 0.5:
        return min(1.0, confidence + 0.02)
    if r_a < 0.5:
        return max(0.0, confidence - 0.02)
    return confidence


@dataclass(frozen=True, slots=True)
class Record:
    """A rule's track record."""

    confidence: float
    support: int = 0
    contradict: int = 0
    recent: tuple[bool, ...] = ()
    evidence: tuple[int, ...] = ()

    @property
    def accuracy(self) -> float:
        total = self.support + self.contradict
        return self.support / total if total else 0.0

    def contradictions_in(self, window: int) -> int:
        return sum(1 for ok in self.recent[-window:] if not ok)


def attribute(record: Record, verdicts: Sequence[tuple[int, bool]], window: int) -> Record:
    """One round: ``verdicts`` are (experience id, consistent) for the new matching
    experiences; r_a is their consistent share."""
    if not verdicts:
        return record
    agreed = [eid for eid, ok in verdicts if ok]
    r_a = len(agreed) / len(verdicts)
    return replace(
        record,
        confidence=updated_confidence(record.confidence, r_a),
        support=record.support + len(agreed),
        contradict=record.contradict + len(verdicts) - len(agreed),
        recent=(*record.recent, *(ok for _, ok in verdicts))[-max(window, 1) :],
        evidence=(*record.evidence, *agreed)[-EVIDENCE_KEPT:],
    )
