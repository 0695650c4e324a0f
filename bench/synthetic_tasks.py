"""Generated tasks with hidden laws, for measuring how fast and how exactly the loop learns.

A task is a small world: 2 or 3 action types and a symbolic state of 5 to 8 features, each
drawn independently at every step. At least one feature of each kind is present: a category
(string), a flag (boolean), a number (an integer or a float, uniform over its range) and a
list of strings (each item present independently with its own rate). Most features are
distractors that decide nothing. One or two hidden laws, on different actions, decide the
outcome:

- AVOID (3 laws in 4): the law's action fails when the law's condition holds;
- PREFER (1 in 4): the law's action usually fails, and succeeds when the condition holds.

A law's condition has one of four shapes (the rule language of DESIGN section 3): an equality
(``eq`` on a category or a flag), a conjunction of two conditions (``all`` of an ``eq`` on a
category with a flag or a threshold), a threshold (``gt``/``ge``/``lt``/``le`` on a number, set
inside its range), or a list condition (``nonempty``, or ``contains`` one item).

Noise. Without noise, the law's outcome holds every time its condition does, and outside it
the action ends the other way at the task's base rate, drawn from 2-5%; an action without a
law fails at that base rate too. With noise the law's outcome holds 90% of the time and the
base rate is 10%.

Evidence. An episode has 4 to 8 steps (uniform, mean 6) and each step takes one of the
task's actions uniformly. The law's condition is calibrated so that its action is taken while
the condition holds (a *relevant observation*) about once per episode on average (dense), or
about once in 4 episodes (sparse): P(condition) = rate * actions / 6.

Design: shape x noise x density gives 16 cells; task ``i`` falls in cell ``i mod 16``, so 200
tasks give every cell 12 or 13. Each task's randomness is seeded by the suite seed and its
index, and each episode's by the task and the episode number, so every configuration of the
loop sees the same tasks and the same episodes.
"""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Final, Literal

from physmem_client.predicates import Matcher, compile_predicate

Shape = Literal["eq", "all", "threshold", "list"]
Kind = Literal["category", "flag", "int", "float", "list"]

SHAPES: Final[tuple[Shape, ...]] = ("eq", "all", "threshold", "list")
CELLS: Final = tuple(itertools.product(SHAPES, (False, True), (True, False)))
MEAN_STEPS: Final = 6
DENSE_RATE: Final = 1.0
SPARSE_RATE: Final = 0.25
PREFER_SHARE: Final = 0.25

ACTIONS: Final = ("pick", "place", "push", "pour", "insert", "open", "stack", "rotate", "lift")
CATEGORIES: Final = {
    "material": ("wood", "metal", "paper", "glass", "foam"),
    "color": ("red", "green", "blue", "yellow", "black"),
    "surface": ("smooth", "rough", "sticky", "slippery"),
    "shape": ("cube", "cylinder", "sphere", "wedge", "ring"),
    "zone": ("left", "center", "right", "shelf"),
    "liquid": ("water", "oil", "hot", "none"),
}
FLAGS: Final = ("wet", "fragile", "lid_on", "door_open", "tilted", "powered")
INTS: Final = {"layer": (0, 23), "slot": (1, 40), "battery_pct": (0, 100), "count": (0, 30)}
FLOATS: Final = {
    "weight_kg": (0.1, 5.0),
    "temperature_c": (-10.0, 90.0),
    "speed": (0.0, 2.0),
    "width_cm": (2.0, 30.0),
}
LISTS: Final = {
    "blockers": ("red", "green", "blue", "pink"),
    "held": ("cup", "spoon", "lid", "cloth"),
    "alarms": ("torque", "slip", "heat"),
    "nearby": ("wall", "edge", "person", "shelf"),
}


@dataclass(frozen=True, slots=True)
class Feature:
    name: str
    kind: Kind
    options: tuple[str, ...] = ()
    rates: tuple[float, ...] = ()  # category: each option's share; list: each item's; flag: true
    low: float = 0.0
    high: float = 1.0

    def draw(self, rng: random.Random) -> Any:
        if self.kind == "category":
            return rng.choices(self.options, self.rates)[0]
        if self.kind == "flag":
            return rng.random() < self.rates[0]
        if self.kind == "int":
            return rng.randint(int(self.low), int(self.high))
        if self.kind == "float":
            return round(rng.uniform(self.low, self.high), 2)
        return [o for o, rate in zip(self.options, self.rates, strict=True) if rng.random() < rate]


