"""Candidate conditions for the induction drafter, and how they score on a population.

A candidate is a condition (or a conjunction of two) on the symbolic state; its score is the
set of the population's cases it matches, kept as a bitset over their positions (a cycle holds
many thousands of candidates, and as sets of ids they took gigabytes at 20,000 experiences),
and how many of those failed.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from physmem_client.predicates import Matcher, compile_predicate, number_at, value_at
from scipy.special import betainc

from service.reflection.base import Case

MAX_VALUES = 12
_THRESHOLDS = {"lt": np.less, "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal}


@dataclass(frozen=True, slots=True)
class Candidate:
    conditions: tuple[dict[str, Any], ...]
    matched: int
    failed: int

    @property
    def n(self) -> int:
        return self.matched.bit_count()

    @property
    def key(self) -> tuple[tuple[str, str, str, str], ...]:
        return tuple(condition_key(c) for c in self.conditions)

    @property
    def failing(self) -> bool:
        return self.failed * 2 > self.n

    @property
    def purity(self) -> float:
        n = self.n
        return max(self.failed, n - self.failed) / n if n else 0.0

    @property
    def when(self) -> dict[str, Any]:
        if not self.conditions:
            return {}
        if len(self.conditions) == 1:
            return dict(self.conditions[0])
        return {"all": [dict(c) for c in self.conditions]}


def tail(k: int, n: int, p: float) -> float:
    """P(X >= k) for X ~ Binomial(n, p), as the regularized incomplete beta I_p(k, n-k+1)."""
    if k <= 0:
        return 1.0
    if k > n or p <= 0.0:
        return 0.0
    if p >= 1.0:
        return 1.0
    return float(betainc(k, n - k + 1, p))


def condition_key(condition: Mapping[str, Any]) -> tuple[str, str, str, str]:
    """What tells two single conditions apart (True and 1 are different values here)."""
    value = condition.get("value")
    return (condition["key"], condition["op"], type(value).__name__, repr(value))


def packed(mask: NDArray[np.bool_]) -> int:
    """A boolean mask as a bitset: bit i set when mask[i] is."""
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


def is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def features(cases: Sequence[Case]) -> dict[str, list[Any]]:
    """Every state key the cases show (one level into objects), with the values seen."""
    seen: dict[str, list[Any]] = {}
    for case in cases:
        for key, value in case.state.items():
            if key == "action_type":
                continue  # the rule's actions already say this
            if isinstance(value, Mapping):
                for sub, inner in value.items():
                    if not isinstance(inner, Mapping | list):
                        seen.setdefault(f"{key}.{sub}", []).append(inner)
                continue
            seen.setdefault(key, []).append(value)
    return seen


def _edge(low: float, high: float) -> float:
    """The shortest decimal in the middle half of (low, high]: a threshold that puts ``high``
    on one side and ``low`` on the other, about as far from both as it can be. (Between 1.9
    and 3.22 that is 2.6, not 3: the shortest decimal anywhere in the gap would put the edge
    near one side of it, and a law at 2.5 would be drafted as "3 or more", missing a fifth
    of the cases it speaks of.)"""
    middle = (low + high) / 2
    slack = (high - low) / 4
    for digits in range(1, 16):
        rounded = float(f"{middle:.{digits}g}")
        if low < rounded <= high and abs(rounded - middle) <= slack:
            return rounded
    return middle if low < middle <= high else high


@dataclass(frozen=True)
class Column:
    """One key's numbers over a population (NaN where there is none), with ids and outcomes."""

    population: Sequence[Case]
    values: NDArray[np.float64]
    ids: NDArray[np.int64]
    failed: NDArray[np.bool_]

    @classmethod
    def of(cls, population: Sequence[Case], key: str) -> Column:
        """``key`` "" gives no numbers, only the ids and outcomes."""
        numbers = [number_at(c.state, key) if key else None for c in population]
        return cls(
            population,
            np.array([np.nan if n is None else n for n in numbers], dtype=np.float64),
            np.array([c.id for c in population], dtype=np.int64),
            np.array([not c.success for c in population], dtype=np.bool_),
        )

    def _sorted(self) -> tuple[NDArray[np.float64], NDArray[np.bool_], bool]:
        present = ~np.isnan(self.values)
        order = np.argsort(self.values[present], kind="stable")
        values = self.values[present][order]
        whole = bool(np.all(values == np.round(values)))
        return values, self.failed[present][order], whole

    def _between(self, key: str, low: float, high: float, whole: bool) -> list[dict[str, Any]]:
        """``ge`` and ``le`` conditions that split between two neighbouring values, halfway
        (the values themselves when the key only ever holds integers, where that is the same
        thing and reads better)."""
        if whole:
            return [
                {"key": key, "op": "ge", "value": _plain(high)},
                {"key": key, "op": "le", "value": _plain(low)},
            ]
        return [
            {"key": key, "op": "ge", "value": _edge(low, high)},
            {"key": key, "op": "le", "value": -_edge(-high, -low)},
        ]

    def thresholds(self, key: str, value: float) -> list[dict[str, Any]]:
        """Conditions that keep ``value`` inside, each placed halfway to the nearest value of
        the population outside it."""
        seen, _, whole = self._sorted()
        below, above = seen[seen < value], seen[seen > value]
        found: list[dict[str, Any]] = []
        if len(below):
            found.append(self._between(key, float(below[-1]), value, whole)[0])
        else:
            found.append({"key": key, "op": "ge", "value": value})
        if len(above):
            found.append(self._between(key, value, float(above[0]), whole)[1])
        else:
            found.append({"key": key, "op": "le", "value": value})
        return found

    def splits(self, key: str, limit: int) -> list[dict[str, Any]]:
        """The ``limit`` places where cutting the population's readings separates failures
        from successes most clearly (one-sided binomial tail against the base rate, on either
        side of the cut): where a law's threshold lies, whichever values a cluster shows."""
        values, failed, whole = self._sorted()
        n = len(values)
        if n < 2:
            return []
        cuts = np.nonzero(values[:-1] < values[1:])[0]
        if not len(cuts):
            return []
        running = np.cumsum(failed)
        total_failed = int(running[-1])
        base = min(max(total_failed / n, 1e-9), 1 - 1e-9)
        low_n = (cuts + 1).astype(np.float64)
        low_failed = running[cuts].astype(np.float64)
        high_n = n - low_n
        high_failed = total_failed - low_failed
        best = np.minimum.reduce(
            [
                _tails(low_failed, low_n, base),
                _tails(low_n - low_failed, low_n, 1 - base),
                _tails(high_failed, high_n, base),
                _tails(high_n - high_failed, high_n, 1 - base),
            ]
        )
        found: list[dict[str, Any]] = []
        for at in cuts[np.argsort(best, kind="stable")[:limit]]:
            found.extend(self._between(key, float(values[at]), float(values[at + 1]), whole))
        return found


