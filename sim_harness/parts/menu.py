"""The placements a decision offers, and the symbolic state each would act in.

A placement is written as the planner writes it, ``place(1, 2, 11, rotation=90)``: the cell
numbers the part would cover and its rotation. The menu holds every placement of the part
that lies in the window, and the near misses a planner makes: one column past the window,
or spilling past the grid's bottom or right edge (numbered on past the edge, so the cells
are not the part's shape). The state is what the camera and the part's template show: the
part, its rotation and cells, where it goes against the window, which of its cells would
land on cells already covered, by what part, showing how tall there; not the profiles.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from sim_harness.parts.shapes import ROTATIONS, Part
from sim_harness.parts.tray import (
    COLUMNS,
    ROWS,
    WINDOW,
    Cell,
    Placed,
    Tray,
    cell_at,
    cell_number,
    in_grid,
    place,
)

_PLACE = re.compile(r"place\(\s*([\d\s,]+?)\s*(?:,\s*rotation\s*=\s*(\d+))?\s*\)")


@dataclass(frozen=True)
class Plan:
    part: Part
    rotation: int
    anchor: Cell  # the template's top left cell (may lie off the grid)

    @property
    def placed(self) -> Placed:
        return place(self.part, self.rotation, self.anchor)

    @property
    def numbers(self) -> list[int]:
        return sorted(cell_number(cell) for cell in self.placed.cells)

    @property
    def text(self) -> str:
        return f"place({', '.join(map(str, self.numbers))}, rotation={self.rotation})"


def valid(tray: Tray, plan: Plan) -> bool:
    """Whether the plan's cells are all on the grid and in the window."""
    low, high = tray.window()
    return all(in_grid(cell) and low <= cell[1] <= high for cell in plan.placed.cells)


def parse(text: str, part: Part) -> Plan | None:
    """The plan a text states for ``part``, if its cells make the part at its rotation
    somewhere on the grid (else None: an invalid plan)."""
    found = _PLACE.fullmatch(text.strip())
    if found is None:
        return None
    numbers = [int(n) for n in found.group(1).replace(",", " ").split()]
    rotation = int(found.group(2) or 0)
    if rotation not in ROTATIONS or not numbers:
        return None
    cells = {cell_at(n) for n in numbers}
    if len(cells) != len(numbers) or not all(in_grid(c) for c in cells):
        return None
    first = min(cells)
    for row in range(first[0] - 1, first[0] + 1):
        for column in range(first[1] - 1, first[1] + 1):
            plan = Plan(part, rotation, (row, column))
            if set(plan.placed.cells) == cells:
                return plan
    return None


def state(tray: Tray, plan: Plan) -> dict[str, Any]:
    cells = plan.placed.cells
    grid = [cell for cell in cells if in_grid(cell)]
    covered = tray.occupied()
    shared = [cell for cell in grid if cell in covered]
    holders = [h for cell in shared for h in tray.holders(cell)]
    names = [item.name for item, _, _ in holders]
    neighbour = max(set(names), key=names.count) if names else "none"
    near = {(r + dr, c + dc) for r, c in grid for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0))}
    return {
        "action_type": "place",
        "part": plan.part.name,
        "shape": plan.part.shape,
        "part_cells": plan.part.cells,
        "rotation": plan.rotation,
        "row": min(r for r, _ in cells) + 1,
        "column": min(c for _, c in cells) + 1,
        "in_grid": len(grid) == len(cells),
        "in_window": valid(tray, plan),
        "columns_from_boundary": tray.beyond(cells),
        "shared_cells": len(shared),
        "new_cells": len(grid) - len(shared),
        "shared_region": "".join(sorted(cells[c][0] for c in shared)) or "none",
        "neighbour": neighbour,
        "neighbour_region": "".join(
            sorted(letter for item, letter, _ in holders if item.name == neighbour and letter)
        )
        or "none",
        "neighbour_height": max((tray.height(c) for c in shared), default=0),
        "shared_floor_taken": any(tray.floor_taken(c) for c in shared),
        "touching": len((near - set(grid)) & covered),
    }


def plans(tray: Tray, part: Part) -> list[Plan]:
    """The menu: every placement inside the window, and the near misses."""
    low, high = tray.window()
    offered: list[Plan] = []
    for rotation in ROTATIONS:
        for row in range(-1, ROWS):
            for column in range(low - 2, high + 2):
                plan = Plan(part, rotation, (row, column))
                cells = plan.placed.cells
                rows = [r for r, _ in cells]
                columns = [c for _, c in cells]
                if min(rows) < 0 or min(columns) < 0 or max(rows) > ROWS:
                    continue  # nobody numbers cells before the first row or column
                if max(columns) > COLUMNS or (max(rows) == ROWS and max(columns) == COLUMNS):
                    continue
                off = max(rows) == ROWS or max(columns) == COLUMNS
                near = tray.beyond(cells) <= WINDOW + 1
                if valid(tray, plan) or (near and (off or tray.beyond(cells) == WINDOW + 1)):
                    offered.append(plan)
    return offered


def candidates(tray: Tray, part: Part) -> list[tuple[str, dict[str, Any], None]]:
    return [(plan.text, state(tray, plan), None) for plan in plans(tray, part)]
