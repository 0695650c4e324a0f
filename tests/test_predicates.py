"""The rule language against the shared vectors in tests/data/predicates.json."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from physmem_client.predicates import (
    MAX_DEPTH,
    PredicateError,
    canonical,
    compile_predicate,
    evaluate,
    keys_of,
    validate,
)

VECTORS = json.loads((Path(__file__).parent / "data" / "predicates.json").read_text())


@pytest.mark.parametrize("case", VECTORS["valid"], ids=lambda c: c["name"])
def test_valid_predicates_evaluate_as_written(case: dict[str, Any]) -> None:
    when = validate(case["when"])
    assert evaluate(when, VECTORS["state"]) is case["expect"]
    assert compile_predicate(when)(VECTORS["state"]) is case["expect"]


@pytest.mark.parametrize("case", VECTORS["invalid"], ids=lambda c: c["name"])
def test_invalid_predicates_name_the_bad_part(case: dict[str, Any]) -> None:
    with pytest.raises(PredicateError) as raised:
        validate(case["when"])
    assert raised.value.path == case["path"]


def test_nesting_is_bounded() -> None:
    deep: dict[str, Any] = {"key": "a", "op": "exists"}
    for _ in range(MAX_DEPTH + 1):
        deep = {"not": deep}
    with pytest.raises(PredicateError, match="nest"):
        validate(deep)


def test_canonical_form_ignores_order() -> None:
    a = {"all": [{"key": "x", "op": "eq", "value": 1}, {"key": "y", "op": "in", "value": [2, 1]}]}
    b = {"all": [{"key": "y", "op": "in", "value": [1, 2]}, {"key": "x", "op": "eq", "value": 1}]}
    assert canonical(a) == canonical(b)
    assert canonical({"all": [{"key": "x", "op": "exists"}]}) == canonical(
        {"key": "x", "op": "exists"}
    )
    assert canonical({"all": []}) == canonical({}) == canonical(None)
    assert canonical(a) != canonical({"key": "x", "op": "eq", "value": 1})
    assert canonical({"key": "x", "op": "ge", "value": 3.0}) == canonical(
        {"key": "x", "op": "ge", "value": 3}
    )


def test_keys_of_lists_every_key_read() -> None:
    when = {"any": [{"key": "a", "op": "exists"}, {"not": {"key": "b.c", "op": "eq", "value": 1}}]}
    assert keys_of(when) == {"a", "b.c"}
