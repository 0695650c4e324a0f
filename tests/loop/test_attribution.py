"""Attribution's tallies, confidence as measured reliability, and the lines that promote,
refute and demote (with the paper's piecewise update kept for the old gate)."""

from __future__ import annotations

import math
import random

import pytest

from service.loop.attribution import (
    Record,
    Rejudged,
    Round,
    attribute,
    drafted,
    rejudged,
    seeded,
    updated_confidence,
)
from service.loop.verification import (
    Thresholds,
    Verdict,
    belief_reliable,
    demoted,
    judge_hypothesis,
    judge_principle,
    log_bayes_factor,
    lower_bound,
)

PAPER = Thresholds(test="wilson", promote_evidence_z=0.0)  # the paper's lines, raw accuracy
T = Thresholds()


def _clean(n: int, base_rate: float, observations: int = 50) -> Record:
    """n clean held-out observations of an AVOID rule whose action otherwise fails at
    ``base_rate``."""
    base = (observations * base_rate, observations * (1 - base_rate))
    record = Record(confidence=0.5, base=base)
    return attribute(record, Round([(i, True) for i in range(n)]), window=5)


@pytest.mark.parametrize(
    ("confidence", "r_a", "expected"),
    [
        (0.5, 1.0, 0.6),  # clear agreement: +0.1 * r_a
        (0.5, 0.7, 0.57),  # the edge of agreement
        (0.95, 1.0, 1.0),  # capped at 1
        (0.5, 0.0, 0.4),  # clear disagreement: -0.1 * (1 - r_a)
        (0.5, 0.3, 0.43),  # the edge of disagreement
        (0.05, 0.0, 0.0),  # floored at 0
        (0.5, 0.6, 0.52),  # mixed, leaning right: +0.02
        (0.5, 0.4, 0.48),  # mixed, leaning wrong: -0.02
        (0.5, 0.5, 0.5),  # undecided
    ],
)
def test_piecewise_update(confidence: float, r_a: float, expected: float) -> None:
    assert updated_confidence(confidence, r_a) == pytest.approx(expected)


def test_attribute_counts_keeps_the_window_and_measures_reliability() -> None:
    record = attribute(
        Record(confidence=0.5),
        Round([(1, True), (2, True), (3, False), (4, True)], outside=(1, 9)),
        window=3,
    )
    assert (record.support, record.contradict) == (3, 1)
    assert record.recent == (True, False, True)
    assert record.evidence == (1, 2, 4)
    # Three of four, discounted a little, on a prior worth one observation at one half.
    assert record.confidence == pytest.approx(record.reliability, abs=1e-6)
    assert 0.65 < record.confidence < 0.71
    assert record.base == (1, 9)
    assert attribute(record, Round(), window=3) is record


def test_a_rule_right_sixty_percent_of_the_time_reads_about_sixty() -> None:
    rng = random.Random(3)
    record = Record(confidence=0.5)
    for n in range(400):
        record = attribute(record, Round([(n, rng.random() < 0.6)]), window=5)
    assert record.confidence == pytest.approx(0.6, abs=0.1)
    assert judge_hypothesis(record, T) is Verdict.REFUTE
    # The old gate's update nudges a rule up by rounds that are mostly right: it reads high.
    paper = Record(confidence=0.5)
    for n in range(40):
        verdicts = [(10 * n + i, i < 6) for i in range(10)]
        paper = attribute(paper, Round(verdicts), 5, paper_update=True)
    assert paper.confidence > 0.9


def test_old_evidence_weighs_less() -> None:
    record = Record(confidence=0.5)
    for n in range(200):
        record = attribute(record, Round([(n, True)]), window=5, memory=50)
    for n in range(200, 215):
        record = attribute(record, Round([(n, False)]), window=5, memory=50)
    # 200 right then 15 wrong: counted evenly it would still read 0.93.
    assert record.confidence < 0.8
    assert record.hits + record.misses < 51


