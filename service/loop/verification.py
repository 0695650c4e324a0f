"""Promotion, refutation and demotion: what a rule's record means for its tier.

The test (``Thresholds.test == "bayes"``, the default) asks two things of a hypothesis before
it becomes a principle, both on evidence gathered after it was drafted:

- **Its condition changes the outcome.** A Bayes factor compares "where the rule speaks, its
  prediction comes true with some reliability q of at least ``promote_accuracy``" (q uniform
  on [promote_accuracy, 1]) against "the condition does not matter: the outcome is as often
  the predicted one as it is for the same action elsewhere" (that base rate with the
  uncertainty of its own tally). The factor must reach ``promote_bayes_factor``.
- **It is reliable.** Its confidence, the posterior mean of q, must clear
  ``promote_accuracy`` (and the paper's ``promote_confidence``), with at least
  ``promote_support`` supporting observations and no failing recent window.

How fast that is depends on how much the condition changes the outcome, as it should. With the
default factor of 50 and a base tally of 50 observations, three clean observations suffice
where the action otherwise fails 5% of the time (factor about 1,900: a paper cup with hot
liquid), four where it fails 30% (68; three give 25), and seven where it fails half the time
(54; six give 32). The old gate asked for a Wilson lower bound at z = 1.64 above 0.85, which
needs about 16 clean observations whatever the base rate. Under "the condition does not
matter" the factor is a martingale, so it ever reaches 50 with probability at most 1/50
(Ville's inequality); the reliability gate and the support count cut that further, and the
synthetic learning suite (bench/learning_suite.py) measures the false-promotion rate that
results (a factor of 20 promoted about half again as many false principles there, and no law
sooner).

Refutation is the mirror: a hypothesis with at least ``refute_contradictions`` contradictions
is refuted when its confidence falls to ``refute_confidence``, when the posterior probability
that q reaches ``promote_accuracy`` falls under ``refute_belief`` (a rule right 60% of the time
is refuted after about ten observations), or when the factor favours "does not matter" by
``promote_bayes_factor``. A principle is demoted on the same lines, as soon as
``demote_contradictions`` of its last ``demote_window`` observations contradict it, or once it
is probably below the bar (the chance that it reaches ``promote_accuracy`` under
``demote_belief``): promotion needs a good run, keeping the place needs a good record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Literal

from scipy.special import betaincc, betaln

from service.loop.attribution import PRIOR, Record

# Observations made here before a principle's record (rather than its run) can demote it.
RECORD_EVIDENCE = 10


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
    test: Literal["bayes", "wilson"] = "bayes"
    promote_bayes_factor: float = 50.0
    refute_belief: float = 0.05
    # A principle must stay likely reliable: it is demoted once the chance that it reaches
    # promote_accuracy falls under this (a rule right 80% of the time, watched for 50
    # observations, reads 0.17).
    demote_belief: float = 0.25
    # The old gate: the accuracy's Wilson lower bound at this many standard errors must clear
    # promote_accuracy (0: the raw accuracy, as the paper compares it).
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


def log_bayes_factor(record: Record, accuracy: float, vouched: bool = False) -> float:
    """log of P(evidence | reliable) / P(evidence | the condition does not matter), on the
    matching cases no other principle explains (``Record.alone``) against the base rate.

    Only what was observed after the rule was drafted counts, unless ``vouched``: then what
    its prior holds beyond a fresh rule's (an operator's or an import's word, the drafter's
    own look) counts too. Promotion asks for fresh evidence; refutation weighs everything.

    Reliable: q ~ Uniform[accuracy, 1]. Does not matter: q is the base rate outside the
    condition, Beta(base + 1/2) from the rule's own tally of it. A rule that has never seen
    its action outside its condition has no base to differ from; it is then compared with
    "q below accuracy" (Uniform[0, accuracy]) instead, which only long clean runs overcome.
    """
    s, c = record.alone
    if vouched:
        s += max(0.0, record.prior[0] - PRIOR[0])
        c += max(0.0, record.prior[1] - PRIOR[1])
    accuracy = min(max(accuracy, 1e-6), 1 - 1e-6)
    reliable = _log_uniform_tail(s, c, accuracy, upper=True)
    base_hits, base_misses = record.base
    if base_hits + base_misses < 1.0:
        return reliable - _log_uniform_tail(s, c, accuracy, upper=False)
    a, b = base_hits + 0.5, base_misses + 0.5
    indifferent = float(betaln(a + s, b + c) - betaln(a, b))
    return reliable - indifferent


def _log_uniform_tail(s: float, c: float, edge: float, upper: bool) -> float:
    """log of the mean of q^s (1-q)^c over q uniform on [edge, 1] (upper) or [0, edge]."""
    whole = float(betaln(s + 1, c + 1))
    above = float(betaincc(s + 1, c + 1, edge))
    share = above if upper else 1.0 - above
    width = 1.0 - edge if upper else edge
    return whole + math.log(max(share, 1e-300)) - math.log(width)


def belief_reliable(record: Record, accuracy: float) -> float:
    """Posterior probability that the rule's reliability reaches ``accuracy``."""
    agreed = record.prior[0] + record.hits
    missed = record.prior[1] + record.misses
    return float(betaincc(agreed, missed, accuracy))


