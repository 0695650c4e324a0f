"""Gates: a cheap necessary condition for each rule, so a state meets only the rules that can
match it instead of every rule of its action.

A rule's gates are alternatives: the rule can hold in a state only if one of them does. A
condition's gate follows its operator (every condition is false on a key the state lacks):

- ``eq`` / ``in``: the key holds that value (one gate per listed value);
- ``contains``: the key holds a list with that item, or a string (substrings are not indexed);
- ``nonempty`` / ``empty``: the key holds something sized, of that size;
- ``gt`` / ``ge`` (``lt`` / ``le``): the key holds a number at or above (below) the bound;
- ``ne``, ``not_in``, ``exists``: the key is present.

``all`` takes the most selective gate among its parts, ``any`` the gates of every arm, and a
rule with ``not`` at its top, no condition, or an arm without a gate has none: it meets every
state. The index answers with positions, in the order the rules were given, so what it
returns is the given order with the rules that cannot match taken out.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from physmem_client.predicates import value_at

from service.loop.rules import index_key

# (kind, key, detail): kind in eq, contains, sized, empty, above, below, present.
Gate = tuple[str, str, Any]

# Which gate an ``all`` keeps: the one that fewest states pass, as far as its kind says.
_RANK = {"eq": 0, "contains": 1, "above": 2, "below": 2, "empty": 3, "sized": 4, "present": 5}


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _condition(node: Mapping[str, Any]) -> tuple[Gate, ...] | None:
    key, op = str(node.get("key")), node.get("op")
    value: Any = node.get("value")
    number = float(value) if _is_number(value) else None
    if op == "eq":
        slot = index_key(value)
        return None if slot is None else (("eq", key, slot),)
    if op == "in":
        slots = [index_key(v) for v in value] if isinstance(value, list) else [None]
        if any(s is None for s in slots):
            return None
        return tuple(("eq", key, s) for s in dict.fromkeys(slots))
    if op == "contains":
        slot = index_key(value)
        return None if slot is None else (("contains", key, slot),)
    if op == "nonempty":
        return (("sized", key, None),)
    if op == "empty":
        return (("empty", key, None),)
    if op in ("gt", "ge") and number is not None:
        return (("above", key, number),)
    if op in ("lt", "le") and number is not None:
        return (("below", key, number),)
    if op in ("ne", "not_in", "exists"):
        return (("present", key, None),)
    return None


def gates_of(predicate: Mapping[str, Any] | None) -> tuple[Gate, ...] | None:
    """The gates of a predicate (one must hold for it to match), or None: no gate."""
    if not predicate:
        return None
    if "all" in predicate:
        parts = [gates_of(child) for child in predicate["all"]]
        gated = [p for p in parts if p]
        if not gated:
            return None
        return min(gated, key=lambda gates: (max(_RANK[g[0]] for g in gates), len(gates)))
    if "any" in predicate:
        arms: list[tuple[Gate, ...]] = []
        for child in predicate["any"]:
            arm = gates_of(child)
            if not arm:
                return None  # an arm that meets every state lets the whole rule meet it
            arms.append(arm)
        return tuple(dict.fromkeys(g for arm in arms for g in arm)) or None
    if "not" in predicate:
        return None
    return _condition(predicate)


@dataclass
class _Bounds:
    """Positions of threshold gates on one key, by bound."""

    bounds: list[float] = field(default_factory=list)
    positions: list[int] = field(default_factory=list)

    def add(self, bound: float, position: int) -> None:
        at = bisect_right(self.bounds, bound)
        self.bounds.insert(at, bound)
        self.positions.insert(at, position)


class GateIndex:
    """Positions of rules by their gates; ``meets(state)`` lists, in order, those whose gates
    the state passes and those without gates."""

    def __init__(self, gates: Iterable[tuple[Gate, ...] | None]) -> None:
        self._open: list[int] = []
        self._exact: dict[tuple[str, str, Any], list[int]] = {}
        self._above: dict[str, _Bounds] = {}
        self._below: dict[str, _Bounds] = {}
        self._contains: dict[str, list[int]] = {}
        self._keys: set[str] = set()
        self.size = 0
        for position, found in enumerate(gates):
            self.size += 1
            if not found:
                self._open.append(position)
                continue
            for kind, key, detail in found:
                self._keys.add(key)
                if kind == "above":
                    self._above.setdefault(key, _Bounds()).add(detail, position)
                elif kind == "below":
                    self._below.setdefault(key, _Bounds()).add(detail, position)
                else:
                    self._exact.setdefault((kind, key, detail), []).append(position)
                    if kind == "contains":
                        self._contains.setdefault(key, []).append(position)

    def meets(self, state: Mapping[str, Any]) -> list[int]:
        found: set[int] = set(self._open)
        exact = self._exact
        for key in self._keys:
            present, value = value_at(state, key)
            if not present:
                continue
            found.update(exact.get(("present", key, None), ()))
            slot = index_key(value)
            if slot is not None:
                found.update(exact.get(("eq", key, slot), ()))
            if isinstance(value, str | list | tuple | dict):
                found.update(exact.get(("sized" if value else "empty", key, None), ()))
            if isinstance(value, list | tuple):
                for item in value:
                    item_slot = index_key(item)
                    if item_slot is not None:
                        found.update(exact.get(("contains", key, item_slot), ()))
            elif isinstance(value, str):
                # A string contains its substrings: those gates are not indexed by item.
                found.update(self._contains.get(key, ()))
            if _is_number(value):
                number = float(value)
                above, below = self._above.get(key), self._below.get(key)
                if above is not None:
                    found.update(above.positions[: bisect_right(above.bounds, number)])
                if below is not None:
                    found.update(below.positions[bisect_left(below.bounds, number) :])
        return sorted(found)


class _Column:
    """One key over a list of states: which of them pass each gate on it."""

    def __init__(self, states: Sequence[Mapping[str, Any]], key: str) -> None:
        self.present: list[int] = []
        self.sized: list[int] = []
        self.empty: list[int] = []
        self.strings: list[int] = []
        self.exact: dict[tuple[str, Any], list[int]] = {}
        self.items: dict[tuple[str, Any], list[int]] = {}
        numbers: list[tuple[float, int]] = []
        for position, state in enumerate(states):
            present, value = value_at(state, key)
            if not present:
                continue
            self.present.append(position)
            slot = index_key(value)
            if slot is not None:
                self.exact.setdefault(slot, []).append(position)
            if isinstance(value, str | list | tuple | dict):
                (self.sized if value else self.empty).append(position)
            if isinstance(value, list | tuple):
                for item in dict.fromkeys(i for i in map(index_key, value) if i is not None):
                    self.items.setdefault(item, []).append(position)
            elif isinstance(value, str):
                self.strings.append(position)
            if _is_number(value):
                numbers.append((float(value), position))
        numbers.sort()
        self.numbers = [n for n, _ in numbers]
        self.numbered = [p for _, p in numbers]

    def passing(self, kind: str, detail: Any) -> Sequence[int]:
        if kind == "eq":
            return self.exact.get(detail, ())
        if kind == "contains":
            return [*self.items.get(detail, ()), *self.strings]
        if kind == "sized":
            return self.sized
        if kind == "empty":
            return self.empty
        if kind == "above":  # numbers at or above the bound
            return self.numbered[bisect_left(self.numbers, detail) :]
        if kind == "below":
            return self.numbered[: bisect_right(self.numbers, detail)]
        return self.present


class StateIndex:
    """The other way round: a list of states, and for a rule's gates the positions of those
    that pass one (each key indexed the first time a gate asks about it)."""

    def __init__(self, states: Sequence[Mapping[str, Any]]) -> None:
        self._states = states
        self._columns: dict[str, _Column] = {}

    def passing(self, gates: tuple[Gate, ...]) -> set[int]:
        found: set[int] = set()
        for kind, key, detail in gates:
            column = self._columns.get(key)
            if column is None:
                column = self._columns[key] = _Column(self._states, key)
            found.update(column.passing(kind, detail))
        return found
