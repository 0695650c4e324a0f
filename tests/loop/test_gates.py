"""Gates: every rule that matches a state is among those the index lets through, and rules
that cannot match are left out."""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

from physmem_client.predicates import compile_predicate

from service.loop.gates import GateIndex, StateIndex, gates_of

VECTORS = json.loads((Path(__file__).parents[1] / "data" / "predicates.json").read_text())

KEYS = ["a", "b", "c", "items", "label", "obj.size"]
OPS = [
    "eq",
    "ne",
    "in",
    "not_in",
    "lt",
    "le",
    "gt",
    "ge",
    "contains",
    "empty",
    "nonempty",
    "exists",
]
SCALARS: list[Any] = [0, 1, 1.0, 2, 2.5, -1, True, False, None, "x", "y", "", "xy"]


def _value(rng: random.Random) -> Any:
    roll = rng.random()
    if roll < 0.25:
        return [rng.choice(SCALARS) for _ in range(rng.randrange(3))]
    if roll < 0.3:
        return {"size": rng.choice(SCALARS)}
    return rng.choice(SCALARS)


def _condition(rng: random.Random) -> dict[str, Any]:
    key = rng.choice(KEYS)
    op = rng.choice(OPS)
    if op in ("empty", "nonempty", "exists"):
        return {"key": key, "op": op}
    if op in ("in", "not_in"):
        return {"key": key, "op": op, "value": rng.sample(SCALARS, rng.randrange(1, 4))}
    if op in ("lt", "le", "gt", "ge"):
        return {"key": key, "op": op, "value": rng.choice([-1, 0, 0.5, 1, 2, 2.5, 3])}
    return {"key": key, "op": op, "value": rng.choice(SCALARS)}


def _predicate(rng: random.Random, depth: int = 0) -> dict[str, Any]:
    roll = rng.random()
    if depth < 2 and roll < 0.2:
        return {"all": [_predicate(rng, depth + 1) for _ in range(rng.randrange(1, 4))]}
    if depth < 2 and roll < 0.35:
        return {"any": [_predicate(rng, depth + 1) for _ in range(rng.randrange(1, 3))]}
    if depth < 2 and roll < 0.4:
        return {"not": _predicate(rng, depth + 1)}
    if roll < 0.42:
        return {}
    return _condition(rng)


def _state(rng: random.Random) -> dict[str, Any]:
    state: dict[str, Any] = {}
    for key in ("a", "b", "c", "items", "label"):
        if rng.random() < 0.7:
            state[key] = _value(rng)
    if rng.random() < 0.5:
        state["obj"] = {"size": rng.choice(SCALARS)}
    return state


def test_the_index_lets_through_every_rule_that_matches() -> None:
    rng = random.Random(7)
    pruned = 0
    for _ in range(60):
        predicates = [_predicate(rng) for _ in range(40)]
        index = GateIndex(gates_of(p) for p in predicates)
        tests = [compile_predicate(p) for p in predicates]
        for _ in range(40):
            state = _state(rng)
            met = index.meets(state)
            assert met == sorted(set(met))
            matching = [i for i, test in enumerate(tests) if test(state)]
            assert set(matching) <= set(met), (state, [predicates[i] for i in matching])
            pruned += len(predicates) - len(met)
    # It is not everything every time: most states leave many rules out.
    assert pruned > 60 * 40 * 40 * 0.3


def test_the_contract_vectors_keep_their_matches() -> None:
    state = VECTORS["state"]
    valid = VECTORS["valid"]
    index = GateIndex(gates_of(case["when"]) for case in valid)
    met = set(index.meets(state))
    for position, case in enumerate(valid):
        if case["expect"]:
            assert position in met, case["name"]


def test_gates_by_shape() -> None:
    index = GateIndex(
        [
            gates_of({"key": "blocked", "op": "nonempty"}),
            gates_of({"key": "blocked", "op": "contains", "value": "red"}),
            gates_of({"key": "speed", "op": "gt", "value": 300}),
            gates_of({"key": "speed", "op": "le", "value": 150}),
            gates_of(
                {
                    "all": [
                        {"key": "speed", "op": "ge", "value": 0},
                        {"key": "k", "op": "eq", "value": 1},
                    ]
                }
            ),
            gates_of({"not": {"key": "blocked", "op": "exists"}}),
        ]
    )
    assert index.meets({"blocked": [], "speed": 200}) == [5]
    assert index.meets({"blocked": ["red"], "speed": 450}) == [0, 1, 2, 5]
    assert index.meets({"blocked": ["blue"], "speed": 100, "k": 1}) == [0, 3, 4, 5]
    # True is not 1 in the rule language, and a missing key meets no condition on it.
    assert index.meets({"k": True}) == [5]


def test_the_state_index_finds_every_state_a_rule_matches() -> None:
    rng = random.Random(11)
    pruned = 0
    for _ in range(40):
        states = [_state(rng) for _ in range(60)]
        index = StateIndex(states)
        for _ in range(40):
            predicate = _predicate(rng)
            gates = gates_of(predicate)
            if gates is None:
                continue
            test = compile_predicate(predicate)
            passing = index.passing(gates)
            assert {n for n, s in enumerate(states) if test(s)} <= passing, predicate
            pruned += len(states) - len(passing)
    assert pruned > 40 * 40 * 60 * 0.2
