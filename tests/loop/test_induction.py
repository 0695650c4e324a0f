"""The induction drafter finds the most general condition that separates outcomes."""

from __future__ import annotations

import random
from typing import Any

from physmem_client.predicates import canonical

from service.reflection.base import Brief, Case
from service.reflection.induction import InductionDrafter


def cases(n: int, seed: int = 0, rule: str = "blocked") -> list[Case]:
    rng = random.Random(seed)
    made = []
    for i in range(n):
        blocked = rng.sample(["green", "red", "blue"], rng.choice([0, 0, 1, 2]))
        state: dict[str, Any] = {
            "action_type": "insert",
            "blocked_by": blocked,
            "colour": rng.choice(["red", "blue"]),
            "deps_pending": rng.random() < 0.3,
            "layer": rng.choice([1, 2, 3]),
        }
        if rule == "blocked":
            success = not blocked
        elif rule == "pair":
            # No single condition is pure: only conjunctions separate the failures.
            success = not (
                (state["colour"] == "red" and state["layer"] == 3)
                or (state["colour"] == "blue" and state["layer"] == 1)
            )
        elif rule == "sequence":
            success = not state["deps_pending"]
        else:
            success = rng.random() < 0.5
        made.append(Case(i, "insert", state, success))
    return made


def brief(population: list[Case], **kw: Any) -> Brief:
    values: dict[str, Any] = {
        "cluster": population,
        "population": population,
        "task": {},
        "existing_statements": [],
        "existing_fingerprints": frozenset(),
        "limit": 2,
        **kw,
    }
    return Brief(**values)


def test_nonempty_beats_one_rule_per_value() -> None:
    drafts = InductionDrafter().draft(brief(cases(60)))
    whens = [d.when for d in drafts]
    assert whens[0] in (
        {"key": "blocked_by", "op": "nonempty"},
        {"key": "blocked_by", "op": "empty"},
    )
    assert all(w.get("op") != "contains" for w in whens)
    avoid = next(d for d in drafts if d.type == "AVOID")
    assert avoid.when == {"key": "blocked_by", "op": "nonempty"}
    assert avoid.statement == "Avoid insert while blocked_by is non-empty."
    assert avoid.evidence.startswith("When drafted, 27 of 27 matching insert attempts had failed")
    assert (avoid.seen, avoid.outside) == ((27, 27), (0, 33))
    assert avoid.expect == "failure"
    assert avoid.actions == ("insert",)


def test_coin_flips_are_rarely_drafted() -> None:
    # Outcomes that nothing decides: a draft is a chance split, which the tests against the
    # rest of the attempts (Bonferroni by feature) let through in few populations of 60.
    drafted = sum(
        bool(InductionDrafter().draft(brief(cases(60, seed, "coin")))) for seed in range(50)
    )
    assert drafted <= 8


def test_a_pair_only_when_no_single_condition_is_pure() -> None:
    drafts = InductionDrafter().draft(brief(cases(120, rule="pair"), limit=6))
    avoid = {canonical(d.when) for d in drafts if d.type == "AVOID"}
    assert avoid == {
        canonical(
            {
                "all": [
                    {"key": "colour", "op": "eq", "value": "red"},
                    {"key": "layer", "op": "ge", "value": 3},
                ]
            }
        ),
        canonical(
            {
                "all": [
                    {"key": "colour", "op": "eq", "value": "blue"},
                    {"key": "layer", "op": "le", "value": 1},
                ]
            }
        ),
    }
    assert all(len(d.when["all"]) == 2 for d in drafts)


def test_pending_dependency_reads_as_sequence() -> None:
    drafts = InductionDrafter().draft(brief(cases(80, rule="sequence")))
    sequence = next(d for d in drafts if d.expect == "failure")
    assert sequence.type == "SEQUENCE"
    assert sequence.when == {"key": "deps_pending", "op": "eq", "value": True}


def test_existing_rules_are_not_drafted_again() -> None:
    first = InductionDrafter().draft(brief(cases(60)))
    again = InductionDrafter().draft(
        brief(cases(60), existing_statements=[d.statement.replace("(", "(only ") for d in first])
    )
    assert again == []


def test_an_action_that_never_worked_is_drafted_after_a_few_attempts() -> None:
    def done(i: int, success: bool) -> Case:
        return Case(i, "done", {"remaining": ["red"]}, success)

    drafts = InductionDrafter().draft(brief([done(i, False) for i in range(3)]))
    assert [(d.type, d.actions, d.expect) for d in drafts] == [("AVOID", ("done",), "failure")]
    assert not drafts[0].when
    # Once it has worked, failing most of the time is not clear enough from four attempts.
    mixed = [done(i, False) for i in range(3)] + [done(3, True)]
    assert InductionDrafter().draft(brief(mixed)) == []