def _promotable(record: Record, t: Thresholds) -> bool:
    if record.support < t.promote_support:
        return False
    if record.contradictions_in(t.demote_window) >= t.demote_contradictions:
        return False
    if t.test == "wilson":
        total = record.support + record.contradict
        return (
            record.confidence >= t.promote_confidence
            and lower_bound(record.support, total, t.promote_evidence_z) >= t.promote_accuracy
        )
    if record.confidence < max(t.promote_confidence, t.promote_accuracy):
        return False
    return log_bayes_factor(record, t.promote_accuracy) >= math.log(t.promote_bayes_factor)


def _refuted(record: Record, t: Thresholds) -> bool:
    if record.contradict < t.refute_contradictions:
        return False
    if record.confidence <= t.refute_confidence:
        return True
    if t.test == "wilson":
        return False
    if belief_reliable(record, t.promote_accuracy) < t.refute_belief:
        return True
    vouched = log_bayes_factor(record, t.promote_accuracy, vouched=True)
    return vouched <= -math.log(t.promote_bayes_factor)


def judge_hypothesis(record: Record, t: Thresholds) -> Verdict:
    if _promotable(record, t):
        return Verdict.PROMOTE
    if _refuted(record, t):
        return Verdict.REFUTE
    return Verdict.KEEP


def judge_principle(record: Record, t: Thresholds) -> Verdict:
    """A principle falls back to working memory when it reaches the refutation line, or as
    soon as enough of its last matching experiences contradict it (stale knowledge)."""
    if _refuted(record, t):
        return Verdict.DEMOTE
    if record.contradictions_in(t.demote_window) >= t.demote_contradictions:
        return Verdict.DEMOTE
    if (
        t.test == "bayes"
        and record.hits + record.misses >= RECORD_EVIDENCE
        and belief_reliable(record, t.promote_accuracy) < t.demote_belief
    ):
        return Verdict.DEMOTE
    return Verdict.KEEP


def demoted(record: Record, t: Thresholds, initial_confidence: float) -> Record:
    """A demoted rule goes back to working memory with its counts. Under the old gate its
    confidence restarts below the promotion line.

    Under the default a demotion says the world may have changed under the rule, so what it
    did before weighs as one short run: its reliability keeps its level but rests on at most
    ``RECORD_EVIDENCE`` observations, and what comes after moves it quickly (a rule right 40
    times in 42 and then wrong three times reads about 0.83, then about 0.71 after six more
    observations of which half agree). The test that its condition matters starts afresh, so
    it is promoted again only on evidence gathered after the demotion. Without that, a rule
    still right in part (after the brick task's drift, nails still fail lying) came back on a
    short run of the cases it still gets right, on the strength of its record before."""
    if t.test != "wilson":
        # What an operator or an import vouched for (the prior beyond a fresh rule's) weighs
        # as evidence here too.
        vouched = (max(0.0, record.prior[0] - PRIOR[0]), max(0.0, record.prior[1] - PRIOR[1]))
        weight = record.hits + record.misses + sum(vouched)
        if weight <= RECORD_EVIDENCE:
            return replace(record, alone=(0.0, 0.0))
        scale = RECORD_EVIDENCE / weight
        short = replace(
            record,
            hits=record.hits * scale,
            misses=record.misses * scale,
            prior=(PRIOR[0] + vouched[0] * scale, PRIOR[1] + vouched[1] * scale),
            alone=(0.0, 0.0),
        )
        return replace(short, confidence=round(short.reliability, 6))
    ceiling = min(initial_confidence, t.promote_confidence - 0.1)
    return replace(record, confidence=min(record.confidence, ceiling))
