"""Appendix A's confidence update and the promotion, refutation and demotion lines."""

from __future__ import annotations

import pytest

from service.loop.attribution import Record, attribute, updated_confidence
from service.loop.verification import (
    Thresholds,
    Verdict,
    demoted,
    judge_hypothesis,
    judge_principle,
    lower_bound,
)

T = Thresholds(promote_evidence_z=0.0)  # the paper's lines, raw accuracy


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


def test_attribute_counts_and_keeps_the_window() -> None:
    record = Record(confidence=0.5)
    record = attribute(record, [(1, True), (2, True), (3, False), (4, True)], window=3)
    assert record.confidence == pytest.approx(0.575)  # r_a = 0.75
    assert (record.support, record.contradict) == (3, 1)
    assert record.recent == (True, False, True)
    assert record.evidence == (1, 2, 4)
    assert attribute(record, [], window=3) is record


def test_three_clean_rounds_promote_a_fresh_hypothesis() -> None:
    record = Record(confidence=0.5)
    verdicts = []
    for round_ in range(3):
        record = attribute(record, [(round_, True)], window=5)
        verdicts.append(judge_hypothesis(record, T))
    assert verdicts == [Verdict.KEEP, Verdict.KEEP, Verdict.PROMOTE]
    assert record.confidence == pytest.approx(0.8)


def test_the_evidence_bound_wants_more_than_a_lucky_streak() -> None:
    strict = Thresholds()
    assert lower_bound(3, 3, 1.64) < 0.85
    assert judge_hypothesis(Record(confidence=0.9, support=3), strict) is Verdict.KEEP
    assert judge_hypothesis(Record(confidence=0.9, support=16), strict) is Verdict.PROMOTE
    assert judge_hypothesis(Record(confidence=0.9, support=15), strict) is Verdict.KEEP
    # A rule right 70% of the time never clears it, however long it is watched.
    assert (
        judge_hypothesis(Record(confidence=0.9, support=700, contradict=300), strict)
        is Verdict.KEEP
    )
    assert lower_bound(5, 10, 0.0) == 0.5


def test_accuracy_gates_promotion() -> None:
    record = Record(confidence=0.9, support=8, contradict=2)  # accuracy 0.8 < 0.85
    assert judge_hypothesis(record, T) is Verdict.KEEP


def test_refutation_needs_low_confidence_and_two_contradictions() -> None:
    assert judge_hypothesis(Record(confidence=0.3, contradict=2), T) is Verdict.REFUTE
    assert judge_hypothesis(Record(confidence=0.3, contradict=1), T) is Verdict.KEEP
    assert judge_hypothesis(Record(confidence=0.31, contradict=5), T) is Verdict.KEEP


def test_a_stale_principle_is_demoted_by_its_recent_window() -> None:
    confident = Record(confidence=1.0, support=40, contradict=0)
    record = confident
    rounds = 0
    while judge_principle(record, T) is Verdict.KEEP:
        record = attribute(record, [(rounds, False)], window=T.demote_window)
        rounds += 1
    assert rounds == 3  # three contradictions in the last five matches
    # The paper's update alone would need seven rounds to reach the refutation line.
    slow, paper_rounds = confident, 0
    while slow.confidence > T.refute_confidence:
        slow = attribute(slow, [(paper_rounds, False)], window=1000)
        paper_rounds += 1
    assert paper_rounds == 7


def test_demoted_rule_restarts_below_the_promotion_line() -> None:
    record = Record(confidence=0.9, support=40, contradict=3, recent=(True, False, False, False))
    after = demoted(record, T, initial_confidence=0.5)
    assert after.confidence == 0.5
    assert (after.support, after.contradict, after.recent) == (40, 3, record.recent)
    assert judge_hypothesis(after, T) is Verdict.KEEP
