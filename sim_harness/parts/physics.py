"""The placement check in MuJoCo: the part is lowered into the tray from above, millimetre by
millimetre, and released at the floor; it has been placed safely when it met nothing on the
way down and came to rest flat where it was put.

Every cell a part fills is one box geom (its height band of the cell, shrunk 1 mm so that
neighbours do not touch); the parts already in the tray are static, the new one a free body.
Lengths are in metres in the model, millimetres here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from sim_harness.parts.shapes import LEVEL_MM
from sim_harness.parts.tray import COLUMNS, ROWS, Cell, Placed

CELL_MM = 40.0
SHRINK_MM = 1.0  # each voxel box is this much smaller on every side than its cell
WALL_MM = 40.0  # the tray's walls stand this tall
START_MM = 40.0  # how high above its rest the part starts down
STEP_MM = 1.0  # the lowering step
TOLERANCE_MM = 0.5  # a deeper penetration is a collision
SETTLE_STEPS = 150  # 0.3 s at 2 ms
TIMESTEP = 0.002
MAX_TILT_DEG = 2.0  # flatter than this is flat
MAX_SHIFT_MM = 2.0  # and it stays within this of where it was put


@dataclass(frozen=True)
class Placement:
    """What the check found."""

    safe: bool
    tag: str | None  # "collision" (it met something on the way down), "not_flat", or None
    blocked_at_mm: float  # how far above its rest it stopped (0: it got down)
    tilt_deg: float
    shift_mm: float


def _box(cell: Cell, band: tuple[int, int], name: str) -> str:
    row, column = cell
    half_xy = CELL_MM / 2 - SHRINK_MM
    half_z = (band[1] - band[0]) * LEVEL_MM / 2 - SHRINK_MM / 2
    x, y = (column + 0.5) * CELL_MM, (row + 0.5) * CELL_MM
    z = (band[0] + band[1]) * LEVEL_MM / 2
    return (
        f'<geom name="{name}" type="box" size="{half_xy / 1000} {half_xy / 1000} '
        f'{half_z / 1000}" pos="{x / 1000} {y / 1000} {z / 1000}"/>'
    )


def _tray() -> str:
    width, depth, t = COLUMNS * CELL_MM / 1000, ROWS * CELL_MM / 1000, 0.005
    h = WALL_MM / 2000
    walls = [
        (width / 2, -t, width / 2 + 2 * t, t),
        (width / 2, depth + t, width / 2 + 2 * t, t),
        (-t, depth / 2, t, depth / 2),
        (width + t, depth / 2, t, depth / 2),
    ]
    floor = (
        f'<geom name="floor" type="box" size="{width / 2 + 0.02} {depth / 2 + 0.02} 0.005" '
        f'pos="{width / 2} {depth / 2} -0.005"/>'
    )
    return floor + "".join(
        f'<geom name="wall{i}" type="box" size="{sx} {sy} {h}" pos="{x} {y} {h}"/>'
        for i, (x, y, sx, sy) in enumerate(walls)
    )


def scene_xml(placed: Iterable[Placed], new: Placed) -> str:
    still = "".join(
        _box(cell, band, f"placed{i}_{j}")
        for i, item in enumerate(placed)
        for j, (cell, (_, band)) in enumerate(item.cells.items())
    )
    moving = "".join(
        _box(cell, band, f"part{j}") for j, (cell, (_, band)) in enumerate(new.cells.items())
    )
    return f"""
<mujoco model="parts-organization">
  <option timestep="{TIMESTEP}" gravity="0 0 -9.81"/>
  <default><geom friction="0.8 0.01 0.001" density="1200"/></default>
  <worldbody>
    {_tray()}{still}
    <body name="part" pos="0 0 {START_MM / 1000}"><freejoint/>{moving}</body>
  </worldbody>
</mujoco>
"""


def _deepest(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> float:
    """The deepest penetration (mm) of the part into a placed part or a wall (the floor it
    rests on does not count), 0 if none."""
    floor = model.geom("floor").id
    deepest = 0.0
    for i in range(data.ncon):
        contact = data.contact[i]
        geoms = {int(contact.geom1), int(contact.geom2)}
        bodies = {int(model.geom_bodyid[g]) for g in geoms}
        if body in bodies and len(bodies) == 2 and floor not in geoms:
            deepest = max(deepest, -float(contact.dist) * 1000)
    return deepest


def check(placed: Sequence[Placed], new: Placed) -> Placement:
    """Lower ``new`` into a tray holding ``placed`` and let it settle."""
    model = mujoco.MjModel.from_xml_string(scene_xml(placed, new))
    data = mujoco.MjData(model)
    body = model.body("part").id
    rest = TOLERANCE_MM / 1000  # released just clear of the floor
    height = START_MM
    while height > 0:
        height = max(0.0, height - STEP_MM)
        data.qpos[:7] = (0.0, 0.0, rest + height / 1000, 1.0, 0.0, 0.0, 0.0)
        mujoco.mj_forward(model, data)
        if _deepest(model, data, body) > TOLERANCE_MM:
            # The gripper stops on contact: the part sits on whatever it met.
            return Placement(False, "collision", height + STEP_MM, 0.0, 0.0)
    data.qvel[:] = 0.0
    for _ in range(SETTLE_STEPS):
        mujoco.mj_step(model, data)
    z_axis = float(data.xmat[body][8])
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, z_axis))))
    shift = float(np.linalg.norm(data.qpos[:3])) * 1000  # from its rest on the floor
    if _deepest(model, data, body) > TOLERANCE_MM:
        return Placement(False, "collision", 0.0, tilt, shift)
    flat = tilt <= MAX_TILT_DEG and shift <= MAX_SHIFT_MM
    return Placement(flat, None if flat else "not_flat", 0.0, tilt, shift)