@dataclass(frozen=True, slots=True)
class Law:
    action: str
    type: Literal["AVOID", "PREFER"]
    when: dict[str, Any]
    holds: float  # how often the law's outcome follows when its condition holds

    @property
    def expect(self) -> Literal["failure", "success"]:
        return "failure" if self.type == "AVOID" else "success"


@dataclass(frozen=True, slots=True)
class Step:
    action: str
    state: dict[str, Any]
    success: bool


@dataclass(frozen=True)
class Task:
    index: int
    seed: int
    shape: Shape
    noisy: bool
    dense: bool
    actions: tuple[str, ...]
    features: tuple[Feature, ...]
    laws: tuple[Law, ...]
    base_rate: float

    @property
    def name(self) -> str:
        return f"task-{self.index}"

    @property
    def cell(self) -> str:
        return cell_name(self.shape, self.noisy, self.dense)

    def state(self, rng: random.Random) -> dict[str, Any]:
        return {f.name: f.draw(rng) for f in self.features}

    @cached_property
    def matchers(self) -> tuple[Matcher, ...]:
        return tuple(compile_predicate(law.when) for law in self.laws)

    def p_success(self, action: str, state: dict[str, Any]) -> float:
        for law, holds in zip(self.laws, self.matchers, strict=True):
            if law.action != action:
                continue
            if law.type == "AVOID":
                return 1.0 - law.holds if holds(state) else 1.0 - self.base_rate
            return law.holds if holds(state) else self.base_rate
        return 1.0 - self.base_rate

    def episode(self, number: int) -> list[Step]:
        rng = random.Random(f"{self.seed}:{self.index}:episode:{number}")
        steps = []
        for _ in range(rng.randint(4, 8)):
            action = rng.choice(self.actions)
            state = self.state(rng)
            steps.append(Step(action, state, rng.random() < self.p_success(action, state)))
        return steps


def cell_name(shape: str, noisy: bool, dense: bool) -> str:
    return f"{shape}/{'noisy' if noisy else 'clean'}/{'dense' if dense else 'sparse'}"


def generate(count: int, seed: int = 0) -> list[Task]:
    return [_task(index, seed) for index in range(count)]


