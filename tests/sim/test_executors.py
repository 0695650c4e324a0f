"""The MuJoCo executor and the symbolic one give identical outcomes, action by action."""

from __future__ import annotations

import itertools
import random

from sim_harness.bricks.generator import DIFFICULTIES, generate
from sim_harness.bricks.physical import MujocoPhysics
from sim_harness.bricks.symbolic import SymbolicPhysics
from sim_harness.bricks.world import Action, start, step
from sim_harness.planners.oracle import Oracle

SEEDS_PER_LEVEL = 25


def test_both_executors_agree_on_every_action() -> None:
    symbolic, physical, oracle = SymbolicPhysics(), MujocoPhysics(), Oracle()
    compared = {"in": 0, "blocked": 0, "unseated": 0}
    for difficulty, seed in itertools.product(DIFFICULTIES, range(SEEDS_PER_LEVEL)):
        episode = generate(seed, difficulty)
        rng = random.Random(seed)
        one, two = start(episode), start(episode)
        while True:
            if rng.random() < 0.4:
                action = oracle.act(one)
            elif one.held is not None and rng.random() < 0.9:
                kind = rng.choice(["insert", "insert", "reorient", "putdown"])
                action = Action(kind, one.held)  # type: ignore[arg-type]
            else:  # any brick, in any order; now and then a wrong one (an error code)
                kind = "pick" if rng.random() < 0.9 else rng.choice(["insert", "reorient"])
                action = Action(kind, rng.choice(episode.board.colors))  # type: ignore[arg-type]
            if action.type == "insert" and one.held == action.color and one.fits(action.color):
                compared[symbolic.insert(one, action.color)] += 1
            first, second = step(one, action, symbolic), step(two, action, physical)
            assert (first.error_code, first.progress, first.fail_tag) == (
                second.error_code,
                second.progress,
                second.fail_tag,
            ), (difficulty, seed, action.text, sorted(one.inserted))
            assert (one.inserted, one.held, one.lying) == (two.inserted, two.held, two.lying)
            if first.finished:
                break
    # The comparison covered every kind of insert, not just the easy ones.
    assert all(count > 0 for count in compared.values()), compared


def test_insert_and_removal_agree_on_random_partial_boards() -> None:
    """Hundreds of direct probes: every missing brick into a random stable partial board, and
    every brick in it lifted out."""
    symbolic, physical = SymbolicPhysics(), MujocoPhysics()
    seen = {"in": 0, "blocked": 0, "unseated": 0, "stuck": 0, "free": 0}
    for difficulty, seed in itertools.product(DIFFICULTIES, range(30)):
        episode = generate(seed, difficulty)
        board = episode.board
        rng = random.Random(seed)
        for _ in range(4):
            placed = set(rng.sample(board.colors, rng.randint(0, len(board.colors) - 1)))
            if not all(board.seats(c, placed - {c}) for c in placed):
                continue
            world = start(episode)
            world.inserted = placed
            for color in board.colors:
                if color in placed:
                    expected = symbolic.removable(world, color)
                    assert physical.removable(world, color) == expected, (seed, color, placed)
                    seen["free" if expected else "stuck"] += 1
                else:
                    outcome = symbolic.insert(world, color)
                    assert physical.insert(world, color) == outcome, (seed, color, placed)
                    seen[outcome] += 1
    assert min(seen.values()) >= 10, seen
