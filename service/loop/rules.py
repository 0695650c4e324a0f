"""Plain views of rules, and the two questions the loop asks of them: does a rule speak to an
experience (``matches``), and if so, did the outcome agree with it (``consistent``)."""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from physmem_client.predicates import Matcher, canonical, compile_predicate

_STATE_TEXT = json.JSONEncoder(sort_keys=True, default=str)


def state_text(state: Mapping[str, Any]) -> str:
    """A state as canonical JSON (keys sorted): equal states give equal text. One encoder
    serves every call (``json.dumps`` with options builds a new one each time)."""
    return _STATE_TEXT.encode(state)


@lru_cache(maxsize=65536)
def _compiled(text: str) -> Matcher:
    return compile_predicate(json.loads(text))


def matcher_for(predicate: Mapping[str, Any] | None) -> Matcher:
    """A compiled predicate, shared by every rule with the same ``when``."""
    return _compiled(canonical(dict(predicate or {})))


@dataclass(frozen=True, slots=True)
class Arm:
    when: Matcher
    expect: str


@dataclass(frozen=True, slots=True)
class RuleView:
    id: str
    tier: str
    type: str
    actions: frozenset[str]
    when: Matcher
    expect: str | None
    confidence: float
    importance: float = 1.0
    arms: tuple[Arm, ...] = ()
    recent: tuple[bool, ...] = field(default=())
    # Equalities any matching state must have (see `required_equalities`), for indexing.
    requires: tuple[tuple[str, Any], ...] = ()
    # One of these must hold in any matching state (see service/loop/gates.py); None: none.
    gates: tuple[tuple[str, str, Any], ...] | None = None

    @property
    def verifiable(self) -> bool:
        return self.expect is not None or bool(self.arms)


@dataclass(frozen=True, slots=True)
class Observed:
    """What the loop needs of an experience."""

    action_type: str
    state: Mapping[str, Any]
    success: bool


def _speaks_to(rule: RuleView, action_type: str) -> bool:
    return not rule.actions or action_type in rule.actions


def expectation(rule: RuleView, action_type: str, state: Mapping[str, Any]) -> str | None:
    """What ``rule`` predicts for this action in this state, or None when it does not apply."""
    if not _speaks_to(rule, action_type):
        return None
    if rule.arms:
        for arm in rule.arms:
            if arm.when(state) and rule.when(state):
                return arm.expect
        return None
    if rule.expect is None or not rule.when(state):
        return None
    return rule.expect


def consistent(rule: RuleView, observed: Observed) -> bool | None:
    """True or False when the rule predicted this outcome's kind; None when it said nothing."""
    expected = expectation(rule, observed.action_type, observed.state)
    if expected is None:
        return None
    return observed.success == (expected == "success")


def fingerprint(
    type_: str,
    actions: Sequence[str],
    when: Mapping[str, Any] | None,
    expect: str | None,
    arms: Sequence[Mapping[str, Any]] = (),
) -> str:
    """Equal for rules that say the same thing: same type, actions, predicate and expectation."""
    text = json.dumps(
        [
            type_,
            sorted(set(actions)),
            canonical(dict(when or {})),
            expect,
            sorted(canonical(dict(a.get("when") or {})) + str(a.get("expect")) for a in arms),
        ],
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()


_COUNTS = re.compile(r"\([^)]*\)|[^a-z0-9_ ]+")


def statement_key(statement: str) -> str:
    """A statement without its counts and punctuation, to spot near-identical drafts."""
    return " ".join(_COUNTS.sub(" ", statement.lower()).split())


def index_key(value: Any) -> tuple[str, Any] | None:
    """A hashable form of a scalar that keeps the rule language's equality (True is not 1)."""
    if isinstance(value, bool):
        return ("b", value)
    if isinstance(value, int | float):
        return ("n", float(value))
    if isinstance(value, str):
        return ("s", value)
    if value is None:
        return ("z", None)
    return None


def required_equalities(predicate: Mapping[str, Any] | None) -> tuple[tuple[str, Any], ...]:
    """(key, value) pairs a state must hold for ``predicate`` to match: its top-level ``eq``
    conditions, also inside ``all``. Anything else (any, not, other operators) adds none."""
    if not predicate:
        return ()
    if "all" in predicate:
        found: list[tuple[str, Any]] = []
        for child in predicate["all"]:
            found.extend(required_equalities(child))
        return tuple(found)
    if predicate.get("op") == "eq" and "." not in str(predicate.get("key")):
        key = index_key(predicate.get("value"))
        if key is not None:
            return ((str(predicate["key"]), key),)
    return ()
