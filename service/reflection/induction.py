"""The `induction` drafter: offline, deterministic, no model.

Per action type seen in the cluster it enumerates conditions on the cluster's features (`eq` per
value, `empty`/`nonempty`/`contains` for lists, thresholds for numbers), scores each over every
unfolded experience of that action, and keeps the most general condition that separates the
outcome: the one that matches the most attempts with an outcome pure enough, while the attempts
it does not match behave differently. Conjunctions of two conditions are tried only when no
single one is pure. Verification then decides whether the draft holds.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray
from physmem_client.predicates import Matcher, compile_predicate, number_at
from scipy.special import betainc

from service.loop.rules import fingerprint, statement_key
from service.reflection.base import Brief, Case, Draft, Usage

MAX_VALUES = 12
PAIR_POOL = 10
# The attempts a condition leaves out must differ from those it matches by this much.
SEPARATION = 0.25
# Only the unusual outcome of an action is news: a PREFER speaks of an action that fails at
# least this often (an action that usually works succeeding tells nothing new).
NEWS = 0.5
# A condition that says "something must happen first" makes a failure rule a SEQUENCE.
_PENDING = ("pending", "remaining", "prereq", "predecessor", "missing")
_SATISFIED = ("satisf", "ready", "depend")
# One-sided binomial test: how unlikely the matched failures (or successes) are by chance.
ALPHA = 0.05
_SPECIFICITY = {
    "empty": 0,
    "nonempty": 0,
    "exists": 0,
    "eq": 1,
    "le": 1,
    "ge": 1,
    "in": 2,
    "contains": 2,
}


@dataclass(frozen=True, slots=True)
class _Candidate:
    conditions: tuple[dict[str, Any], ...]
    # The population's cases it matches, as a bitset over their positions: a cycle holds many
    # thousands of candidates, and as sets of ids they took gigabytes at 20,000 experiences.
    matched: int
    failed: int

    @property
    def n(self) -> int:
        return self.matched.bit_count()

    @property
    def when(self) -> dict[str, Any]:
        if not self.conditions:
            return {}
        if len(self.conditions) == 1:
            return dict(self.conditions[0])
        return {"all": [dict(c) for c in self.conditions]}


def _condition_key(condition: Mapping[str, Any]) -> tuple[str, str, str, str]:
    """What tells two single conditions apart (True and 1 are different values here)."""
    value = condition.get("value")
    return (condition["key"], condition["op"], type(value).__name__, repr(value))


def _packed(mask: NDArray[np.bool_]) -> int:
    """A boolean mask as a bitset: bit i set when mask[i] is."""
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


_THRESHOLDS = {"lt": np.less, "le": np.less_equal, "gt": np.greater, "ge": np.greater_equal}


@dataclass(frozen=True)
class _Column:
    """One key's numbers over a population (NaN where there is none), with ids and outcomes."""

    population: Sequence[Case]
    values: NDArray[np.float64]
    ids: NDArray[np.int64]
    failed: NDArray[np.bool_]

    @classmethod
    def of(cls, population: Sequence[Case], key: str) -> _Column:
        """``key`` "" gives no numbers, only the ids and outcomes."""
        numbers = [number_at(c.state, key) if key else None for c in population]
        return cls(
            population,
            np.array([np.nan if n is None else n for n in numbers], dtype=np.float64),
            np.array([c.id for c in population], dtype=np.int64),
            np.array([not c.success for c in population], dtype=np.bool_),
        )


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _conditions_for(key: str, values: Iterable[Any]) -> list[dict[str, Any]]:
    found: list[dict[str, Any]] = []
    scalars: list[Any] = []
    numbers: list[int | float] = []
    items: list[Any] = []
    has_list = False
    for value in values:
        if isinstance(value, list):
            has_list = True
            items.extend(v for v in value if v is None or isinstance(v, str | bool | int | float))
        elif _is_number(value):
            numbers.append(value)
        elif value is None or isinstance(value, str | bool):
            scalars.append(value)
    for value, _ in Counter(scalars).most_common(MAX_VALUES):
        found.append({"key": key, "op": "eq", "value": value})
    for number in sorted(set(numbers))[:MAX_VALUES]:
        found.append({"key": key, "op": "le", "value": number})
        found.append({"key": key, "op": "ge", "value": number})
    if has_list:
        found.append({"key": key, "op": "empty"})
        found.append({"key": key, "op": "nonempty"})
        for item, _ in Counter(items).most_common(MAX_VALUES):
            found.append({"key": key, "op": "contains", "value": item})
    return found


def _features(cases: Sequence[Case]) -> dict[str, list[Any]]:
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


def _describe(condition: Mapping[str, Any]) -> str:
    key, op, value = condition["key"], condition["op"], condition.get("value")
    if op == "eq":
        if isinstance(value, bool):
            return f"{key} is {'true' if value else 'false'}"
        if value is None:
            return f"{key} is null"
        return f"{key} is {value!r}" if isinstance(value, str) else f"{key} is {value:g}"
    if op == "le":
        return f"{key} is at most {value:g}"
    if op == "ge":
        return f"{key} is at least {value:g}"
    if op == "empty":
        return f"{key} is empty"
    if op == "nonempty":
        return f"{key} is non-empty"
    return f"{key} contains {value!r}"