def _task(index: int, seed: int) -> Task:
    rng = random.Random(f"{seed}:{index}")
    shape, noisy, dense = CELLS[index % len(CELLS)]
    actions = tuple(rng.sample(ACTIONS, rng.choice((2, 3))))
    rate = DENSE_RATE if dense else SPARSE_RATE
    p_condition = rate * len(actions) / MEAN_STEPS
    names = _Names(rng)
    features: list[Feature] = []
    laws: list[Law] = []
    for n, action in enumerate(rng.sample(actions, rng.choice((1, 2)))):
        # The first law's type is balanced over the tasks of a cell; the second's is drawn.
        prefer = (index // len(CELLS)) % 4 == 3 if n == 0 else rng.random() < PREFER_SHARE
        when, used = _condition(shape, p_condition, names, rng)
        features += used
        laws.append(Law(action, "PREFER" if prefer else "AVOID", when, 0.9 if noisy else 1.0))
    for kind in ("category", "flag", rng.choice(("int", "float")), "list"):
        if not any(f.kind == kind or {f.kind, kind} <= {"int", "float"} for f in features):
            features.append(_distractor(kind, names, rng))
    for _ in range(rng.randint(min(max(5, len(features) + 3), 8), 8) - len(features)):
        features.append(_distractor(rng.choice(names.kinds()), names, rng))
    rng.shuffle(features)
    base = rng.uniform(0.02, 0.05) if not noisy else 0.10
    return Task(index, seed, shape, noisy, dense, actions, tuple(features), tuple(laws), base)


class _Names:
    """Feature names not yet taken in this task, per kind."""

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng
        self.free: dict[str, list[str]] = {
            "category": list(CATEGORIES),
            "flag": list(FLAGS),
            "int": list(INTS),
            "float": list(FLOATS),
            "list": list(LISTS),
        }

    def kinds(self) -> list[str]:
        return [kind for kind, free in self.free.items() if free]

    def take(self, kind: str) -> str:
        name = self.rng.choice(self.free[kind])
        self.free[kind].remove(name)
        return name


def _condition(
    shape: Shape, p: float, names: _Names, rng: random.Random
) -> tuple[dict[str, Any], list[Feature]]:
    """A condition of ``shape`` that holds with probability about ``p``, and its features."""
    if shape == "eq":
        return _equality(rng.choice(("category", "category", "flag")), p, names, rng)
    if shape == "threshold":
        return _threshold(p, names, rng)
    if shape == "list":
        return _list(p, names, rng)
    part = math.sqrt(p)
    first, first_features = _equality("category", part, names, rng)
    if rng.random() < 0.5:
        second, second_features = _equality("flag", part, names, rng)
    else:
        second, second_features = _threshold(part, names, rng)
    return {"all": [first, second]}, first_features + second_features


def _equality(
    kind: str, p: float, names: _Names, rng: random.Random
) -> tuple[dict[str, Any], list[Feature]]:
    name = names.take(kind)
    if kind == "flag":
        flag = rng.random() < 0.5
        feature = Feature(name, "flag", rates=(p if flag else 1 - p,))
        return {"key": name, "op": "eq", "value": flag}, [feature]
    options = CATEGORIES[name][: rng.randint(3, len(CATEGORIES[name]))]
    value = rng.choice(options)
    rates = tuple(p if o == value else (1 - p) / (len(options) - 1) for o in options)
    return {"key": name, "op": "eq", "value": value}, [Feature(name, "category", options, rates)]


def _threshold(p: float, names: _Names, rng: random.Random) -> tuple[dict[str, Any], list[Feature]]:
    kind = rng.choice(("int", "float"))
    name = names.take(kind)
    low, high = (INTS if kind == "int" else FLOATS)[name]
    op = rng.choice(("gt", "ge", "lt", "le"))
    upper = op in ("gt", "ge")
    if kind == "float":
        cut = round(high - p * (high - low) if upper else low + p * (high - low), 1)
        return {"key": name, "op": op, "value": cut}, [Feature(name, "float", low=low, high=high)]
    values = int(high - low + 1)
    taken = max(2, min(values - 2, round(p * values)))  # the cut is never the range's edge
    first = int(high) - taken + 1 if upper else int(low) + taken - 1
    cut = {"gt": first - 1, "ge": first, "lt": first + 1, "le": first}[op]
    return {"key": name, "op": op, "value": cut}, [Feature(name, "int", low=low, high=high)]


def _list(p: float, names: _Names, rng: random.Random) -> tuple[dict[str, Any], list[Feature]]:
    name = names.take("list")
    items = LISTS[name]
    if rng.random() < 0.5:
        rate = 1 - (1 - p) ** (1 / len(items))
        feature = Feature(name, "list", items, tuple(rate for _ in items))
        return {"key": name, "op": "nonempty"}, [feature]
    item = rng.choice(items)
    rates = tuple(p if i == item else rng.uniform(0.1, 0.3) for i in items)
    return {"key": name, "op": "contains", "value": item}, [Feature(name, "list", items, rates)]


def _distractor(kind: str, names: _Names, rng: random.Random) -> Feature:
    name = names.take(kind)
    if kind == "category":
        options = CATEGORIES[name][: rng.randint(2, len(CATEGORIES[name]))]
        return Feature(name, "category", options, tuple(1.0 for _ in options))
    if kind == "flag":
        return Feature(name, "flag", rates=(rng.uniform(0.2, 0.8),))
    if kind == "list":
        items = LISTS[name]
        return Feature(name, "list", items, tuple(rng.uniform(0.05, 0.4) for _ in items))
    low, high = (INTS if kind == "int" else FLOATS)[name]
    return Feature(name, "int" if kind == "int" else "float", low=low, high=high)
