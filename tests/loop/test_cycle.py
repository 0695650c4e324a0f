"""One cycle over plain data: which rules move, what gets folded, which clusters are drafted."""

from __future__ import annotations

from typing import Any

from service.embedding.hashing import embed_states
from service.loop.attribution import Record
from service.loop.cycle import CycleSettings, Held, Stored, draft, judge
from service.loop.rules import RuleView, matcher_for
from service.loop.verification import Verdict
from service.reflection.base import Brief, Case, Draft, DraftFailed
from service.reflection.induction import InductionDrafter

BLOCKED = {"key": "blocked", "op": "eq", "value": True}


def held(
    tier: str = "hypothesis",
    confidence: float = 0.5,
    through: int = 0,
    pinned: bool = False,
    created: int = 0,
    **record: Any,
) -> Held:
    view = RuleView(
        id="r",
        tier=tier,
        type="AVOID",
        actions=frozenset({"insert"}),
        when=matcher_for(BLOCKED),
        expect="failure",
        confidence=confidence,
    )
    return Held(view, Record(confidence=confidence, **record), through, pinned, created)


def stored(
    eid: int, success: bool, blocked: bool = True, surprise: bool = True, action: str = "insert"
) -> Stored:
    return Stored(Case(eid, action, {"blocked": blocked, "action_type": action}, success), surprise)


def test_only_experiences_after_the_draft_count() -> None:
    (judged,) = judge(
        [held(through=2)],
        [stored(1, True), stored(2, True), stored(3, False)],
        episode=1,
        settings=CycleSettings(),
    )
    assert (judged.record.support, judged.record.contradict) == (1, 0)
    assert judged.attributed_through == 3


def test_promotion_folds_the_supporting_experiences() -> None:
    rule = held(
        confidence=0.8, support=2, hits=2.0, alone=(2.0, 0.0), base=(2.0, 48.0), evidence=(1, 2)
    )
    (judged,) = judge(
        [rule], [stored(3, False), stored(4, False, blocked=False)], 1, CycleSettings()
    )
    assert judged.verdict is Verdict.PROMOTE
    assert judged.fold == (1, 2, 3)  # what supported it before and in this round
    # Experience 4 (not blocked, failed) is its action failing outside its condition.
    assert judged.record.base[0] > rule.record.base[0]
    (unfolded,) = judge([rule], [stored(3, False)], 1, CycleSettings(folding=False))
    assert unfolded.verdict is Verdict.PROMOTE
    assert unfolded.fold == ()


def test_principles_fold_what_they_explain_and_demote_when_stale() -> None:
    principle = held(tier="principle", confidence=0.97, support=20, hits=20.0)
    (kept,) = judge([principle], [stored(1, False), stored(2, False)], 1, CycleSettings())
    assert kept.verdict is Verdict.KEEP
    assert kept.fold == (1, 2)
    assert kept.tried_episode == 0
    stale = [stored(i, True) for i in range(1, 4)]
    (dropped,) = judge([principle], stale, 1, CycleSettings())
    assert dropped.verdict is Verdict.DEMOTE
    assert dropped.record.confidence < principle.record.confidence
    (pinned,) = judge(
        [held(tier="principle", confidence=1.0, pinned=True)], stale, 1, CycleSettings()
    )
    assert pinned.verdict is Verdict.KEEP
    (unverified,) = judge([principle], stale, 1, CycleSettings(verification=False))
    assert unverified.verdict is Verdict.KEEP


def test_a_late_consequence_rejudges_what_was_judged() -> None:
    rule = held(tier="principle", confidence=0.9, through=10, support=8, hits=8.0)
    rule = Held(rule.view, rule.record, 10, False, 0, attributed_from=2)
    # 5 was judged as a blocked insert that worked (against the rule); it then turned out
    # to fail, so it supports the rule after all. 1 was never judged by this rule.
    flipped = Stored(Case(5, "insert", {"blocked": True}, False), False, rejudge=True)
    before = Stored(Case(1, "insert", {"blocked": True}, False), False, rejudge=True)
    record = Record(confidence=0.8, support=8, contradict=1, hits=7.0, misses=1.0)
    rule = Held(rule.view, record, 10, False, 0, attributed_from=2)
    (judged,) = judge([rule], [before, flipped], 1, CycleSettings())
    assert (judged.record.support, judged.record.contradict) == (9, 0)
    assert 5 in judged.record.evidence
    assert 1 not in judged.record.evidence


