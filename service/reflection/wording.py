"""How the induction drafter words a rule. A statement says what the rule claims and no
counts (counts change; the rule's record holds them); the evidence text says what the drafter
saw, as of the moment it drafted."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

# A condition that says "something must happen first" makes a failure rule a SEQUENCE.
_PENDING = ("pending", "remaining", "prereq", "predecessor", "missing")
_SATISFIED = ("satisf", "ready", "depend")


def describe(condition: Mapping[str, Any]) -> str:
    key, op, value = condition["key"], condition["op"], condition.get("value")
    if op == "eq":
        if isinstance(value, bool):
            return f"{key} is {'true' if value else 'false'}"
        if value is None:
            return f"{key} is null"
        return f"{key} is {value!r}" if isinstance(value, str) else f"{key} is {value:g}"
    if op == "ne":
        return f"{key} is not {value!r}"
    if op == "le":
        return f"{key} is at most {value:g}"
    if op == "ge":
        return f"{key} is at least {value:g}"
    if op == "empty":
        return f"{key} is empty"
    if op == "nonempty":
        return f"{key} is non-empty"
    return f"{key} contains {value!r}"


def is_sequence(conditions: Sequence[Mapping[str, Any]]) -> bool:
    for condition in conditions:
        key = str(condition["key"]).lower()
        op, value = condition["op"], condition.get("value")
        if any(hint in key for hint in _SATISFIED) and (
            op == "empty" or (op == "eq" and value is False)
        ):
            return True
        if any(hint in key for hint in _PENDING) and (
            op in ("nonempty", "contains") or (op == "eq" and value is True)
        ):
            return True
    return False


def statement(action: str, conditions: Sequence[Mapping[str, Any]], failing: bool) -> str:
    text = " and ".join(describe(c) for c in conditions)
    if not failing:
        return f"Prefer {action} when {text}."
    if not conditions:
        return f"Avoid {action}: it usually fails."
    if is_sequence(conditions):
        return f"Do what {action} depends on first: {action} while {text} fails."
    return f"Avoid {action} while {text}."


def kind(conditions: Sequence[Mapping[str, Any]], failing: bool) -> str:
    if not failing:
        return "PREFER"
    return "SEQUENCE" if conditions and is_sequence(conditions) else "AVOID"


def evidence(
    action: str, matched: int, agreed: int, failing: bool, rest: int, rest_failed: int
) -> str:
    outcome = "failed" if failing else "succeeded"
    text = f"When drafted, {agreed} of {matched} matching {action} attempts had {outcome}"
    if rest:
        text += f"; {rest_failed} of {rest} other {action} attempts had failed"
    return text + "."
