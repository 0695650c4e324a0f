"""Action-level attribution (the paper's Appendix A): judge a rule only by the experiences
where the action it speaks about was attempted in the state it names.

A rule's record keeps two tallies of what later experience said. Inside its condition, how
often the outcome was the one it predicts (``hits``) or not (``misses``); outside it, for the
same action, how often that outcome happened anyway (``base``): what the action does when the
rule has nothing to say. Both are discounted, so old evidence weighs less than new: each new
observation multiplies the weight of the earlier ones by ``1 - 1/memory``.

A rule's confidence is its measured reliability: the posterior mean of "its prediction comes
true" given its prior and its hits and misses. The paper's piecewise update is kept for the
old gate (``Thresholds.test == "wilson"``), where it moves confidence instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

EVIDENCE_KEPT = 500
RELIABILITY_MEMORY = 50
# A fresh rule believes nothing yet: its prior is worth one observation, split evenly.
PRIOR = (0.5, 0.5)


def updated_confidence(confidence: float, r_a: float) -> float:
    """The paper's piecewise update: a clear agreement or disagreement moves confidence by up
    to 0.1, a mixed round nudges it by 0.02 toward the side it leans. Rounded to six places,
    so that three clean rounds from 0.5 reach the 0.8 line instead of 0.7999999999999999."""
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
    hits: float = 0.0
    misses: float = 0.0
    prior: tuple[float, float] = PRIOR
    # Outside the rule's condition, same action: (its predicted outcome happened, did not).
    base: tuple[float, float] = (0.0, 0.0)
    # Inside it, where no other principle explains the outcome: (consistent, not). The test
    # of whether the condition matters weighs these against ``base``.
    alone: tuple[float, float] = (0.0, 0.0)
    recent: tuple[bool, ...] = ()
    evidence: tuple[int, ...] = ()

    @property
    def accuracy(self) -> float:
        total = self.support + self.contradict
        return self.support / total if total else 0.0

    @property
    def reliability(self) -> float:
        """Posterior mean of "the rule's prediction comes true where it speaks"."""
        agreed = self.prior[0] + self.hits
        return agreed / (agreed + self.prior[1] + self.misses)

    def contradictions_in(self, window: int) -> int:
        return sum(1 for ok in self.recent[-window:] if not ok)


def discount(memory: int) -> float:
    return 1.0 - 1.0 / max(1, memory)


def _reliability_rounded(record: Record) -> float:
    return round(record.reliability, 6)


@dataclass(frozen=True, slots=True)
class Round:
    """What one cycle brings a rule: verdicts (experience id, consistent) on the new matching
    experiences in id order, and the outcomes of the new same-action experiences it did not
    match (how many had the outcome it predicts, how many not)."""

    verdicts: Sequence[tuple[int, bool]] = ()
    outside: tuple[int, int] = (0, 0)
    # The verdicts (consistent, not) on the matching experiences no other principle explains.
    alone: tuple[int, int] | None = None


def attribute(
    record: Record,
    new: Round,
    window: int,
    memory: int = RELIABILITY_MEMORY,
    paper_update: bool = False,
) -> Record:
    """One round of attribution. ``paper_update`` moves confidence by the paper's piecewise
    rule (the old gate); otherwise confidence is the measured reliability."""
    verdicts = new.verdicts
    if not verdicts and new.outside == (0, 0):
        return record
    keep = discount(memory)
    hits, misses = record.hits, record.misses
    for _, ok in verdicts:
        hits, misses = hits * keep + ok, misses * keep + (not ok)
    outside_hits, outside_misses = new.outside
    fade = keep ** (outside_hits + outside_misses)
    base = (record.base[0] * fade + outside_hits, record.base[1] * fade + outside_misses)
    alone_hits, alone_misses = (
        new.alone
        if new.alone is not None
        else (
            sum(ok for _, ok in verdicts),
            sum(not ok for _, ok in verdicts),
        )
    )
    fade = keep ** (alone_hits + alone_misses)
    alone = (record.alone[0] * fade + alone_hits, record.alone[1] * fade + alone_misses)
    agreed = [eid for eid, ok in verdicts if ok]
    updated = replace(
        record,
        support=record.support + len(agreed),
        contradict=record.contradict + len(verdicts) - len(agreed),
        hits=hits,
        misses=misses,
        base=base,
        alone=alone,
        recent=(*record.recent, *(ok for _, ok in verdicts))[-max(window, 1) :],
        evidence=(*record.evidence, *agreed)[-EVIDENCE_KEPT:],
    )
    if paper_update:
        if not verdicts:
            return updated
        r_a = len(agreed) / len(verdicts)
        return replace(updated, confidence=updated_confidence(record.confidence, r_a))
    return replace(updated, confidence=_reliability_rounded(updated))


@dataclass(frozen=True, slots=True)
class Rejudged:
    """An experience the rule was judged on whose eventual outcome has since changed.
    ``inside``: it matched the rule's condition; ``was`` and ``now``: whether its outcome was,
    and is, the one the rule predicts."""

    id: int
    inside: bool
    was: bool
    now: bool


def rejudged(record: Record, changes: Sequence[Rejudged], paper_update: bool = False) -> Record:
    """Take back what earlier rounds concluded from outcomes that later turned out otherwise
    (a success whose consequence failed). The change is recent, so it is counted at full
    weight; in the recent window the newest entry of the old verdict is flipped."""
    changes = [c for c in changes if c.was != c.now]
    if not changes:
        return record
    support, contradict = record.support, record.contradict
    hits, misses = record.hits, record.misses
    base_hits, base_misses = record.base
    alone_hits, alone_misses = record.alone
    recent = list(record.recent)
    evidence = list(record.evidence)
    for change in changes:
        if not change.inside:
            step = 1.0 if change.now else -1.0
            base_hits, base_misses = max(0.0, base_hits + step), max(0.0, base_misses - step)
            continue
        # Whether another principle explained it is not known here: the tally of
        # unexplained cases moves the same way, as long as it has something to move.
        if change.was:
            support, contradict = max(0, support - 1), contradict + 1
            hits, misses = max(0.0, hits - 1.0), misses + 1.0
            if alone_hits >= 1.0:
                alone_hits, alone_misses = alone_hits - 1.0, alone_misses + 1.0
            evidence = [eid for eid in evidence if eid != change.id]
        else:
            support, contradict = support + 1, max(0, contradict - 1)
            hits, misses = hits + 1.0, max(0.0, misses - 1.0)
            if alone_misses >= 1.0:
                alone_hits, alone_misses = alone_hits + 1.0, alone_misses - 1.0
            evidence.append(change.id)
        for n in range(len(recent) - 1, -1, -1):
            if recent[n] == change.was:
                recent[n] = change.now
                break
    updated = replace(
        record,
        support=support,
        contradict=contradict,
        hits=hits,
        misses=misses,
        base=(base_hits, base_misses),
        alone=(alone_hits, alone_misses),
        recent=tuple(recent),
        evidence=tuple(evidence[-EVIDENCE_KEPT:]),
    )
    if paper_update:
        return updated
    return replace(updated, confidence=_reliability_rounded(updated))


def seeded(confidence: float, observations: int, memory: int = RELIABILITY_MEMORY) -> Record:
    """The record of a rule someone vouches for (an operator, an import): its reliability is
    the confidence given, held with the weight of the observations it claims (at most the
    memory) plus the one a fresh rule has. Only what is observed here afterwards counts
    toward promotion."""
    weight = sum(PRIOR) + min(max(0, observations), memory)
    return Record(
        confidence=confidence,
        prior=(confidence * weight, (1.0 - confidence) * weight),
    )


def drafted(
    initial: float,
    seen: tuple[int, int],
    outside: tuple[int, int],
    memory: int = RELIABILITY_MEMORY,
    paper_update: bool = False,
) -> Record:
    """The record of a fresh draft. What the drafter saw counts at half weight toward its
    reliability (it chose the condition because it looked pure there, so that look flatters
    it) and not at all toward promotion; what its action did outside the condition starts
    its base tally. Both are scaled down to the memory."""
    agreed, matched = seen
    scale = min(0.5, memory / 2 / matched) if matched else 0.0
    prior = (
        initial * sum(PRIOR) + scale * agreed,
        (1.0 - initial) * sum(PRIOR) + scale * (matched - agreed),
    )
    total = sum(outside)
    shrink = min(1.0, memory / total) if total else 0.0
    record = Record(
        confidence=initial, prior=prior, base=(outside[0] * shrink, outside[1] * shrink)
    )
    if paper_update:
        return record
    return replace(record, confidence=_reliability_rounded(record))