def test_support_threshold() -> None:
    few = cases(4)
    assert InductionDrafter().draft(brief(few, min_support=5)) == []


def test_the_significance_test_holds_at_ten_thousand_experiences() -> None:
    from service.reflection.candidates import tail

    assert tail(5, 5, 0.5) == 0.03125
    assert tail(9_000, 10_000, 0.5) < 1e-300  # no overflow on large samples
    assert tail(0, 10, 0.3) == 1.0
    assert InductionDrafter().draft(brief(cases(10_000))) != []


def _stacking(n: int, seed: int = 0, layer_two: float = 0.1) -> list[Case]:
    """A place fails exactly when the box is heavy and the layer is 3 or more; layer 2 is
    rare, so "heavy and layer >= 2" looks pure enough at first sight."""
    rng = random.Random(seed)
    made = []
    for i in range(n):
        layer = 2 if rng.random() < layer_two else rng.choice([1, 3, 4, 5])
        state = {"weight": rng.choice(["heavy", "light"]), "layer": layer, "tint": rng.random()}
        made.append(Case(i, "place", state, not (state["weight"] == "heavy" and layer >= 3)))
    return made


def test_specific_beats_general_when_general_is_impure() -> None:
    population = _stacking(200)
    drafts = InductionDrafter().draft(brief(population, limit=3))
    avoid = [d for d in drafts if d.expect == "failure"]
    assert len(avoid) == 1
    assert canonical(avoid[0].when) == canonical(
        {
            "all": [
                {"key": "weight", "op": "eq", "value": "heavy"},
                {"key": "layer", "op": "ge", "value": 3},
            ]
        }
    )


def test_one_law_seen_in_several_clusters_becomes_one_rule() -> None:
    population = cases(80)
    drafter = InductionDrafter()
    red = [c for c in population if c.state["colour"] == "red"]
    blue = [c for c in population if c.state["colour"] == "blue"]
    first = drafter.draft(brief(population, cluster=red))
    second = drafter.draft(brief(population, cluster=blue))
    whens = [d.when for d in (*first, *second) if d.expect == "failure"]
    assert whens == [{"key": "blocked_by", "op": "nonempty"}]


def test_a_served_rule_is_not_restated_but_can_be_refined() -> None:
    from service.reflection.base import Known

    population = _stacking(200)
    general = Known(
        ("place",),
        {
            "all": [
                {"key": "weight", "op": "eq", "value": "heavy"},
                {"key": "layer", "op": "ge", "value": 2},
            ]
        },
        "failure",
    )
    refined = InductionDrafter().draft(brief(population, known=[general]))
    assert [d.when["all"][1]["value"] for d in refined if d.expect == "failure"] == [3]
    exact = Known(("place",), refined[0].when, "failure")
    assert [
        d
        for d in InductionDrafter().draft(brief(population, known=[exact]))
        if d.expect == "failure"
    ] == []


def test_a_noisy_law_is_not_split_by_chance() -> None:
    rng = random.Random(5)
    made = []
    for i in range(150):
        blocked = rng.random() < 0.4
        state = {"blocked": blocked, "colour": rng.choice(["red", "blue", "green"])}
        fails = (blocked and rng.random() < 0.9) or (not blocked and rng.random() < 0.05)
        made.append(Case(i, "insert", state, not fails))
    drafts = [d for d in InductionDrafter().draft(brief(made, limit=3)) if d.expect == "failure"]
    assert [d.when for d in drafts] == [{"key": "blocked", "op": "eq", "value": True}]


def test_thresholds_on_readings_sit_between_the_values_seen() -> None:
    rng = random.Random(2)
    made = []
    for i in range(120):
        speed = round(rng.uniform(0, 500), 1)
        made.append(Case(i, "push", {"speed": speed}, speed <= 300))
    (avoid,) = [d for d in InductionDrafter().draft(brief(made)) if d.expect == "failure"]
    assert avoid.when["op"] == "ge"
    seen = sorted(c.state["speed"] for c in made)
    below = max(v for v in seen if v <= 300)
    above = min(v for v in seen if v > 300)
    assert below < avoid.when["value"] <= above
    assert len(str(avoid.when["value"])) <= len(str(above)) + 2


