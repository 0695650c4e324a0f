"""The six parts: 2 x 2 templates, their rotations, and the height profile of each cell.

A part's template cells are ``a`` (top left), ``b`` (top right), ``c`` (bottom left) and ``d``
(bottom right). A rotation turns the template counterclockwise in steps of 90 degrees; a
cell keeps its letter wherever it lands, so "the [a,c] region" means the same physical part
of the piece at every rotation. Within a cell a part fills a band of heights (its profile):
the whole cell, a low foot, or a high overhang with nothing under it. The profiles are the
hidden geometry: the camera sees a part's cells and how tall it stands in each, not what is
under an overhang.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

LEVEL_MM = 10.0  # one height level
Profile = tuple[int, int]  # the levels a cell fills, [bottom, top)
FULL: Profile = (0, 3)
LOW: Profile = (0, 1)  # a foot on the floor
HIGH: Profile = (2, 3)  # an overhang, clear of the floor by two levels
ROTATIONS = (0, 90, 180, 270)
TEMPLATE = {"a": (0, 0), "b": (0, 1), "c": (1, 0), "d": (1, 1)}  # (row, column)


@dataclass(frozen=True)
class Part:
    name: str  # colour-shape, as the paper names them
    shape: str
    profile: Mapping[str, Profile]  # template cell -> the heights it fills

    @property
    def cells(self) -> int:
        return len(self.profile)


def _turn(position: tuple[int, int], rotation: int) -> tuple[int, int]:
    """Where a template position goes when the template turns ``rotation`` degrees CCW."""
    row, column = position
    for _ in range(rotation // 90 % 4):
        row, column = 1 - column, row
    return row, column


def footprint(part: Part, rotation: int) -> dict[str, tuple[int, int]]:
    """Each of the part's template cells, at ``rotation``, as (row, column) in its 2 x 2."""
    if rotation not in ROTATIONS:
        raise ValueError(f"rotation {rotation} is not one of {ROTATIONS}")
    return {letter: _turn(TEMPLATE[letter], rotation) for letter in part.profile}


PARTS = {
    part.name: part
    for part in (
        # The U's mass is in [b,d]; [a,c] is the opening, only a low floor.
        Part("black-U", "U", {"a": LOW, "b": FULL, "c": LOW, "d": FULL}),
        # The white U's [a,c] arms are raised: an overhang that can reach over a low foot.
        Part("white-U", "U", {"a": HIGH, "b": FULL, "c": HIGH, "d": FULL}),
        Part("red-L", "L", {"a": FULL, "c": FULL, "d": LOW}),
        Part("red-q", "q", {"a": FULL, "c": FULL, "d": LOW}),
        Part("white-q", "q", {"a": FULL, "c": FULL, "d": HIGH}),
        Part("black-I", "I", {"a": LOW, "c": LOW}),  # a flat plate
    )
}
# The order the parts come in, every episode (the paper's parts arrive in a fixed order).
ORDER = ("red-L", "black-U", "white-U", "red-q", "black-I", "white-q")
# Overhang cells: each can sit over at most one foot of another part, so no packing covers
# fewer than all the parts' cells less these.
OVERHANG_CELLS = sum(
    1 for name in ORDER for profile in PARTS[name].profile.values() if profile == HIGH
)
