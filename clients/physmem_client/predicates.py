"""The rule language: predicates over a symbolic state.

A predicate is JSON: ``{"all": [P, ...]}``, ``{"any": [P, ...]}``, ``{"not": P}``, or a condition
``{"key": K, "op": OP, "value": V}``. ``{}`` matches every state. A condition on a key the state
does not have is false; ``{"not": {"key": K, "op": "exists"}}`` says "K is missing".

This module is shared by the service and the clients, so a planner can check a rule against its
state without a round trip. It depends on the standard library only.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Final

Predicate = dict[str, Any]
State = Mapping[str, Any]
Matcher = Callable[[State], bool]

OPERATORS: Final = frozenset(
    {"eq", "ne", "in", "not_in", "lt", "le", "gt", "ge", "contains", "empty", "nonempty", "exists"}
)
_UNARY: Final = frozenset({"empty", "nonempty", "exists"})
_ORDERED: Final = frozenset({"lt", "le", "gt", "ge"})
_MEMBERSHIP: Final = frozenset({"in", "not_in"})

MAX_DEPTH: Final = 16
MAX_NODES: Final = 256


class PredicateError(ValueError):
    """A predicate that is not well formed; ``path`` points at the offending part."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"{path}: {message}")
        self.path = path
        self.message = message


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_scalar(value: object) -> bool:
    return value is None or isinstance(value, str | bool | int | float)


def validate(predicate: object, path: str = "when") -> Predicate:
    """Check ``predicate`` and return it; raise :class:`PredicateError` naming the bad part."""
    count = [0]
    _validate(predicate, path, 1, count)
    return predicate  # type: ignore[return-value]


def _validate(node: object, path: str, depth: int, count: list[int]) -> None:
    count[0] += 1
    if count[0] > MAX_NODES:
        raise PredicateError(path, f"a predicate may have at most {MAX_NODES} parts")
    if depth > MAX_DEPTH:
        raise PredicateError(path, f"a predicate may nest at most {MAX_DEPTH} levels")
    if not isinstance(node, dict):
        raise PredicateError(path, "expected an object")
    if not node:
        return
    keys = set(node)
    for combinator in ("all", "any"):
        if combinator in keys:
            if keys != {combinator}:
                raise PredicateError(path, f"'{combinator}' cannot be combined with other keys")
            children = node[combinator]
            if not isinstance(children, list):
                raise PredicateError(f"{path}.{combinator}", "expected a list of predicates")
            for index, child in enumerate(children):
                _validate(child, f"{path}.{combinator}[{index}]", depth + 1, count)
            return
    if "not" in keys:
        if keys != {"not"}:
            raise PredicateError(path, "'not' cannot be combined with other keys")
        _validate(node["not"], f"{path}.not", depth + 1, count)
        return
    _validate_condition(node, path)


def _validate_condition(node: dict[str, Any], path: str) -> None:
    unknown = set(node) - {"key", "op", "value"}
    if unknown:
        raise PredicateError(path, f"unknown field(s) {sorted(unknown)}; expected key, op, value")
    key = node.get("key")
    if not isinstance(key, str) or not key:
        raise PredicateError(f"{path}.key", "expected a non-empty string")
    op = node.get("op")
    if op not in OPERATORS:
        raise PredicateError(
            f"{path}.op",
            f"unknown operator {op!r}; expected one of " + ", ".join(sorted(OPERATORS)),
        )
    if op in _UNARY:
        if node.get("value") is not None:
            raise PredicateError(f"{path}.value", f"'{op}' takes no value")
        return
    if "value" not in node:
        raise PredicateError(f"{path}.value", f"'{op}' needs a value")
    value = node["value"]
    if op in _MEMBERSHIP:
        if not isinstance(value, list) or not all(_is_scalar(v) for v in value):
            raise PredicateError(f"{path}.value", f"'{op}' needs a list of scalars")
    elif op in _ORDERED:
        if not _is_number(value) or not math.isfinite(value):
            raise PredicateError(f"{path}.value", f"'{op}' needs a finite number")
    elif not _is_scalar(value):
        raise PredicateError(f"{path}.value", f"'{op}' needs a scalar value")


def _lookup(state: State, key: str) -> tuple[bool, Any]:
    if key in state:
        return True, state[key]
    if "." in key:
        current: Any = state
        for part in key.split("."):
            if not isinstance(current, Mapping) or part not in current:
                return False, None
            current = current[part]
        return True, current
    return False, None


