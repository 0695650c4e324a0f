"""The oracle: it reads the hidden dependency graph and solves a board in few steps.

Each brick is in one of the original task's labels: DONE, READY (it can go in now), BAD_B
(it is in but blocks a missing one: take it out), BAD_D (lying: reorient it), BLOCKED_P (a
brick it needs is missing) or BLOCKED_S (a brick above it is already in).
"""

from __future__ import annotations

from sim_harness.bricks.world import Action, World


def settled(world: World, color: str, _seen: frozenset[str] = frozenset()) -> bool:
    """In, and so is everything that must be in before it, all the way down."""
    if color not in world.inserted or color in _seen:
        return False
    return all(settled(world, c, _seen | {color}) for c in world.board.before[color])


def label(world: World, color: str) -> str:
    board, inserted = world.board, world.inserted
    if color in inserted:
        return "DONE" if settled(world, color) else "BAD_B"
    if not world.fits(color):
        return "BAD_D"
    if not all(settled(world, c) for c in board.before[color]):
        return "BLOCKED_P"
    if board.above(color, inserted):
        return "BLOCKED_S"
    return "READY"


def _ready(world: World, color: str) -> bool:
    board, inserted = world.board, world.inserted
    return (
        color not in inserted
        and all(settled(world, c) for c in board.before[color])
        and not board.above(color, inserted)
        and board.seats(color, inserted)
    )


class Oracle:
    name = "oracle"

    def act(self, world: World) -> Action:
        board, inserted = world.board, world.inserted
        if world.held is not None:
            held = world.held
            if not world.fits(held):
                return Action("reorient", held)
            return Action("insert", held) if _ready(world, held) else Action("putdown", held)
        missing = [c for c in board.colors if c not in inserted]
        if not missing:
            return Action("done")
        ready = [c for c in missing if _ready(world, c)]
        if ready:
            return Action("pick", ready[0])
        bad = sorted(c for c in inserted if not settled(world, c))
        if not bad:
            blocked = [c for c in missing if board.above(c, inserted)]
            bad = sorted(board.above(blocked[0], inserted))
        target = bad[0]
        while above := sorted(board.above(target, inserted)):
            target = above[0]  # what rests on it has to come out first
        return Action("pick", target)
