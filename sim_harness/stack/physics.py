"""MuJoCo physics of a tower: the executor lowers a stone onto the tower's top, lets go, lets
the tower settle (bounded sim time) and reports which stones fell.

The world is in metres, the tower built at the origin. Stones not yet placed wait far off on
the table. Contacts are explicit pairs so that two surfaces slide on a friction of their own
(the geometric mean of theirs), not on MuJoCo's default (the larger one).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from sim_harness.stack.stones import (
    BALLAST_SHARE,
    DENSITY,
    FRICTION,
    PENT_TILT_DEG,
    TABLE_FRICTION,
    Stone,
    geoms_xml,
    meshes,
)

TIMESTEP = 0.002
SETTLE_SECONDS = 1.5  # per placement, at most
FINAL_SECONDS = 1.0  # the stability check after the last stone, on top of its settle
REST_SPEED = 0.005  # m/s: every stone slower than this (after 0.3 s) and the tower is at rest
MOVED_MM = 15.0  # a stone displaced more than this from where it was set down has fallen
CLEARANCE_MM = 2.0  # how far above the tower's top a stone is let go
PARK_X = 0.4  # where unplaced stones wait (m), one every PARK_STEP along x
PARK_STEP = 0.25


def _friction(a: float, b: float) -> str:
    mu = math.sqrt(a * b)
    return f"{mu:.4f} {mu:.4f} 0.005 0.0005 0.0005"


def scene_xml(stones: Sequence[Stone]) -> str:
    assets: list[str] = []
    bodies: list[str] = []
    colliding: list[tuple[str, float, int]] = [("table", TABLE_FRICTION, -1)]
    density = DENSITY * (1 - BALLAST_SHARE)
    for i, item in enumerate(stones):
        key = f"s{i}"
        for name, vertices in meshes(item, key).items():
            assets.append(
                f'<mesh name="{name}" vertex="{" ".join(f"{v:.5f}" for v in vertices)}"/>'
            )
        parts = []
        for name, spec in geoms_xml(item, key):
            if name.endswith("ballast"):
                parts.append(f'<geom name="{name}" {spec} contype="0" conaffinity="0"/>')
            else:
                parts.append(
                    f'<geom name="{name}" {spec} density="{density}" contype="0" conaffinity="0"/>'
                )
                colliding.append((name, FRICTION[item.surface], i))
        bodies.append(
            f'<body name="{key}" pos="{PARK_X + PARK_STEP * i} 0.3 0.001"><freejoint/>'
            + "".join(parts)
            + "</body>"
        )
    pairs = [
        f'<pair geom1="{a}" geom2="{b}" condim="6" friction="{_friction(fa, fb)}"/>'
        for (a, fa, ia), (b, fb, ib) in itertools.combinations(colliding, 2)
        if ia != ib
    ]
    return f"""
<mujoco model="balanced-stacking">
  <option timestep="{TIMESTEP}" gravity="0 0 -9.81" cone="elliptic" impratio="5"/>
  <asset>{"".join(assets)}</asset>
  <worldbody>
    <geom name="table" type="box" size="1.5 1.5 0.02" pos="0.5 0 -0.02" contype="0"
          conaffinity="0"/>
    {"".join(bodies)}
  </worldbody>
  <contact>{"".join(pairs)}</contact>
