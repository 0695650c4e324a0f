"""Whether one rule's condition is narrower than another's, read from the predicates alone.

Two served rules may predict opposite outcomes for one action in one state. When the
condition of one of them implies the other's, every state the narrow rule speaks of is also
a state the broad one does, and the narrow rule's record was kept on exactly those states:
it is the evidence about the state at hand, where the broad rule's record is mostly about
other states. The context therefore lets a narrow principle stand over the broad rule it is
the exception to (see ``operations/context.py``).

The test is syntactic and errs on the side of "not narrower": a condition implies another
when each conjunct of the other is implied by one of its own conjuncts, and a conjunct
implies another only in the cases listed in ``_implies`` (the same condition, an equality
against what it satisfies, a tighter bound, a named item against "not empty", anything
against "exists"). ``any`` and ``not`` parts imply only an identical part.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

from physmem_client.predicates import canonical

Predicate = Mapping[str, Any]
_LOWER = {"gt", "ge"}
_UPPER = {"lt", "le"}


def _conjuncts(predicate: Predicate) -> list[Predicate]:
    if "all" in predicate:
        found: list[Predicate] = []
        for child in predicate["all"]:
            found.extend(_conjuncts(child))
        return found
    return [predicate] if predicate else []


def _number(value: object) -> float | None:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value) if math.isfinite(value) else None
    return None


def _same_value(left: object, right: object) -> bool:
    if isinstance(left, bool) or isinstance(right, bool):
        return type(left) is type(right) and left == right
    return left == right


def _holds(op: str, value: object, bound: object) -> bool:
    """Whether a state whose key equals ``value`` meets ``{op: bound}``."""
    if op == "eq":
        return _same_value(value, bound)
    if op == "ne":
        return not _same_value(value, bound)
    if op in ("in", "not_in") and isinstance(bound, Sequence):
        inside = any(_same_value(value, b) for b in bound)
        return inside if op == "in" else not inside
    number, limit = _number(value), _number(bound)
    if number is None or limit is None:
        return False
    return {
        "gt": number > limit,
        "ge": number >= limit,
        "lt": number < limit,
        "le": number <= limit,
    }.get(op, False)


def _bound_implies(op: str, value: float, other_op: str, other: float) -> bool:
    """Whether ``key op value`` implies ``key other_op other`` (both bounds on one side)."""
    if op in _LOWER and other_op in _LOWER:
        return value > other or (value == other and (op == "gt" or other_op == "ge"))
    if op in _UPPER and other_op in _UPPER:
        return value < other or (value == other and (op == "lt" or other_op == "le"))
    return False


def _implies(part: Predicate, other: Predicate) -> bool:
    if canonical(dict(part)) == canonical(dict(other)):
        return True
    key, op = part.get("key"), part.get("op")
    if key is None or key != other.get("key"):
        return False
    other_op = other.get("op")
    if other_op == "exists":
        return op is not None  # a condition on a key the state lacks is false
    value, other_value = part.get("value"), other.get("value")
    if op == "eq":
        return other_op in ("eq", "ne", "in", "not_in", *_LOWER, *_UPPER) and _holds(
            str(other_op), value, other_value
        )
    if op == "in" and isinstance(value, Sequence) and value:
        return all(_holds(str(other_op), v, other_value) for v in value)
    if op in (*_LOWER, *_UPPER):
        low, high = _number(value), _number(other_value)
        return low is not None and high is not None and _bound_implies(op, low, str(other_op), high)
    if op == "contains":
        return other_op == "nonempty"
    return False


def implies(narrow: Predicate | None, broad: Predicate | None) -> bool:
    """Whether every state ``narrow`` matches, ``broad`` matches too (as far as the syntax
    shows: False may also mean "cannot tell")."""
    mine = _conjuncts(narrow or {})
    return all(any(_implies(part, other) for part in mine) for other in _conjuncts(broad or {}))


def narrower(narrow: Predicate | None, broad: Predicate | None) -> bool:
    """Whether ``narrow`` implies ``broad`` and says more than it."""
    return _narrower(canonical(dict(narrow or {})), canonical(dict(broad or {})))


@lru_cache(maxsize=4096)
def _narrower(narrow: str, broad: str) -> bool:
    mine, theirs = json.loads(narrow), json.loads(broad)
    return implies(mine, theirs) and not implies(theirs, mine)
