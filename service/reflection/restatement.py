"""How a candidate condition stands to the rules already chosen or served for its action.

The induction drafter drafts a condition only when it says something new: it neither restates
a known rule (predicts the same outcome on a subset of its cases, and the cases it leaves out
are no worse than the rest) nor over-widens one (extends it to cases where its prediction holds
significantly less often, or where nothing has shown it to hold yet). Cases are bit masks over
the action's population; ``failures`` is the mask of the failed ones.
"""

from __future__ import annotations

from service.reflection.candidates import Candidate, tail

# A rule widened beyond one already chosen must be right in this many of the cases it adds.
WIDENING_SUPPORT = 2
# One-sided binomial tests: how unlikely the counter-examples are by chance.
ALPHA = 0.05


class Known:
    """A condition already chosen or served: the cases it matches, whether it predicts
    failure, and how often it is wrong there (``slip``, smoothed by half a case each way, so
    a rule right 3 times in 3 is not taken to be never wrong)."""

    __slots__ = ("failing", "matched", "slip")

    def __init__(self, matched: int, failing: bool, n: int, wrong: int) -> None:
        self.matched, self.failing = matched, failing
        self.slip = (wrong + 0.5) / (n + 1)


def as_known(candidate: Candidate) -> Known:
    n = candidate.n
    right = candidate.failed if candidate.failing else n - candidate.failed
    return Known(candidate.matched, candidate.failing, n, n - right)


def within(narrow: Candidate, wide: Candidate) -> bool:
    """Whether ``narrow`` predicts what ``wide`` does on a subset of its cases."""
    return narrow.failing == wide.failing and narrow.matched & wide.matched == narrow.matched


def _against(candidate: Candidate, cases: int, failures: int) -> tuple[int, int]:
    """(cases, counter-examples to the candidate's prediction among them)."""
    n = cases.bit_count()
    failed = (cases & failures).bit_count()
    return n, n - failed if candidate.failing else failed


def restates(candidate: Candidate, other: Known, failures: int) -> bool:
    """Whether ``candidate`` says nothing ``other`` does not."""
    if candidate.failing != other.failing:
        return False
    if candidate.matched & other.matched != candidate.matched:
        return False
    n, against = _against(candidate, other.matched & ~candidate.matched, failures)
    if n == 0:
        return True
    # Under "the narrow rule adds nothing" the left-out cases hold the other rule's
    # counter-examples at its own rate; far more of them there makes it a refinement.
    return against == 0 or tail(against, n, other.slip) >= ALPHA


def overreaches(candidate: Candidate, other: Known, failures: int) -> bool:
    """Whether ``candidate`` is an over-general restatement of ``other``."""
    if candidate.failing != other.failing:
        return False
    if candidate.matched & other.matched != other.matched or candidate.matched == other.matched:
        return False
    n, against = _against(candidate, candidate.matched & ~other.matched, failures)
    if n - against < WIDENING_SUPPORT:
        return True  # nothing yet shows the widening holds: it adds only a guess
    return against > 0 and tail(against, n, other.slip) < ALPHA
