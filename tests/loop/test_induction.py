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
    assert avoid.statement.startswith("Avoid insert while blocked_by is non-empty (")
    assert avoid.expect == "failure"
    assert avoid.actions == ("insert",)


def test_no_draft_when_nothing_separates_the_outcome() -> None:
    assert InductionDrafter().draft(brief(cases(60, rule="coin"))) == []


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


def test_support_threshold() -> None:
    few = cases(4)
    assert InductionDrafter().draft(brief(few, min_support=5)) == []


def test_the_significance_test_holds_at_ten_thousand_experiences() -> None:
    from service.reflection.induction import _tail

    assert _tail(5, 5, 0.5) == 0.03125
    assert _tail(9_000, 10_000, 0.5) < 1e-300  # no overflow on large samples
    assert _tail(0, 10, 0.3) == 1.0
    assert InductionDrafter().draft(brief(cases(10_000))) != []
