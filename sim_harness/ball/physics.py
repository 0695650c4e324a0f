"""MuJoCo physics of one push: a kinematic pusher sweeps a segment at constant speed, the ball
answers through contact dynamics and rolls on until it stops (or the sim time runs out).

The world is in metres: x = image x / 1000, y = image y / 1000, z up from the table top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from sim_harness.ball.scene import (
    BALL_RADIUS_MM,
    BOTTOM,
    BRIDGE,
    BRIDGE_Z0_MM,
    OBSTACLES,
    PUSHER_RADIUS_MM,
    TABLE_MM,
    Ball,
    Box,
)


TIMESTEP = 0.002
MAX_SECONDS = 6.0  # per push, stroke included
REST_SPEED = 0.004  # m/s: below this (after the stroke) the ball counts as stopped
PUSHER_Z = 0.05  # centre height of the pusher's cylinder (10 to 90 mm)


def _box_xml(box: Box, index: int, extra: str) -> str:
    z0 = BRIDGE_Z0_MM if box is BRIDGE else 0.0
    half = (
        (box.x1 - box.x0) / 2000,
        (box.y1 - box.y0) / 2000,
        box.height_mm / 2000,
    )
    centre = ((box.x0 + box.x1) / 2000, (box.y0 + box.y1) / 2000, (z0 + box.height_mm / 2) / 1000)
    return (
        f'<geom name="obstacle{index}" type="box" size="{half[0]} {half[1]} {half[2]}" '
        f'pos="{centre[0]} {centre[1]} {centre[2]}" {extra}/>'
    )


def scene_xml(ball: Ball) -> str:
    r = BALL_RADIUS_MM / 1000
    t = TABLE_MM / 2000
    # The bottom block's soft top wins its contacts with the ball (priority 2): a ball that
    # climbs it stops there. Against everything else the ball's own physics decide (priority
    # 1): its friction, its bounce.
    obstacles = [
        _box_xml(
            box,
            i,
            'priority="2" friction="1 0.05 0.05" solref="0.02 1"' if box is BOTTOM else "",
        )
        for i, box in enumerate(OBSTACLES)
    ]
    friction = " ".join(str(f) for f in ball.friction)
    solref = " ".join(str(s) for s in ball.solref)
    return f"""
<mujoco model="ball-navigation">
  <option timestep="{TIMESTEP}" gravity="0 0 -9.81"/>
  <default><geom condim="6" friction="0.5 0 0"/></default>
  <worldbody>
    <geom name="table" type="box" size="{t} {t} 0.02" pos="{t} {t} -0.02"/>
    {"".join(obstacles)}
    <body name="pusher" mocap="true" pos="0.5 0.5 1">
      <geom name="pusher" type="cylinder" size="{PUSHER_RADIUS_MM / 1000} 0.04"/>
    </body>
    <body name="ball" pos="0.1 0.1 {r}">
      <freejoint/>
      <geom name="ball" type="sphere" size="{r}" mass="{ball.mass_kg}" priority="1"
            friction="{friction}" solref="{solref}"/>
    </body>
  </worldbody>
</mujoco>
"""


@dataclass(frozen=True)
class PushOutcome:
    """What one push did, in image coordinates (mm)."""

    start: tuple[float, float]  # the ball before
    end: tuple[float, float]  # the ball after
    travelled_mm: float
    collided: bool  # the pusher touched an obstacle
    bounced: bool  # the ball touched an obstacle
    off_table: bool
    stuck: bool  # at rest on top of the bottom block
    max_x: float  # how far right the ball got on the way


class Table:
    """One MuJoCo model of the table and a ball, reused push after push."""

    def __init__(self, ball: Ball) -> None:
        self.ball = ball
        self.model = mujoco.MjModel.from_xml_string(scene_xml(ball))
        self.data = mujoco.MjData(self.model)
        self._ball_qpos = self.model.jnt_qposadr[self.model.body("ball").jntadr[0]]
        self._ball_qvel = self.model.jnt_dofadr[self.model.body("ball").jntadr[0]]
        self._pusher = self.model.geom("pusher").id
        self._ball_geom = self.model.geom("ball").id
        self._obstacles = {self.model.geom(f"obstacle{i}").id for i in range(len(OBSTACLES))}

    def place(self, x: float, y: float) -> None:
        """Put the ball at rest at (x, y) mm, the pusher out of the way."""
        mujoco.mj_resetData(self.model, self.data)
        q = self._ball_qpos
        self.data.qpos[q : q + 3] = (x / 1000, y / 1000, BALL_RADIUS_MM / 1000)
        self.data.qpos[q + 3 : q + 7] = (1, 0, 0, 0)
        self.data.mocap_pos[0] = (0.5, 0.5, 1.0)
        mujoco.mj_forward(self.model, self.data)

    def ball_position(self) -> tuple[float, float, float]:
        q = self._ball_qpos
        x, y, z = self.data.qpos[q : q + 3]
        return float(x) * 1000, float(y) * 1000, float(z) * 1000

    def _ball_speed(self) -> float:
        v = self._ball_qvel
        return float(np.linalg.norm(self.data.qvel[v : v + 3]))

    def _touching(self, geom: int) -> bool:
        """Whether ``geom`` touches an obstacle now."""
        for i in range(self.data.ncon):
            pair = {int(self.data.contact[i].geom1), int(self.data.contact[i].geom2)}
            if geom in pair and pair & self._obstacles:
                return True
        return False

    def push(
        self, start: tuple[float, float], end: tuple[float, float], speed_mm_s: float
    ) -> PushOutcome:
        """Sweep the pusher from ``start`` to ``end`` (mm) at ``speed_mm_s``, then lift it and
        let the ball roll until it rests."""
        before = self.ball_position()
        length = math.dist(start, end)
        stroke_seconds = length / speed_mm_s
        direction = ((end[0] - start[0]) / length, (end[1] - start[1]) / length)
        collided = bounced = False
        max_x = before[0]
        steps = int(MAX_SECONDS / TIMESTEP)
        for n in range(steps):
            t = n * TIMESTEP
            if t <= stroke_seconds:
                along = min(length, speed_mm_s * t)
                self.data.mocap_pos[0] = (
                    (start[0] + direction[0] * along) / 1000,
                    (start[1] + direction[1] * along) / 1000,
                    PUSHER_Z,
                )
            else:
                self.data.mocap_pos[0] = (0.5, 0.5, 1.0)  # retracted
            mujoco.mj_step(self.model, self.data)
            if t <= stroke_seconds and not collided:
                collided = self._touching(self._pusher)
            if not bounced:
                bounced = self._touching(self._ball_geom)
            x, _, z = self.ball_position()
            max_x = max(max_x, x)
            if z < -20:
                break
            if t > stroke_seconds + 0.1 and n % 10 == 0 and self._ball_speed() < REST_SPEED:
                break
        x, y, z = self.ball_position()
        off = z < -5 or not (0 <= x <= TABLE_MM and 0 <= y <= TABLE_MM)
        stuck = not off and z > BALL_RADIUS_MM + 0.5 * BOTTOM.height_mm  # only it is low enough
        return PushOutcome(
            start=(before[0], before[1]),
            end=(x, y),
            travelled_mm=math.dist(before[:2], (x, y)),
            collided=collided,
            bounced=bounced,
            off_table=off,
            stuck=stuck,
            max_x=max_x,
        )
