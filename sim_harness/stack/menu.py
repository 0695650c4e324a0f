"""The placements a decision offers, and the symbolic state each would act in.

A placement is the next stone and where its footprint's middle goes on the tower's top: on
the top stone's middle, or offset along x by ``OFFSETS_MM``. The state holds what the cameras
show: the stone's name parts, the layer, the stone underneath (its surface, shape, what its
top offers and how much of it), how far the tower's top is off level, and the offset (in mm
and as a share of the support's half width). Where a stone's mass sits and how its top
really slopes are not in it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sim_harness.stack.stones import Stone

OFFSETS_MM = (0, 15, 30)
TABLE_TOP_AREA_CM2 = 900.0


def action_text(item: Stone, offset_mm: int) -> str:
    return f'stack("{item.name}", {offset_mm})'


def state_of(
    item: Stone,
    offset_mm: int,
    tower: Sequence[Stone],
    tilt_deg: float,
) -> dict[str, Any]:
    """The state placing ``item`` on ``tower`` (bottom first) with this offset acts in."""
    support = tower[-1] if tower else None
    state: dict[str, Any] = {
        "action_type": "stack",
        "surface": item.surface,
        "shape": item.cross_section,
        "size": item.size,
        "orientation": item.orientation,
        "layer": len(tower) + 1,
        "offset_mm": offset_mm,
        "support_surface": "table" if support is None else support.surface,
        "support_shape": "table" if support is None else support.cross_section,
        "support_top": "flat" if support is None else support.top,
        "support_top_area_cm2": TABLE_TOP_AREA_CM2 if support is None else support.top_area_cm2,
        "offset_share": 0.0 if support is None else round(offset_mm / support.half_width, 2),
        "tower_tilt_deg": round(tilt_deg),
    }
    return state


Candidate = tuple[str, dict[str, Any], None]


def candidates(
    remaining: Sequence[Stone], tower: Sequence[Stone], tilt_deg: float
) -> list[tuple[Candidate, tuple[Stone, int]]]:
    """Every placement offered: each stone still on the table at each offset (the base only
    at the table's mark)."""
    offsets = OFFSETS_MM if tower else (0,)
    found = []
    for item in remaining:
        for offset in offsets:
            state = state_of(item, offset, tower, tilt_deg)
            found.append(((action_text(item, offset), state, None), (item, offset)))
    return found
