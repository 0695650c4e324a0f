"""The true laws of the brick task (`sim_harness/data/oracle_rules.json`) against the physics.

Over generated boards of every difficulty, random walks visit reachable states; in each, every
action a planner could take is tried on a copy of the world. A law about an action's own
outcome must hold every time it matches. The ordering laws claim more than the next outcome,
and the test checks exactly what each statement claims.
"""

from __future__ import annotations

import json
import random
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any

import pytest
from physmem_client.models import Transfer
from physmem_client.predicates import compile_predicate

from sim_harness.bricks.env import candidates
from sim_harness.bricks.generator import DIFFICULTIES, generate
from sim_harness.bricks.symbolic import SymbolicPhysics
from sim_harness.bricks.world import Action, World, start, step, symbolic_state
from sim_harness.memory import ORACLE_RULES

PHYSICS = SymbolicPhysics()
LAWS = json.loads(ORACLE_RULES.read_text())["principles"]
# Boards per difficulty: every law is matched at every level, and at least 280 times over
# the three (easy boards rarely start with a brick in too early, so they need more of them).
BOARDS = {"easy": 80, "medium": 40, "hard": 25}
WALK = 40  # random steps per board


def _copy(world: World) -> World:
    return replace(world, inserted=set(world.inserted), lying=set(world.lying), history=[])


def _worked(world: World, action: Action) -> tuple[bool, World]:
    after = _copy(world)
    outcome = step(after, action, PHYSICS)
    return outcome.error_code == 0 and outcome.progress, after


def _blocks_a_missing_brick(world: World, color: str) -> bool:
    """Some brick still out cannot go in while ``color`` is in: it must come out again."""
    board = world.board
    return any(color in board.above(c, world.inserted) for c in world.remaining)


def _insert_law_holds(world: World, color: str) -> bool:
    """The SEQUENCE law on inserting early: the insert fails now, or it goes in and blocks a
    missing brick (so the board cannot be finished until it comes out)."""
    worked, after = _worked(world, Action("insert", color))
    return not worked or _blocks_a_missing_brick(after, color)


def _pick_early_law_holds(world: World, color: str) -> bool:
    """The SEQUENCE law on picking early: while the brick is held, its dependencies stay
    missing, so every insert of it (turned upright or not) falls under the insert law."""
    worked, held = _worked(world, Action("pick", color))
    if not worked:
        return True
    for turned in (held, _worked(held, Action("reorient", color))[1]):
        if symbolic_state(turned, Action("insert", color))["dependencies_satisfied"]:
            return False
        if not _insert_law_holds(turned, color):
            return False
    return True


def _removal_law_holds(world: World, color: str) -> bool:
    """The PREFER law on taking out an early brick: it comes out, and it was in the way."""
    worked, _ = _worked(world, Action("pick", color))
    return worked and _blocks_a_missing_brick(world, color)


# What each law claims beyond its action's own outcome, by statement prefix.
DEEPER: dict[str, Callable[[World, str], bool]] = {
    "Insert a brick only after": _insert_law_holds,
    "Do not pick a brick off the table": _pick_early_law_holds,
    "Take out a brick that went in": _removal_law_holds,
}


def _deeper(law: Mapping[str, Any]) -> Callable[[World, str], bool] | None:
    return next(
        (check for prefix, check in DEEPER.items() if law["statement"].startswith(prefix)), None
    )


def _actions(world: World) -> list[Action]:
    """The candidates, and what a careless planner might name besides."""
    extra = [Action(kind, c) for c in world.board.colors for kind in ("pick", "insert", "reorient")]
    return [*candidates(world), *extra]


def _states(difficulty: str, seed: int) -> list[World]:
    rng = random.Random(seed)
    world = start(generate(seed, difficulty))
    seen = [_copy(world)]
    for _ in range(WALK):
        options = candidates(world)
        action = rng.choice([a for a in options if a.type != "done"] or options)
        if step(world, action, PHYSICS).finished:
            break
        seen.append(_copy(world))
    return seen


def test_the_laws_are_valid_principles_for_the_service() -> None:
    transfer = Transfer.model_validate({"principles": LAWS})
    assert len(transfer.principles) == len(LAWS) >= 10
    for law in transfer.principles:
        compile_predicate(law.when)
        assert law.expect in ("failure", "success")
        assert law.confidence == 1.0
        assert law.pinned


@pytest.mark.parametrize("difficulty", list(DIFFICULTIES))
def test_every_law_holds_in_every_reachable_state_it_matches(difficulty: str) -> None:
    laws = [(law, compile_predicate(law["when"]), _deeper(law)) for law in LAWS]
    matched: Counter[str] = Counter()
    for board in range(BOARDS[difficulty]):
        for world in _states(difficulty, 7_000 + board):
            for action in _actions(world):
                state = symbolic_state(world, action)
                worked: bool | None = None
                for law, matches, deeper in laws:
                    if action.type not in law["actions"] or not matches(state):
                        continue
                    matched[law["statement"]] += 1
                    if deeper is not None:
                        assert deeper(world, action.color), (law["statement"], state)
                        continue
                    if worked is None:
                        worked, _ = _worked(world, action)
                    assert worked == (law["expect"] == "success"), (law["statement"], state)
    # Every law was put to the test, not vacuously true.
    assert {law["statement"] for law in LAWS} <= set(matched), set(matched)
