"""The symbolic executor: the board's voxel geometry answers what physics would."""

from __future__ import annotations

from sim_harness.bricks.world import Insertion, World


class SymbolicPhysics:
    name = "symbolic"

    def insert(self, world: World, color: str) -> Insertion:
        if world.board.above(color, world.inserted):
            return "blocked"  # it stops on contact and stays in the hand
        if not world.board.seats(color, world.inserted):
            return "unseated"  # nothing to rest on where it belongs: it is taken back
        return "in"

    def removable(self, world: World, color: str) -> bool:
        return not world.board.above(color, world.inserted)

    def sync(self, world: World) -> None:
        return None