def _plain(value: float) -> int | float:
    """A whole number as an int, as the states write it."""
    return int(value) if float(value).is_integer() and abs(value) < 2**53 else value


def _tails(k: NDArray[np.float64], n: NDArray[np.float64], p: float) -> NDArray[np.float64]:
    """P(X >= k) for X ~ Binomial(n, p), elementwise; 1 where k is 0."""
    safe_k = np.maximum(k, 1.0)
    found = betainc(safe_k, np.maximum(n - safe_k + 1, 1e-9), p)
    return np.where(k <= 0, 1.0, found)


def conditions_for(key: str, values: Iterable[Any], column: Column | None) -> list[dict[str, Any]]:
    """Candidate conditions on one key from the values a cluster shows: ``eq`` per value,
    thresholds per number, ``empty``/``nonempty``/``contains`` for lists."""
    found: list[dict[str, Any]] = []
    scalars: list[Any] = []
    numbers: list[int | float] = []
    items: list[Any] = []
    has_list = False
    for value in values:
        if isinstance(value, list):
            has_list = True
            items.extend(v for v in value if v is None or isinstance(v, str | bool | int | float))
        elif is_number(value):
            numbers.append(value)
        elif value is None or isinstance(value, str | bool):
            scalars.append(value)
    for value, _ in Counter(scalars).most_common(MAX_VALUES):
        found.append({"key": key, "op": "eq", "value": value})
        if isinstance(value, str):
            # "Everything but" reads as one rule where a value is the exception.
            found.append({"key": key, "op": "ne", "value": value})
    distinct = sorted(set(numbers))
    if len(distinct) > MAX_VALUES:
        # Readings that rarely repeat: values spread over the range the cluster shows.
        picks = np.linspace(0, len(distinct) - 1, MAX_VALUES).round().astype(int)
        distinct = [distinct[i] for i in sorted(set(picks.tolist()))]
    for number in distinct:
        if column is None:
            found.append({"key": key, "op": "le", "value": number})
            found.append({"key": key, "op": "ge", "value": number})
        else:
            found.extend(column.thresholds(key, number))
    if column is not None and numbers:
        found.extend(column.splits(key, MAX_VALUES // 2))
    if has_list:
        found.append({"key": key, "op": "empty"})
        found.append({"key": key, "op": "nonempty"})
        for item, _ in Counter(items).most_common(MAX_VALUES):
            found.append({"key": key, "op": "contains", "value": item})
    return list({condition_key(c): c for c in found}.values())


_NESTED_TEXT = json.JSONEncoder(sort_keys=True, default=repr).encode


def _group_key(present: bool, value: Any) -> tuple[bool, str, Any]:
    """Tells apart every two values a condition could tell apart (True, 1 and 1.0 too)."""
    if isinstance(value, list | dict):
        return (present, type(value).__name__, _NESTED_TEXT(value))
    return (present, type(value).__name__, value)


@dataclass(frozen=True)
class Groups:
    """A population's cases grouped by their value at one key: a single condition on the key
    sees only that value, so it is tested once per group instead of once per case."""

    population: Sequence[Case]
    codes: NDArray[np.int64]
    representatives: list[Mapping[str, Any]]

    @classmethod
    def of(cls, population: Sequence[Case], key: str) -> Groups:
        slots: dict[tuple[bool, str, Any], int] = {}
        representatives: list[Mapping[str, Any]] = []
        codes = np.empty(len(population), dtype=np.int64)
        for index, case in enumerate(population):
            state = case.state
            # A key the state has at its top level is most of them: no dotted lookup.
            found = (
                _group_key(True, state[key]) if key in state else _group_key(*value_at(state, key))
            )
            slot = slots.get(found)
            if slot is None:
                slot = slots[found] = len(representatives)
                representatives.append(case.state)
            codes[index] = slot
        return cls(population, codes, representatives)

    def mask(self, test: Matcher) -> NDArray[np.bool_]:
        truth = np.fromiter(map(test, self.representatives), np.bool_, len(self.representatives))
        return truth[self.codes]


class Scorer:
    """Scores conditions on populations, each condition once per population (every cluster
    of a cycle scores against the same one). Populations are kept with their caches, so an
    id cannot be reused while the cache holds it."""

    def __init__(self) -> None:
        self._scores: dict[tuple[int, tuple[tuple[str, str, str, str], ...]], Candidate] = {}
        self._columns: dict[tuple[int, str], Column] = {}
        self._groups: dict[tuple[int, str], Groups] = {}

    def column(self, population: Sequence[Case], key: str) -> Column:
        found = (id(population), key)
        column = self._columns.get(found)
        if column is None or column.population is not population:
            column = Column.of(population, key)
            self._columns[found] = column
        return column

    def groups(self, population: Sequence[Case], key: str) -> Groups:
        found = (id(population), key)
        groups = self._groups.get(found)
        if groups is None or groups.population is not population:
            groups = Groups.of(population, key)
            self._groups[found] = groups
        return groups

    def failures(self, population: Sequence[Case]) -> int:
        return packed(self.column(population, "").failed)

    def bits(self, population: Sequence[Case], ids: set[int]) -> int:
        column = self.column(population, "")
        return packed(np.isin(column.ids, np.fromiter(ids, np.int64, len(ids))))

    def predicate(self, population: Sequence[Case], when: Mapping[str, Any]) -> int:
        """The population's cases any predicate matches, as a bitset (not cached)."""
        return packed(self._mask(population, when))

    def _mask(self, population: Sequence[Case], when: Mapping[str, Any]) -> NDArray[np.bool_]:
        """A single condition sees only its key's value, so it is tested once per group of
        the population's values there; ``all``, ``any`` and ``not`` combine their parts'
        masks."""
        if not when:
            return np.ones(len(population), np.bool_)
        if "all" in when:
            mask = np.ones(len(population), np.bool_)
            for part in when["all"]:
                mask &= self._mask(population, part)
            return mask
        if "any" in when:
            mask = np.zeros(len(population), np.bool_)
            for part in when["any"]:
                mask |= self._mask(population, part)
            return mask
        if "not" in when:
            return ~self._mask(population, when["not"])
        test: Matcher = compile_predicate(dict(when))
        return self.groups(population, when["key"]).mask(test)

    def score(
        self, conditions: tuple[dict[str, Any], ...], population: Sequence[Case]
    ) -> Candidate:
        key = (id(population), tuple(condition_key(c) for c in conditions))
        known = self._scores.get(key)
        if known is not None:
            return known
        if len(conditions) > 1:
            # A conjunction matches what every one of its conditions matches.
            both = -1
            for condition in conditions:
                both &= self.score((condition,), population).matched
            scored = Candidate(conditions, both, (both & self.failures(population)).bit_count())
        elif conditions[0]["op"] in _THRESHOLDS:
            scored = self._threshold(conditions, population)
        else:
            test: Matcher = compile_predicate(conditions[0])
            mask = self.groups(population, conditions[0]["key"]).mask(test)
            failed = int(np.count_nonzero(mask & self.column(population, "").failed))
            scored = Candidate(conditions, packed(mask), failed)
        self._scores[key] = scored
        return scored

    def _threshold(
        self, conditions: tuple[dict[str, Any], ...], population: Sequence[Case]
    ) -> Candidate:
        """A comparison scored on the population's column of numbers for its key: clusters of
        states with a continuous reading bring a new threshold each, and testing them one
        state at a time was most of a cycle."""
        condition = conditions[0]
        column = self.column(population, condition["key"])
        with np.errstate(invalid="ignore"):  # NaN (no number) compares false, as in the rules
            mask = _THRESHOLDS[condition["op"]](column.values, float(condition["value"]))
        return Candidate(conditions, packed(mask), int(np.count_nonzero(mask & column.failed)))