</mujoco>
"""


@dataclass(frozen=True)
class Placement:
    """What one placement did."""

    fallen: tuple[int, ...]  # indices of the stones that fell (the new one included)
    moved_mm: float  # the largest displacement of a stone that stayed up
    top_z_mm: float  # where the stone was let go (the tower's top under it)


class Tower:
    """One MuJoCo model of an episode's stones, placed one after another."""

    def __init__(self, stones: Sequence[Stone]) -> None:
        self.stones = list(stones)
        self.model = mujoco.MjModel.from_xml_string(scene_xml(self.stones))
        self.data = mujoco.MjData(self.model)
        self._qpos = [
            self.model.jnt_qposadr[self.model.body(f"s{i}").jntadr[0]] for i in range(len(stones))
        ]
        self._qvel = [
            self.model.jnt_dofadr[self.model.body(f"s{i}").jntadr[0]] for i in range(len(stones))
        ]
        self._body = [self.model.body(f"s{i}").id for i in range(len(stones))]
        self._table = self.model.geom("table").id
        self.placed: list[int] = []
        mujoco.mj_forward(self.model, self.data)

    def position_mm(self, index: int) -> tuple[float, float, float]:
        q = self._qpos[index]
        x, y, z = self.data.qpos[q : q + 3]
        return float(x) * 1000, float(y) * 1000, float(z) * 1000

    def _top_z(self, index: int, x: float, y: float) -> float:
        """The highest point of the tower (mm) under the new stone's footprint."""
        item = self.stones[index]
        w = item.half_width * 0.9
        d = min(w, 30.0 * item.scale)
        best = 0.0
        geomid = np.zeros(1, dtype=np.int32)
        for px, py in (
            (0, 0),
            (w, 0),
            (-w, 0),
            (0, d),
            (0, -d),
            (w, d),
            (-w, -d),
            (w, -d),
            (-w, d),
        ):
            start = np.array([(x + px) / 1000, (y + py) / 1000, 1.0])
            hit = mujoco.mj_ray(
                self.model,
                self.data,
                start,
                np.array([0.0, 0.0, -1.0]),
                None,
                1,
                self._body[index],
                geomid,
            )
            if hit >= 0:
                best = max(best, (1.0 - hit) * 1000)
        return best

    def _speeds(self) -> float:
        return max(
            float(np.linalg.norm(self.data.qvel[self._qvel[i] : self._qvel[i] + 3]))
            for i in self.placed
        )

    def _on_table(self, index: int) -> bool:
        body = self._body[index]
        for c in self.data.contact[: self.data.ncon]:
            bodies = {int(self.model.geom_bodyid[c.geom1]), int(self.model.geom_bodyid[c.geom2])}
            if body in bodies and self._table in (c.geom1, c.geom2):
                return True
        return False

    def settle(self, seconds: float) -> None:
        for n in range(int(seconds / TIMESTEP)):
            mujoco.mj_step(self.model, self.data)
            if n * TIMESTEP > 0.3 and n % 25 == 0 and self._speeds() < REST_SPEED:
                break

    def place(
        self, index: int, x_mm: float, y_mm: float, yaw_deg: float = 0.0, final: bool = False
    ) -> Placement:
        """Lower stone ``index`` onto the tower with its footprint's middle at (x, y), let go,
        let it settle, and see what fell."""
        before = {i: self.position_mm(i) for i in self.placed}
        top = self._top_z(index, x_mm, y_mm)
        q, v = self._qpos[index], self._qvel[index]
        yaw = math.radians(yaw_deg)
        self.data.qpos[q : q + 3] = (x_mm / 1000, y_mm / 1000, (top + CLEARANCE_MM) / 1000)
        self.data.qpos[q + 3 : q + 7] = (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))
        self.data.qvel[v : v + 6] = 0.0
        self.placed.append(index)
        released = self.position_mm(index)
        mujoco.mj_forward(self.model, self.data)
        self.settle(SETTLE_SECONDS + (FINAL_SECONDS if final else 0.0))
        fallen: list[int] = []
        moved = 0.0
        for i in self.placed:
            then = before.get(i, released)
            now = self.position_mm(i)
            shift = math.dist(then[:2], now[:2])
            dropped = then[2] - now[2] > 0.4 * self.stones[i].height
            if shift > MOVED_MM or dropped or (i != self.placed[0] and self._on_table(i)):
                fallen.append(i)
            else:
                moved = max(moved, shift)
        return Placement(tuple(fallen), moved, top)

    def take_back(self, index: int) -> None:
        """Return a fallen stone to its place off the tower, at rest."""
        q, v = self._qpos[index], self._qvel[index]
        self.data.qpos[q : q + 7] = (PARK_X + PARK_STEP * index, 0.3, 0.001, 1, 0, 0, 0)
        self.data.qvel[v : v + 6] = 0.0
        self.placed.remove(index)
        mujoco.mj_forward(self.model, self.data)

    def tilt_deg(self, index: int) -> float:
        """How far the top of stone ``index`` is off level, as the side camera sees it."""
        q = self._qpos[index]
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, self.data.qpos[q + 3 : q + 7])
        tx, ty = self.stones[index].top_tilt
        if self.stones[index].shape == "PENT":
            tx, ty = math.tan(math.radians(PENT_TILT_DEG)), 0.0
        normal = rotation.reshape(3, 3) @ np.array([-tx, -ty, 1.0])
        return math.degrees(math.acos(min(1.0, float(normal[2] / np.linalg.norm(normal)))))
