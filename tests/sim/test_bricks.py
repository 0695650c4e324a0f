"""The brick world: the generator, the rules of an action, and the oracle."""

from __future__ import annotations

import pytest

from sim_harness.bricks.board import boxes
from sim_harness.bricks.generator import DIFFICULTIES, generate
from sim_harness.bricks.symbolic import SymbolicPhysics
from sim_harness.bricks.world import Action, World, start, step, symbolic_state
from sim_harness.planners.oracle import Oracle, label

SEEDS = range(60)


def _play(world: World, actions: list[Action]) -> list[tuple[int, bool, str | None]]:
    physics = SymbolicPhysics()
    return [
        (o.error_code, o.progress, o.fail_tag) for o in (step(world, a, physics) for a in actions)
    ]


@pytest.mark.parametrize("difficulty", list(DIFFICULTIES))
def test_boards_are_seeded_sized_and_acyclic(difficulty: str) -> None:
    low, high = DIFFICULTIES[difficulty]
    for seed in SEEDS:
        episode = generate(seed, difficulty)
        again = generate(seed, difficulty)
        board = episode.board
        assert [b.voxels for b in board.bricks] == [b.voxels for b in again.board.bricks]
        assert (episode.inserted, episode.lying) == (again.inserted, again.lying)
        assert low <= len(board.bricks) <= high
        assert len(board.order()) == len(board.bricks)  # a topological order exists
        voxels = [v for b in board.bricks for v in b.voxels]
        assert len(voxels) == len(set(voxels))  # no two bricks share a voxel
        assert all(z >= board.slab for _, _, z in voxels)
        # 1 to n-1 bricks start in the board, each resting; half the rest lie on their side.
        assert 1 <= len(episode.inserted) <= len(board.bricks) - 1
        assert all(board.seats(c, episode.inserted - {c}) for c in episode.inserted)
        rest = len(board.bricks) - len(episode.inserted)
        assert len(episode.lying) == rest // 2
        assert not episode.lying & episode.inserted
        # Box merging keeps every voxel exactly once.
        merged = sum(
            (x1 - x0) * (y1 - y0) * (z1 - z0)
            for b in board.bricks
            for (x0, y0, z0), (x1, y1, z1) in boxes(b.voxels)
        )
        assert merged == len(voxels)


def test_the_generator_makes_every_kind_of_brick() -> None:
    kinds = {b.kind for s in SEEDS for b in generate(s, "hard").board.bricks}
    assert kinds == {"beam", "L", "nail"}


@pytest.mark.parametrize("difficulty", list(DIFFICULTIES))
def test_the_oracle_solves_every_board_within_its_step_limit(difficulty: str) -> None:
    oracle = Oracle()
    physics = SymbolicPhysics()
    for seed in range(100):
        world = start(generate(seed, difficulty))
        while True:
            outcome = step(world, oracle.act(world), physics)
            if outcome.finished:
                break
        assert outcome.success, (difficulty, seed, world.history)


def _blocked_episode() -> tuple[World, str, str]:
    """A world where some brick in the board sits above a missing one."""
    for seed in SEEDS:
        episode = generate(seed, "medium")
        board = episode.board
        for under in board.colors:
            over = [c for c in board.colors if under in board.before[c] and c != under]
            if under not in episode.inserted and over:
                world = start(episode)
                world.inserted = {over[0], *board.before[over[0]] - {under}}
                world.inserted = {c for c in world.inserted if board.seats(c, world.inserted - {c})}
                if over[0] in world.inserted and board.above(under, world.inserted):
                    world.lying.discard(under)
                    return world, under, over[0]
    raise AssertionError("no blocked board among the seeds")


def test_error_codes_and_no_progress() -> None:
    world, under, over = _blocked_episode()
    blocker = sorted(world.board.above(under, world.inserted))[0]
    results = _play(
        world,
        [
            Action("insert", under),  # not holding it: -1
            Action("pick", under),
            Action("pick", under),  # already in hand: -2
            Action("pick", over),  # hand full: -1
            Action("reorient", under),  # upright already: -2
            Action("insert", under),  # blocked: no progress, still in hand
        ],
    )
    assert results == [
        (-1, False, "not_holding"),
        (0, True, None),
        (-2, False, "already_held"),
        (-1, False, "hand_full"),
        (-2, False, "already_oriented"),
        (0, False, "no_progress"),
    ]
    assert world.held == under
    state = symbolic_state(world, Action("insert", under))
    assert blocker in state["target_blocked_by_colors"]
    assert state["holding_signature"] == world.board.brick(under).signature


def test_a_lying_brick_must_be_reoriented_and_done_early_fails() -> None:
    for seed in SEEDS:
        episode = generate(seed, "medium")
        ready = [
            c
            for c in episode.lying
            if episode.board.brick(c).kind != "nail"
            and label(start(episode), c) == "BAD_D"
            and episode.board.before[c] <= episode.inserted
            and not episode.board.above(c, episode.inserted)
        ]
        if ready:
            break
    world = start(episode)
    color = ready[0]
    results = _play(
        world,
        [
            Action("pick", color),
            Action("insert", color),
            Action("reorient", color),
            Action("insert", color),
        ],
    )
    assert results[1] == (0, False, "no_progress")
    assert results[2] == (0, True, None)
    assert results[3] == (0, True, None)
    assert color in world.inserted
    outcome = step(world, Action("done"), SymbolicPhysics())
    assert outcome.finished
    assert outcome.success == world.solved


def test_parsing_actions() -> None:
    assert Action.parse("pick up red") == Action("pick", "red")
    assert Action.parse(" Put Down blue ") == Action("putdown", "blue")
    assert Action.parse("done").text == "done"
    with pytest.raises(ValueError, match="not an action"):
        Action.parse("fly away")