@pytest.mark.parametrize(
    ("base_rate", "clean_needed"),
    [(0.05, 3), (0.3, 4), (0.5, 7)],
)
def test_promotion_is_as_fast_as_the_contrast_allows(base_rate: float, clean_needed: int) -> None:
    assert judge_hypothesis(_clean(clean_needed - 1, base_rate), T) is Verdict.KEEP
    assert judge_hypothesis(_clean(clean_needed, base_rate), T) is Verdict.PROMOTE


def test_the_figures_the_docstring_gives() -> None:
    assert math.exp(log_bayes_factor(_clean(3, 0.05), 0.85)) == pytest.approx(1900, rel=0.03)
    assert math.exp(log_bayes_factor(_clean(3, 0.3), 0.85)) == pytest.approx(25, rel=0.03)
    assert math.exp(log_bayes_factor(_clean(5, 0.5), 0.85)) == pytest.approx(18.5, rel=0.03)
    assert math.exp(log_bayes_factor(_clean(6, 0.5), 0.85)) == pytest.approx(32, rel=0.03)
    ten = Record(confidence=0.6, hits=6, misses=4, alone=(6, 4))
    assert belief_reliable(ten, 0.85) < 0.05


def test_a_condition_that_changes_nothing_is_never_promoted() -> None:
    # PREFER on an action that works 95% of the time anyway: nothing to learn.
    record = _clean(40, base_rate=0.95, observations=200)
    assert record.confidence > 0.95
    assert judge_hypothesis(record, T) is Verdict.KEEP


def test_the_old_gate_wants_sixteen_clean_observations() -> None:
    old = Thresholds(test="wilson")
    assert lower_bound(3, 3, 1.64) < 0.85
    assert judge_hypothesis(Record(confidence=0.9, support=15), old) is Verdict.KEEP
    assert judge_hypothesis(Record(confidence=0.9, support=16), old) is Verdict.PROMOTE
    assert (
        judge_hypothesis(Record(confidence=0.9, support=700, contradict=300), old) is Verdict.KEEP
    )
    assert lower_bound(5, 10, 0.0) == 0.5


def test_three_clean_rounds_promote_under_the_papers_lines() -> None:
    record = Record(confidence=0.5)
    verdicts = []
    for round_ in range(3):
        record = attribute(record, Round([(round_, True)]), 5, paper_update=True)
        verdicts.append(judge_hypothesis(record, PAPER))
    assert verdicts == [Verdict.KEEP, Verdict.KEEP, Verdict.PROMOTE]
    assert record.confidence == pytest.approx(0.8)


def test_refutation_needs_contradictions() -> None:
    assert judge_hypothesis(Record(confidence=0.3, contradict=2), PAPER) is Verdict.REFUTE
    assert judge_hypothesis(Record(confidence=0.3, contradict=1), PAPER) is Verdict.KEEP
    assert judge_hypothesis(Record(confidence=0.31, contradict=5), PAPER) is Verdict.KEEP
    wrong = Record(confidence=0.25, contradict=3, hits=0, misses=3)
    assert judge_hypothesis(wrong, T) is Verdict.REFUTE
    assert judge_hypothesis(Record(confidence=0.25, contradict=1, misses=1), T) is Verdict.KEEP


def test_no_better_than_the_base_rate_is_refuted() -> None:
    # Half right, where the action fails half the time anyway.
    record = Record(confidence=0.5, base=(25, 25))
    for n in range(40):
        record = attribute(record, Round([(n, n % 2 == 0)]), window=5)
    assert judge_hypothesis(record, T) is Verdict.REFUTE


def test_a_stale_principle_is_demoted_by_its_recent_window() -> None:
    confident = _clean(40, 0.1)
    assert judge_principle(confident, T) is Verdict.KEEP
    record, rounds = confident, 0
    while judge_principle(record, T) is Verdict.KEEP:
        record = attribute(record, Round([(100 + rounds, False)]), window=T.demote_window)
        rounds += 1
    assert rounds == 3  # three contradictions in the last five matches
    # The paper's update alone would need seven rounds to reach the refutation line.
    slow, paper_rounds = Record(confidence=1.0, support=40), 0
    while slow.confidence > PAPER.refute_confidence:
        slow = attribute(slow, Round([(paper_rounds, False)]), 1000, paper_update=True)
        paper_rounds += 1
    assert paper_rounds == 7