def _is_sequence(conditions: Sequence[Mapping[str, Any]]) -> bool:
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


def _tail(k: int, n: int, p: float) -> float:
    """P(X >= k) for X ~ Binomial(n, p), as the regularized incomplete beta I_p(k, n-k+1)."""
    if k <= 0:
        return 1.0
    if k > n or p <= 0.0:
        return 0.0
    if p >= 1.0:
        return 1.0
    return float(betainc(k, n - k + 1, p))


class InductionDrafter:
    """One instance per consolidation cycle (it caches scores for that cycle's population)."""

    name = "induction"

    def __init__(self) -> None:
        self.usage = Usage()
        self._scores: dict[tuple[int, str, tuple[tuple[str, str, str, str], ...]], _Candidate] = {}
        self._populations: dict[tuple[int, str], tuple[Sequence[Case], list[Case]]] = {}
        self._columns: dict[tuple[int, str], _Column] = {}

    def _population(self, everyone: Sequence[Case], action: str) -> list[Case]:
        key = (id(everyone), action)
        known = self._populations.get(key)
        if known is None or known[0] is not everyone:
            # The source list is kept with its subset, so its id cannot be reused meanwhile.
            known = (everyone, [c for c in everyone if c.action_type == action])
            self._populations[key] = known
        return known[1]

    def draft(self, brief: Brief) -> list[Draft]:
        drafts: list[Draft] = []
        seen_prints = set(brief.existing_fingerprints)
        seen_statements = {statement_key(s) for s in brief.existing_statements}
        actions = Counter(case.action_type for case in brief.cluster)
        for action, _ in actions.most_common():
            population = self._population(brief.population, action)
            members = [c for c in brief.cluster if c.action_type == action]
            for draft in self._for_action(action, members, population, brief):
                printed = fingerprint(draft.type, draft.actions, draft.when, draft.expect)
                key = statement_key(draft.statement)
                if printed in seen_prints or key in seen_statements:
                    continue
                seen_prints.add(printed)
                seen_statements.add(key)
                drafts.append(draft)
                if len(drafts) >= brief.limit:
                    return drafts
        return drafts

    def _for_action(
        self, action: str, members: Sequence[Case], population: Sequence[Case], brief: Brief
    ) -> list[Draft]:
        if len(population) < brief.min_support:
            return []
        outcome = {c.id: c.success for c in population}
        member_ids = self._bits(population, {c.id for c in members})
        total_failed = sum(1 for ok in outcome.values() if not ok)
        singles: list[_Candidate] = []
        everything = _Candidate((), (1 << len(population)) - 1, total_failed)
        # Without a condition only failure is news: an action that usually works is the default.
        if total_failed * 2 > len(outcome) and self._accepts(
            everything, outcome, total_failed, brief
        ):
            singles.append(everything)
        else:
            for key, values in _features(members).items():
                for condition in _conditions_for(key, values):
                    singles.append(self._score((condition,), population))
        accepted = [
            c
            for c in singles
            if self._accepts(c, outcome, total_failed, brief) and c.matched & member_ids
        ]
        if not accepted:
            # Pair up the conditions that shift the outcome most against the base rate.
            base = total_failed / len(outcome)
            pool = sorted(
                (c for c in singles if brief.min_support <= c.n < len(outcome)),
                key=lambda c: min(
                    _tail(c.failed, c.n, base),
                    _tail(c.n - c.failed, c.n, 1 - base),
                ),
            )[:PAIR_POOL]
            pairs = [
                (a, b)
                for a, b in combinations(pool, 2)
                if a.conditions[0]["key"] != b.conditions[0]["key"]
            ]
            # Many pairs are tried, so each must clear a stricter bar (Bonferroni).
            alpha = ALPHA / max(1, len(pairs))
            for left, right in pairs:
                pair = self._score((*left.conditions, *right.conditions), population)
                if (
                    self._accepts(pair, outcome, total_failed, brief, alpha)
                    and pair.matched & member_ids
                ):
                    accepted.append(pair)
        accepted.sort(key=self._generality)
        chosen: list[_Candidate] = []
        for candidate in accepted:
            failing = candidate.failed * 2 > candidate.n
            if any(
                candidate.matched & c.matched == candidate.matched
                and failing == (c.failed * 2 > c.n)
                for c in chosen
            ):
                continue  # a more specific restatement of something already chosen
            chosen.append(candidate)
        return [self._write(action, c, outcome, total_failed) for c in chosen[: brief.limit]]

    def _score(
        self, conditions: tuple[dict[str, Any], ...], population: Sequence[Case]
    ) -> _Candidate:
        # Every cluster of a cycle scores against the same population: score each condition
        # once per population and action.
        key = (
            id(population),
            population[0].action_type if population else "",
            tuple(_condition_key(c) for c in conditions),
        )
        known = self._scores.get(key)
        if known is not None:
            return known
        if len(conditions) > 1:
            # A conjunction matches what every one of its conditions matches.
            both = -1
            for condition in conditions:
                both &= self._score((condition,), population).matched
            failed = (both & self._failures(population)).bit_count()
            scored = _Candidate(conditions, both, failed)
        elif conditions[0]["op"] in _THRESHOLDS:
            scored = self._threshold(conditions, population)
        else:
            test: Matcher = compile_predicate(conditions[0])
            mask = np.fromiter((test(c.state) for c in population), np.bool_, len(population))
            failed = int(np.count_nonzero(mask & self._column(population, "").failed))
            scored = _Candidate(conditions, _packed(mask), failed)
        self._scores[key] = scored
        return scored

    def _failures(self, population: Sequence[Case]) -> int:
        return _packed(self._column(population, "").failed)

    def _bits(self, population: Sequence[Case], ids: set[int]) -> int:
        column = self._column(population, "")
        return _packed(np.isin(column.ids, np.fromiter(ids, np.int64, len(ids))))

    def _column(self, population: Sequence[Case], key: str) -> _Column:
        found = (id(population), key)
        column = self._columns.get(found)
        if column is None or column.population is not population:
            # The population is kept with its column, so its id cannot be reused meanwhile.
            column = _Column.of(population, key)
            self._columns[found] = column
        return column

    def _threshold(
        self, conditions: tuple[dict[str, Any], ...], population: Sequence[Case]
    ) -> _Candidate:
        """A comparison scored on the population's column of numbers for its key: clusters of
        states with a continuous reading bring a new threshold each, and testing them one
        state at a time was most of a cycle."""
        condition = conditions[0]
        column = self._column(population, condition["key"])
        with np.errstate(invalid="ignore"):  # NaN (no number) compares false, as in the rules
            mask = _THRESHOLDS[condition["op"]](column.values, float(condition["value"]))
        return _Candidate(conditions, _packed(mask), int(np.count_nonzero(mask & column.failed)))

    @staticmethod
    def _accepts(
        candidate: _Candidate,
        outcome: Mapping[int, bool],
        total_failed: int,
        brief: Brief,
        alpha: float = ALPHA,
    ) -> bool:
        n = candidate.n
        if n < brief.min_support:
            return False
        purity = max(candidate.failed, n - candidate.failed) / n
        if purity < brief.min_purity:
            return False
        rest = len(outcome) - n
        if not candidate.conditions:
            return True
        if rest == 0:
            return False  # the condition always holds here: say it without one
        failing = candidate.failed * 2 > n
        if not failing and total_failed < NEWS * len(outcome):
            return False  # success is no news for an action that usually works
        rest_failed = total_failed - candidate.failed
        rest_rate = rest_failed / rest if failing else (rest - rest_failed) / rest
        if rest_rate > purity - SEPARATION:
            return False
        base = total_failed / len(outcome) if failing else 1 - total_failed / len(outcome)
        hits = candidate.failed if failing else n - candidate.failed
        return _tail(hits, n, base) < alpha

    @staticmethod
    def _generality(candidate: _Candidate) -> tuple[int, int, int, str]:
        specificity = sum(_SPECIFICITY.get(c["op"], 3) for c in candidate.conditions)
        keys = ",".join(str(c["key"]) for c in candidate.conditions)
        return (len(candidate.conditions), -candidate.n, specificity, keys)

    @staticmethod
    def _write(
        action: str, candidate: _Candidate, outcome: Mapping[int, bool], total_failed: int
    ) -> Draft:
        n = candidate.n
        failing = candidate.failed * 2 > n
        text = " and ".join(_describe(c) for c in candidate.conditions)
        rest = len(outcome) - n
        rest_failed = total_failed - candidate.failed
        if failing:
            k = candidate.failed
            kind = "SEQUENCE" if _is_sequence(candidate.conditions) else "AVOID"
            if not candidate.conditions:
                statement = f"Avoid {action}: it failed in {k} of {n} attempts."
            elif kind == "SEQUENCE":
                statement = (
                    f"Do what {action} depends on first: {action} while {text} failed ({k} of {n})."
                )
            else:
                statement = f"Avoid {action} while {text} ({k} of {n} failed)."
            expect = "failure"
        else:
            k = n - candidate.failed
            kind, expect = "PREFER", "success"
            statement = f"Prefer {action} when {text} ({k} of {n} succeeded)."

        evidence = f"{k} of {n} matching {action} attempts {'failed' if failing else 'succeeded'}"
        if rest:
            evidence += f"; {rest_failed} of {rest} other {action} attempts failed"
        return Draft(
            type=kind,
            statement=statement,
            actions=(action,),
            when=candidate.when,
            expect=expect,
            trigger_conditions=text or "always",
            evidence=evidence + ".",
        )