def value_at(state: State, key: str) -> tuple[bool, Any]:
    """Whether ``state`` has ``key`` (a dotted key reaches into objects), and its value there:
    everything a condition on ``key`` looks at."""
    return _lookup(state, key)


def number_at(state: State, key: str) -> float | None:
    """The number that ``lt``, ``le``, ``gt`` and ``ge`` on ``key`` compare, or None when
    the key is absent or its value is not a number (those ops are then false)."""
    present, found = _lookup(state, key)
    return float(found) if present and _is_number(found) else None


def _same(left: object, right: object) -> bool:
    # True == 1 in Python; in the rule language a boolean is never a number.
    if isinstance(left, bool) or isinstance(right, bool):
        return type(left) is type(right) and left == right
    return left == right


def _member(item: object, options: Sequence[object]) -> bool:
    return any(_same(item, option) for option in options)


def _compare(op: str, left: object, right: float) -> bool:
    if not _is_number(left):
        return False
    number = float(left)  # type: ignore[arg-type]
    if op == "lt":
        return number < right
    if op == "le":
        return number <= right
    if op == "gt":
        return number > right
    return number >= right


def _contains(container: object, item: object) -> bool:
    if isinstance(container, str):
        return isinstance(item, str) and item in container
    if isinstance(container, list | tuple):
        return _member(item, container)
    return False


def _sized(value: object) -> int | None:
    if isinstance(value, str | list | tuple | dict):
        return len(value)
    return None


def _condition(op: str, key: str, value: Any) -> Matcher:
    def test(state: State) -> bool:
        present, found = _lookup(state, key)
        if op == "exists":
            return present
        if not present:
            return False
        if op == "eq":
            return _same(found, value)
        if op == "ne":
            return not _same(found, value)
        if op == "in":
            return _member(found, value)
        if op == "not_in":
            return not _member(found, value)
        if op in _ORDERED:
            return _compare(op, found, float(value))
        if op == "contains":
            return _contains(found, value)
        size = _sized(found)
        if op == "empty":
            return size == 0
        return size is not None and size > 0  # nonempty

    return test


def compile_predicate(predicate: Predicate | None) -> Matcher:
    """Turn a validated predicate into a function of the state; build once, call often."""
    if not predicate:
        return lambda state: True
    if "all" in predicate:
        parts = [compile_predicate(child) for child in predicate["all"]]
        return lambda state: all(part(state) for part in parts)
    if "any" in predicate:
        options = [compile_predicate(child) for child in predicate["any"]]
        return lambda state: any(option(state) for option in options)
    if "not" in predicate:
        inner = compile_predicate(predicate["not"])
        return lambda state: not inner(state)
    return _condition(predicate["op"], predicate["key"], predicate.get("value"))


def evaluate(predicate: Predicate | None, state: State) -> bool:
    """Whether ``predicate`` holds for ``state``."""
    return compile_predicate(predicate)(state)


def canonical(predicate: Predicate | None) -> str:
    """A stable text form: equal predicates give equal text (used to find duplicate rules)."""
    return json.dumps(_normalise(predicate or {}), sort_keys=True, separators=(",", ":"))


def _normalise(node: Predicate) -> Any:
    if "all" in node or "any" in node:
        combinator = "all" if "all" in node else "any"
        children = sorted((_normalise(c) for c in node[combinator]), key=json.dumps)
        if not children and combinator == "all":
            return {}
        if len(children) == 1:
            return children[0]
        return {combinator: children}
    if "not" in node:
        return {"not": _normalise(node["not"])}
    if node.get("op") in _MEMBERSHIP:
        return {**node, "value": sorted((_number(v) for v in node["value"]), key=json.dumps)}
    return {k: _number(v) for k, v in node.items() if not (k == "value" and v is None)}


def _number(value: Any) -> Any:
    # 3 and 3.0 compare equal, so they must print alike.
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def keys_of(predicate: Predicate | None) -> set[str]:
    """The state keys a predicate reads."""
    if not predicate:
        return set()
    if "all" in predicate or "any" in predicate:
        children = predicate.get("all", predicate.get("any", []))
        return set().union(*(keys_of(child) for child in children)) if children else set()
    if "not" in predicate:
        return keys_of(predicate["not"])
    return {predicate["key"]}
