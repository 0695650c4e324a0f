"""Whether a candidate condition tells an action's outcome apart, and how candidates rank.

A condition is drafted only when its outcome is plausibly pure enough for promotion, when the
attempts it leaves out behave clearly otherwise, and when that difference is unlikely by
chance (one-sided binomial tests against the attempts left out). Among the conditions that
pass, fewer conditions come first, then the ones likely right about more attempts.
"""

from __future__ import annotations

from scipy.special import betaincc

from service.reflection.base import Brief
from service.reflection.candidates import Candidate, tail

# How likely a draft's purity must be to reach the one promotion asks for.
PLAUSIBLE = 0.2
# The attempts a condition leaves out must differ from those it matches by this much.
SEPARATION = 0.25
# One-sided binomial tests: how unlikely the matched failures (or successes) are by chance.
ALPHA = 0.05
SPECIFICITY = {
    "empty": 0,
    "nonempty": 0,
    "exists": 0,
    "eq": 1,
    "ne": 2,
    "le": 1,
    "ge": 1,
    "in": 2,
    "contains": 2,
}


def right(candidate: Candidate) -> int:
    """How many of the attempts it matches went the way it predicts."""
    return candidate.failed if candidate.failing else candidate.n - candidate.failed


def shift(candidate: Candidate, base: float) -> float:
    """How unlikely the candidate's outcome is at the action's failure rate ``base``, the
    more unusual side of it (smaller: the condition shifts the outcome more)."""
    n, failed = candidate.n, candidate.failed
    return min(tail(failed, n, base), tail(n - failed, n, 1 - base))


def plausibly_pure(hits: int, n: int, purity: float) -> bool:
    """Whether a condition right ``hits`` times in ``n`` may well be right at least ``purity``
    of the time: a draft only has to be plausible (90% laws seen 4 times in 5 are drafted),
    verification decides; one clearly below it (72 in 100) is not drafted."""
    return n > 0 and float(betaincc(hits + 0.5, n - hits + 0.5, purity)) >= PLAUSIBLE


def accepts(
    candidate: Candidate, total: int, total_failed: int, brief: Brief, alpha: float = ALPHA
) -> bool:
    """Whether ``candidate`` separates the outcome among ``total`` attempts of which
    ``total_failed`` failed."""
    n = candidate.n
    if n < brief.min_support:
        return False
    failing = candidate.failing
    hits = right(candidate)
    if not plausibly_pure(hits, n, brief.min_purity):
        return False
    rest = total - n
    if not candidate.conditions:
        # It fails more often than not, clearly; or it has never once worked (a robot
        # declaring a task done while it is not: tried a few times in a hundred
        # episodes, it would otherwise need five failures before it is drafted).
        return tail(hits, n, 0.5) < alpha or hits == n
    if rest == 0:
        return False  # the condition always holds here: say it without one
    rest_failed = total_failed - candidate.failed
    rest_hits = rest_failed if failing else rest - rest_failed
    if rest_hits / rest > candidate.purity - SEPARATION:
        return False
    # Against the attempts it leaves out (their rate smoothed by half an attempt each way):
    # how unlikely its outcome is if the condition made no difference.
    return tail(hits, n, (rest_hits + 0.5) / (rest + 1)) < alpha


def generality(candidate: Candidate) -> tuple[int, int, int, str]:
    """Fewer conditions first, then more attempts matched, then the looser operators."""
    specificity = sum(SPECIFICITY.get(c["op"], 3) for c in candidate.conditions)
    keys = ",".join(str(c["key"]) for c in candidate.conditions)
    return (len(candidate.conditions), -candidate.n, specificity, keys)


def worth(candidate: Candidate, purity: float) -> tuple[int, float, int, str]:
    """Fewer conditions first; then the more attempts it is likely right about (attempts
    matched times the chance its purity reaches ``purity``), so a threshold that already
    let one counter-example in does not win by a case over one that let none in."""
    n = candidate.n
    hits = right(candidate)
    likely = n * float(betaincc(hits + 0.5, n - hits + 0.5, purity)) if n else 0.0
    order = generality(candidate)
    return (order[0], -round(likely, 9), order[2], order[3])