def test_undecided_hypotheses_expire() -> None:
    (expired,) = judge([held(created=0)], [], episode=101, settings=CycleSettings())
    assert expired.verdict is Verdict.REFUTE
    assert judge([held(created=0)], [], episode=100, settings=CycleSettings()) == []


def _experiences() -> list[Stored]:
    return [stored(i, False, surprise=i > 10) for i in range(1, 13)] + [
        stored(i, True, blocked=False, surprise=False) for i in range(13, 25)
    ]


def _draft(settings: CycleSettings, fresh_after: int) -> tuple[int, int, list[Draft]]:
    calls: list[Brief] = []

    def make(brief: Brief) -> list[Draft]:
        calls.append(brief)
        return InductionDrafter().draft(brief)

    made = draft(
        _experiences(),
        fresh_after,
        lambda cases: embed_states([c.state for c in cases]),
        make,
        {},
        [],
        frozenset(),
        settings,
        set(),
    )
    return made.clusters, made.used, made.drafts


def test_a_failed_cluster_keeps_its_news_for_the_next_cycle() -> None:
    def refuse(brief: Brief) -> list[Draft]:
        raise DraftFailed("not_json")

    made = draft(
        _experiences(),
        8,
        lambda cases: embed_states([c.state for c in cases]),
        refuse,
        {},
        [],
        frozenset(),
        CycleSettings(),
        set(),
    )
    assert made.used == 1
    assert made.drafts == []
    assert made.failures == ["not_json"]
    # Surprises 11 and 12 are the cluster's news; the next cycle must still see them.
    assert made.retry_after == 10


def test_only_clusters_with_new_surprises_are_drafted() -> None:
    clusters, used, drafts = _draft(CycleSettings(), fresh_after=10)
    assert clusters == 2
    assert used == 1  # the blocked cluster holds the new surprises; the free one holds none
    assert [d.when for d in drafts] == [BLOCKED]
    assert _draft(CycleSettings(), fresh_after=12)[1] == 0
    assert _draft(CycleSettings(resonance=False), fresh_after=12)[1] == 2


def test_without_episodic_memory_nothing_is_drafted() -> None:
    assert _draft(CycleSettings(episodic=False), fresh_after=0) == (0, 0, [])


def test_the_index_changes_nothing_but_speed() -> None:
    import random

    from service.loop.rules import Observed, required_equalities
    from service.loop.rules import consistent as brute

    rng = random.Random(4)
    whens = [
        {},
        {"key": "slot", "op": "eq", "value": 3},
        {"key": "flag", "op": "eq", "value": 1},
        {"key": "flag", "op": "eq", "value": True},
        {"all": [{"key": "slot", "op": "eq", "value": 2}, {"key": "c", "op": "nonempty"}]},
        {"any": [{"key": "slot", "op": "eq", "value": 1}]},
    ]
    rules = [
        Held(
            RuleView(
                id=str(n),
                tier="hypothesis",
                type="AVOID",
                actions=frozenset({"insert"}) if n % 2 else frozenset(),
                when=matcher_for(w),
                expect="failure",
                confidence=0.5,
                requires=required_equalities(w),
            ),
            Record(confidence=0.5),
            0,
            False,
            0,
        )
        for n, w in enumerate(whens)
    ]
    experiences = [
        Stored(
            Case(
                i,
                rng.choice(["insert", "pick"]),
                {
                    "slot": rng.choice([1, 2, 3, 3.0]),
                    "flag": rng.choice([1, True]),
                    "c": rng.choice([[], ["x"]]),
                },
                rng.random() < 0.5,
            ),
            True,
        )
        for i in range(1, 300)
    ]
    judged = {j.id: j.record for j in judge(rules, experiences, 1, CycleSettings())}
    for rule in rules:
        verdicts = [
            brute(rule.view, Observed(s.case.action_type, s.case.state, s.case.success))
            for s in experiences
        ]
        support = sum(1 for v in verdicts if v is True)
        contradict = sum(1 for v in verdicts if v is False)
        assert (judged[rule.view.id].support, judged[rule.view.id].contradict) == (
            support,
            contradict,
        ), rule.view.id