def test_a_refuted_condition_is_searched_within_not_offered_again() -> None:
    """The pending-dependency law looks pure on these attempts, but verification refuted it
    (on attempts the drafter no longer sees): the drafter offers narrower conditions inside
    it instead, and never the refuted one."""
    from service.loop.rules import fingerprint

    population = cases(120, rule="sequence")
    general = [d for d in InductionDrafter().draft(brief(population)) if d.expect == "failure"]
    assert [d.when for d in general] == [{"key": "deps_pending", "op": "eq", "value": True}]
    refuted = frozenset(fingerprint(d.type, d.actions, d.when, d.expect) for d in general)
    narrower = [
        d
        for d in InductionDrafter().draft(brief(population, refuted=refuted))
        if d.expect == "failure"
    ]
    assert narrower
    for draft in narrower:
        parts = draft.when["all"]
        assert {"key": "deps_pending", "op": "eq", "value": True} in parts
        assert len(parts) == 2
        assert fingerprint(draft.type, draft.actions, draft.when, draft.expect) not in refuted


def test_within_a_refuted_condition_the_folded_attempts_count() -> None:
    """Picks fail while dependencies are pending, but only from the table: the lifts out of
    the board that refuted "pick fails while pending" were folded into a principle, so on
    what the drafter sees "pending and from the table" matches just what the refuted rule
    does (and "from the table" matches everything), while "pending and upright" looks like
    the narrower law. Counting the folded lifts, only the table one is narrower and pure."""
    from service.loop.rules import fingerprint

    rng = random.Random(3)

    def pick(i: int, where: str) -> Case:
        state = {"pending": rng.random() < 0.5, "where": where, "upright": rng.random() < 0.6}
        return Case(i, "pick", state, not (state["pending"] and where == "table"))

    # Every lift out of the board is folded: on what the drafter sees, where the brick lies
    # tells nothing.
    seen = [pick(i, "table") for i in range(80)]
    folded = [pick(200 + i, "board") for i in range(60)]
    general = {"key": "pending", "op": "eq", "value": True}
    drafted = [d for d in InductionDrafter().draft(brief(seen)) if d.when == general]
    refuted = frozenset(fingerprint(d.type, d.actions, d.when, d.expect) for d in drafted)
    assert refuted
    table = {"key": "where", "op": "eq", "value": "table"}

    def avoided(**kw: Any) -> list[Any]:
        drafts = InductionDrafter().draft(brief(seen, refuted=refuted, limit=4, **kw))
        return [d.when for d in drafts if d.expect == "failure"]

    # Blind to the folded lifts, the drafter narrows to a condition they would refute.
    blind = avoided()
    assert blind
    assert all(table not in w.get("all", [w]) for w in blind)
    assert any({"key": "upright", "op": "eq", "value": True} in w.get("all", []) for w in blind)
    # Counting them, it drafts the law itself.
    assert avoided(folded=folded) == [{"all": [general, table]}]


def test_a_law_of_three_parts_is_found_within_an_impure_pair() -> None:
    """A lift out of the board works only when nothing is above the brick and it went in
    before its dependencies (taking out one in its right place is undone later); a pick off
    the table works when its dependencies are in. No pair is pure for the lifts."""
    law = [
        {"key": "where", "op": "eq", "value": "board"},
        {"key": "blocked", "op": "eq", "value": False},
        {"key": "pending", "op": "eq", "value": True},
    ]

    def population(seed: int) -> list[Case]:
        rng = random.Random(seed)
        made = []
        for i in range(240):
            board = rng.random() < 0.4
            state = {
                "where": "board" if board else "table",
                "blocked": board and rng.random() < 0.4,
                "pending": rng.random() < 0.5,
                "colour": rng.choice(["red", "blue", "green"]),
            }
            works = (not state["blocked"] and state["pending"]) if board else not state["pending"]
            made.append(Case(i, "pick", state, works))
        return made

    def found(seed: int) -> bool:
        drafts = InductionDrafter().draft(brief(population(seed), limit=6))
        wanted = sorted(map(canonical, law))
        return any(
            sorted(map(canonical, d.when.get("all", []))) == wanted
            for d in drafts
            if d.expect == "success"
        )

    assert sum(found(seed) for seed in range(6)) >= 5


def test_a_threshold_sits_in_the_middle_of_the_gap_not_at_its_round_edge() -> None:
    # A rotation fails above 2.5 kg; the readings seen leave a gap from 1.9 to 3.22. The
    # shortest decimal anywhere in it is 3, which would leave out the cases from 2.5 to 3;
    # the edge goes in the middle half of the gap instead.
    weights = [0.15, 0.91, 1.83, 1.84, 1.88, 1.9, 3.22, 3.73, 4.24, 4.4, 4.6]
    made = [Case(i, "rotate", {"weight": w}, w <= 2.5) for i, w in enumerate(weights)]
    (avoid,) = [d for d in InductionDrafter().draft(brief(made)) if d.expect == "failure"]
    assert avoid.when["op"] == "ge"
    low, high = 1.9, 3.22
    middle, quarter = (low + high) / 2, (high - low) / 4
    assert abs(avoid.when["value"] - middle) <= quarter
    assert avoid.when["value"] == 2.6
