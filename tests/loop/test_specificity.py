"""Which of two conditions is narrower, read from the predicates."""

from __future__ import annotations

from typing import Any

import pytest

from service.loop.specificity import implies, narrower


def cond(key: str, op: str, value: Any = None) -> dict[str, Any]:
    return {"key": key, "op": op} if value is None else {"key": key, "op": op, "value": value}


def both(*parts: dict[str, Any]) -> dict[str, Any]:
    return {"all": list(parts)}


@pytest.mark.parametrize(
    ("narrow", "broad"),
    [
        (both(cond("layer", "ge", 2), cond("surface", "eq", "tape")), cond("layer", "ge", 2)),
        (cond("speed", "gt", 400), cond("speed", "gt", 300)),
        (cond("speed", "ge", 300), cond("speed", "gt", 299.5)),
        (cond("speed", "lt", 100), cond("speed", "le", 200)),
        (cond("layer", "eq", 3), cond("layer", "ge", 3)),
        (cond("ball", "eq", "tennis"), cond("ball", "in", ["tennis", "soccer"])),
        (cond("ball", "eq", "tennis"), cond("ball", "ne", "soccer")),
        (cond("ball", "in", ["tennis"]), cond("ball", "in", ["tennis", "soccer"])),
        (cond("blocked", "contains", "red"), cond("blocked", "nonempty")),
        (cond("blocked", "nonempty"), cond("blocked", "exists")),
        (cond("lying", "eq", True), {}),
    ],
)
def test_narrower(narrow: dict[str, Any], broad: dict[str, Any]) -> None:
    assert narrower(narrow, broad)
    assert not narrower(broad, narrow)


@pytest.mark.parametrize(
    ("left", "right"),
    [
        (cond("layer", "le", 2), cond("layer", "ge", 2)),  # they overlap, neither holds the other
        (cond("lying", "eq", True), cond("lying", "eq", 1)),  # a boolean is not a number
        (cond("tilt", "ge", 9), cond("layer", "le", 4)),  # other keys: cannot tell
        (cond("speed", "gt", 300), cond("speed", "gt", 300)),  # the same condition
        ({"any": [cond("a", "eq", 1), cond("b", "eq", 1)]}, cond("a", "eq", 1)),
        ({"not": cond("a", "eq", 1)}, cond("a", "ne", 1)),  # not read through
    ],
)
def test_not_narrower(left: dict[str, Any], right: dict[str, Any]) -> None:
    assert not narrower(left, right)
    assert not narrower(right, left)


def test_the_same_condition_implies_itself_in_any_order() -> None:
    first = both(cond("a", "eq", 1), cond("b", "nonempty"))
    second = both(cond("b", "nonempty"), cond("a", "eq", 1))
    assert implies(first, second)
    assert implies(second, first)
