"""The 3 x 10 tray: cells numbered 1-30 row by row, what is placed in it, and the window of
columns a placement may use (within 3 columns of the occupied boundary)."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from sim_harness.parts.shapes import FULL, LOW, Part, Profile, footprint

ROWS, COLUMNS = 3, 10
WINDOW = 3  # columns beyond the occupied boundary a placement may reach
Cell = tuple[int, int]  # (row, column), from 0


def cell_number(cell: Cell) -> int:
    """The number the camera overlay shows (1-30); counted on past the grid's edges."""
    row, column = cell
    return row * COLUMNS + column + 1


def cell_at(number: int) -> Cell:
    row, column = divmod(number - 1, COLUMNS)
    return row, column


def in_grid(cell: Cell) -> bool:
    return 0 <= cell[0] < ROWS and 0 <= cell[1] < COLUMNS


@dataclass(frozen=True)
class Placed:
    """A part (or a fixture) in the tray: each cell with its template letter and profile."""

    name: str
    rotation: int
    cells: Mapping[Cell, tuple[str, Profile]]


def place(part: Part, rotation: int, anchor: Cell) -> Placed:
    """``part`` at ``rotation`` with its 2 x 2 template's top left cell at ``anchor``."""
    cells = {
        (anchor[0] + row, anchor[1] + column): (letter, part.profile[letter])
        for letter, (row, column) in footprint(part, rotation).items()
    }
    return Placed(part.name, rotation, cells)


def bar(name: str, cells: Iterable[int], profile: Profile) -> Placed:
    """A fixture already in the tray (the out-of-distribution start)."""
    return Placed(name, 0, {cell_at(n): ("", profile) for n in cells})


# The out-of-distribution start: cells 14-16 hold a full-height block, 23-25 a low plate.
PREPLACED = (bar("grey-block", (14, 15, 16), FULL), bar("grey-plate", (23, 24, 25), LOW))


@dataclass
class Tray:
    placed: list[Placed] = field(default_factory=list)

    def occupied(self) -> set[Cell]:
        return {cell for item in self.placed for cell in item.cells}

    def boundary(self) -> tuple[int, int] | None:
        """The occupied columns' span (None: an empty tray)."""
        columns = [cell[1] for cell in self.occupied()]
        return (min(columns), max(columns)) if columns else None

    def window(self) -> tuple[int, int]:
        """The columns a placement may use: from the left wall of an empty tray, else within
        ``WINDOW`` of the occupied span."""
        span = self.boundary()
        if span is None:
            return 0, WINDOW
        return max(0, span[0] - WINDOW), min(COLUMNS - 1, span[1] + WINDOW)

    def beyond(self, cells: Iterable[Cell]) -> int:
        """How many columns the cells reach past the occupied span (0 inside it)."""
        span = self.boundary() or (0, 0)
        columns = [cell[1] for cell in cells]
        return max(0, span[0] - min(columns), max(columns) - span[1])

    def holders(self, cell: Cell) -> list[tuple[Placed, str, Profile]]:
        return [(item, *item.cells[cell]) for item in self.placed if cell in item.cells]

    def height(self, cell: Cell) -> int:
        """How tall the cell looks from above, in levels (0: empty)."""
        return max((profile[1] for _, _, profile in self.holders(cell)), default=0)

    def floor_taken(self, cell: Cell) -> bool:
        return any(profile[0] == 0 for _, _, profile in self.holders(cell))