def test_demotion_keeps_the_counts_and_bars_promotion_until_it_recovers() -> None:
    record = Record(confidence=0.9, support=40, contradict=3, recent=(True, False, False, False))
    assert demoted(record, T, initial_confidence=0.5) == record  # no evidence to shorten yet
    assert judge_hypothesis(record, T) is Verdict.KEEP
    after = demoted(record, PAPER, initial_confidence=0.5)
    assert after.confidence == 0.5
    assert (after.support, after.contradict, after.recent) == (40, 3, record.recent)


def test_demotion_shortens_the_record_so_promotion_rests_on_what_comes_after() -> None:
    record = Record(confidence=0.5, base=(20.0, 20.0))
    record = attribute(record, Round([(n, n not in (5, 20)) for n in range(42)]), window=5)
    record = attribute(record, Round([(100 + n, False) for n in range(3)]), window=5)
    assert judge_principle(record, T) is Verdict.DEMOTE
    back = demoted(record, T, initial_confidence=0.5)
    assert (back.support, back.contradict, back.recent) == (
        record.support,
        record.contradict,
        record.recent,
    )
    assert back.hits + back.misses == pytest.approx(10.0)  # RECORD_EVIDENCE
    assert back.confidence == pytest.approx(record.reliability, abs=0.03)
    assert back.alone == (0.0, 0.0)
    # Half right after the change (nails still fail lying, bricks now go in): it reads low
    # soon, and three agreeing cases in a row do not bring it back.
    mixed = attribute(back, Round([(200 + n, n % 2 == 0) for n in range(6)]), window=5)
    assert mixed.confidence < 0.75
    run = attribute(mixed, Round([(300 + n, True) for n in range(3)]), window=5)
    assert judge_hypothesis(run, T) is Verdict.KEEP
    # Before the change, the same record and run was promoted at once.
    again = attribute(record, Round([(300 + n, True) for n in range(5)]), window=5)
    assert judge_hypothesis(again, T) is Verdict.PROMOTE


def test_a_consequence_takes_back_a_verdict() -> None:
    record = attribute(
        Record(confidence=0.5), Round([(1, True), (2, True), (3, True)], (0, 4)), window=5
    )
    # Experience 2 turned out to fail later; 7, outside the condition, did too.
    back = rejudged(record, [Rejudged(2, True, True, False), Rejudged(7, False, False, True)])
    assert (back.support, back.contradict) == (2, 1)
    assert back.evidence == (1, 3)
    assert back.recent == (True, True, False)
    assert back.base == (1, 3)
    assert back.confidence < record.confidence
    assert rejudged(record, []) is record


def test_seeded_and_drafted_records() -> None:
    vouched = seeded(0.9, observations=20)
    assert vouched.reliability == pytest.approx(0.9)
    assert sum(vouched.prior) == pytest.approx(21)
    assert (vouched.hits, vouched.misses) == (0, 0)  # nothing seen here yet
    draft = drafted(0.5, seen=(4, 4), outside=(2, 98))
    assert draft.prior == pytest.approx((2.5, 0.5))
    assert draft.confidence == pytest.approx(2.5 / 3, abs=1e-6)
    assert sum(draft.base) == pytest.approx(50)  # scaled to the memory
    assert judge_hypothesis(draft, T) is Verdict.KEEP  # the draft's own look never promotes it


def test_a_principle_that_is_probably_below_the_bar_is_demoted() -> None:
    rng = random.Random(8)
    record = _clean(5, 0.1)
    assert judge_principle(record, T) is Verdict.KEEP
    for n in range(60):
        record = attribute(record, Round([(10 + n, rng.random() < 0.78)]), window=5)
        if judge_principle(record, T) is Verdict.DEMOTE:
            break
    assert judge_principle(record, T) is Verdict.DEMOTE
    assert record.confidence < 0.85
    # A principle someone vouched for is not demoted on its word alone.
    assert judge_principle(seeded(0.8, observations=20), T) is Verdict.KEEP
