"""The served-rule index only narrows the search: the same rules apply with it as without."""

from __future__ import annotations

import random
from typing import Any

from service.models import Rule
from service.operations.context import _applies
from service.operations.served import build, patched


def _rule(n: int, when: dict[str, Any], actions: list[str]) -> Rule:
    return Rule(
        id=f"r{n}",
        space_id=1,
        tier="principle",
        status="active",
        pinned=False,
        type="AVOID",
        statement=f"rule {n}",
        actions=actions,
        when=when,
        expect="failure",
        arms=[],
        confidence=0.9,
        importance=1.0,
        recent=[],
        reinforced_episode=0,
    )


def test_candidates_lose_no_rule_that_applies() -> None:
    rng = random.Random(3)
    whens = [
        {},
        {"key": "slot", "op": "eq", "value": 1},
        {"key": "slot", "op": "eq", "value": 1.0},
        {"key": "flag", "op": "eq", "value": True},
        {"key": "flag", "op": "eq", "value": 1},
        {"all": [{"key": "slot", "op": "eq", "value": 2}, {"key": "c", "op": "exists"}]},
        {"key": "c", "op": "nonempty"},
        {"key": "o.x", "op": "eq", "value": 1},
    ]
    rules = [
        _rule(n, rng.choice(whens), rng.choice([[], ["insert"], ["pick", "insert"]]))
        for n in range(200)
    ]
    snapshot = build(rules)
    for _ in range(300):
        state = {
            k: v
            for k, v in {
                "slot": rng.choice([1, 2, 1.0, "1"]),
                "flag": rng.choice([True, 1, False]),
                "c": rng.choice([[], ["x"]]),
                "o": {"x": 1},
            }.items()
            if rng.random() < 0.8
        }
        action = rng.choice(["insert", "pick", None])
        everything = {r.id for r in snapshot.rules if _applies(r.view, action, state)}
        narrowed = [r.id for r in snapshot.candidates(action, state)]
        assert len(narrowed) == len(set(narrowed))
        assert {
            i for i in narrowed if _applies(snapshot.by_id[i].view, action, state)
        } == everything


def test_a_patched_snapshot_is_the_one_a_build_of_the_same_rows_gives() -> None:
    slot = {"key": "slot", "op": "eq", "value": 1}
    blocked = {"key": "c", "op": "nonempty"}
    rules = [_rule(n, slot if n % 2 else blocked, ["insert"]) for n in range(6)]
    before = build(rules)
    demoted = _rule(1, slot, ["insert"])
    demoted.tier, demoted.status = "hypothesis", "testing"
    retired = _rule(2, blocked, ["insert"])
    retired.status = "retired"
    new = _rule(9, blocked, ["insert"])
    after = patched(before, [demoted, retired, new])
    rows = [demoted if r.id == "r1" else r for r in rules if r.id != "r2"] + [new]
    rebuilt = build(rows)
    assert [r.id for r in after.rules] == [r.id for r in rebuilt.rules]
    assert after.by_id["r1"].tier == "hypothesis"
    for state in ({"action_type": "insert", "slot": 1}, {"action_type": "insert", "c": [1]}):
        ids = [r.id for r in after.candidates("insert", state)]
        assert ids == [r.id for r in rebuilt.candidates("insert", state)]
    assert after.statements is not before.statements  # a rule left: vectors made again
    kept = patched(before, [demoted])
    assert kept.statements is before.statements  # same statements in the same places
    same = build([demoted if r.id == "r1" else r for r in rules])
    assert kept.by_id["r1"].tier == "hypothesis"
    for state in ({"action_type": "insert", "slot": 1}, {"action_type": "insert", "c": [1]}):
        found = [(r.id, r.tier) for r in kept.candidates("insert", state)]
        assert found == [(r.id, r.tier) for r in same.candidates("insert", state)]
