"""Strict reading of a model's drafts: a reply is used only if every part of it checks out.

A draft is rejected, with a reason code, when it names a field, a state key or an action the
space has never seen, uses an operator the rule language lacks, compares a key with a value of
the wrong type, or contradicts its own type. A reply that is not JSON or was cut off is
rejected whole, and so is one nested deeper than any draft needs.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from physmem_client.predicates import PredicateError, validate

from service.reflection.base import Case, Draft
from service.schemas.jsontext import BadJSON, TooDeep, loads, located
from service.wording import article

DRAFT_FIELDS = frozenset(
    {"type", "statement", "trigger_conditions", "evidence", "actions", "when", "expect"}
)
REQUIRED = ("type", "statement", "actions", "when")
IMPLIED = {"AVOID": "failure", "PREFER": "success", "SEQUENCE": "failure"}
DRAFT_TYPES = frozenset({*IMPLIED, "GENERAL"})
_FENCE = re.compile(r"^\s*```(?:json)?\s*(.*?)\s*```\s*$", re.DOTALL)


class Rejected(Exception):
    """Why a reply or one draft in it was not used; ``reason`` is a short metric label."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list | tuple):
        return "list"
    if isinstance(value, Mapping):
        return "object"
    return "null"


def _flatten(state: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    for key, value in state.items():
        path = f"{prefix}{key}"
        yield path, value
        if isinstance(value, Mapping):
            yield from _flatten(value, f"{path}.")


@dataclass(frozen=True, slots=True)
class Vocabulary:
    """The state keys (with the kinds of value seen for each) and actions a draft may name."""

    kinds: Mapping[str, frozenset[str]]
    values: Mapping[str, tuple[Any, ...]]
    actions: frozenset[str]

    @classmethod
    def observed(cls, cases: Iterable[Case], task_actions: Sequence[str] = ()) -> Vocabulary:
        kinds: dict[str, set[str]] = {}
        values: dict[str, list[Any]] = {}
        actions = set(task_actions)
        for case in cases:
            actions.add(case.action_type)
            for key, value in _flatten(case.state):
                kinds.setdefault(key, set()).add(_kind(value))
                seen = values.setdefault(key, [])
                items = value if isinstance(value, list | tuple) else [value]
                for item in items:
                    if len(seen) < 12 and _kind(item) != "object" and item not in seen:
                        seen.append(item)
        return cls(
            kinds={k: frozenset(v) for k, v in kinds.items()},
            values={k: tuple(v) for k, v in values.items()},
            actions=frozenset(actions),
        )


def _conditions(node: Any) -> Iterator[dict[str, Any]]:
    if not isinstance(node, dict) or not node:
        return
    for combinator in ("all", "any"):
        if combinator in node:
            for part in node[combinator]:
                yield from _conditions(part)
            return
    if "not" in node:
        yield from _conditions(node["not"])
        return
    yield node


def _check_condition(condition: Mapping[str, Any], vocabulary: Vocabulary) -> None:
    key, op = condition["key"], condition["op"]
    kinds = vocabulary.kinds.get(key)
    if kinds is None:
        raise Rejected("unknown_key", f"the state has no key {key!r}")
    value = condition.get("value")
    if op in {"lt", "le", "gt", "ge"} and "number" not in kinds:
        raise Rejected("wrong_type", f"{key!r} is not a number, so {op!r} cannot apply")
    if op == "contains" and not kinds & {"list", "string"}:
        raise Rejected("wrong_type", f"{key!r} holds no list or text, so 'contains' cannot apply")
    if op in {"empty", "nonempty"} and not kinds & {"list", "string", "object"}:
        raise Rejected("wrong_type", f"{key!r} holds no list or text, so {op!r} cannot apply")
    if op in {"eq", "ne"} and _kind(value) not in kinds:
        raise Rejected("wrong_type", f"{key!r} holds {sorted(kinds)}, not {_kind(value)}")
    if op in {"in", "not_in"} and isinstance(value, list):
        scalar = kinds - {"list", "object"}
        for item in value:
            if scalar and _kind(item) not in scalar | {"null"}:
                raise Rejected("wrong_type", f"{key!r} holds {sorted(kinds)}, not {_kind(item)}")


def _text(item: Mapping[str, Any], name: str, limit: int, required: bool) -> str:
    value = item.get(name, "")
    if not isinstance(value, str):
        raise Rejected("wrong_type", f"{name!r} must be text")
    if required and not value.strip():
        raise Rejected("wrong_type", f"{name!r} must not be empty")
    if len(value) > limit:
        raise Rejected("wrong_type", f"{name!r} is longer than {limit} characters")
    return value.strip()


def read_draft(item: Any, vocabulary: Vocabulary) -> Draft:
    """One draft from the model's JSON, or :class:`Rejected` saying what is wrong."""
    if not isinstance(item, dict):
        raise Rejected("wrong_type", "each hypothesis must be an object")
    unknown = set(item) - DRAFT_FIELDS
    if unknown:
        raise Rejected("unknown_field", f"unknown field(s) {sorted(unknown)}")
    missing = [name for name in REQUIRED if name not in item]
    if missing:
        raise Rejected("missing_field", f"missing field(s) {missing}")
    kind = item["type"]
    if kind not in DRAFT_TYPES:
        raise Rejected("bad_type", f"type {kind!r} is not one of {sorted(DRAFT_TYPES)}")
    actions = item["actions"]
    if not isinstance(actions, list) or not all(isinstance(a, str) for a in actions):
        raise Rejected("wrong_type", "'actions' must be a list of action names")
    strange = sorted(set(actions) - vocabulary.actions)
    if strange:
        raise Rejected("unknown_action", f"unknown action(s) {strange}")
    when = item["when"]
    try:
        validate(when)
    except PredicateError as error:
        reason = "bad_operator" if "operator" in error.message else "bad_predicate"
        raise Rejected(reason, str(error)) from error
    for condition in _conditions(when):
        _check_condition(condition, vocabulary)
    implied = IMPLIED.get(kind)
    expect = item.get("expect", implied)
    if expect != implied:
        wanted = "no expect" if implied is None else f"expect {implied!r}"
        raise Rejected("contradiction", f"{article(kind)} rule has {wanted}, not {expect!r}")
    return Draft(
        type=kind,
        statement=_text(item, "statement", 2000, required=True),
        actions=tuple(sorted(set(actions))),
        when=when,
        expect=implied,
        trigger_conditions=_text(item, "trigger_conditions", 2000, required=False),
        evidence=_text(item, "evidence", 4000, required=False),
    )


def read_reply(text: str, finish_reason: str) -> list[Any]:
    """The list of hypothesis objects in a reply, or :class:`Rejected` for the whole reply."""
    if finish_reason == "length":
        raise Rejected("truncated", "the reply was cut off at the token limit")
    fenced = _FENCE.match(text)
    body = fenced.group(1) if fenced else text
    try:
        parsed = loads(body)
    except TooDeep as error:
        # Rejected like any bad reply: this cluster waits, the rest of the cycle goes on.
        deep = f"the reply is nested deeper than {error.limit} levels"
        raise Rejected("too_deep", deep) from error
    except BadJSON as error:
        # NaN, a NUL or a lone surrogate would fail the write of the whole cycle.
        raise Rejected("not_storable", located("the reply", error)) from error
    except json.JSONDecodeError as error:
        raise Rejected("not_json", f"the reply is not JSON ({error.msg})") from error
    if not isinstance(parsed, dict):
        raise Rejected("bad_shape", 'expected an object {"hypotheses": [...]}')
    unknown = set(parsed) - {"hypotheses"}
    if unknown:
        raise Rejected("unknown_field", f"unknown top-level field(s) {sorted(unknown)}")
    items = parsed.get("hypotheses")
    if not isinstance(items, list):
        raise Rejected("bad_shape", "'hypotheses' must be a list")
    return items
