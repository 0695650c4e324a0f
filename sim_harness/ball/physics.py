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


def _box_xml(box: Box, name: str, z0_mm: float = 0.0, extra: str = "") -> str:
    half = ((box.x1 - box.x0) / 2000, (box.y1 - box.y0) / 2000, box.height_mm / 2000)
    centre = (
        (box.x0 + box.x1) / 2000,
        (box.y0 + box.y1) / 2000,
        (z0_mm + box.height_mm / 2) / 1000,
    )
    return (
        f'<geom name="{name}" type="box" size="{half[0]} {half[1]} {half[2]}" '
        f'pos="{centre[0]} {centre[1]} {centre[2]}" {extra}/>'
    )


RAMP_MM = 60.0  # the bottom block's upper edge is bevelled: a ramp this long leads onto it


def _ramp_xml() -> str:
    """A thin plank from the table up to the bottom block's top along its upper edge (the
    side a ball comes from): a ball rolling at it fast enough rolls up onto the block."""
    rise, thickness = BOTTOM.height_mm / 1000, 0.004
    run = RAMP_MM / 1000
    angle = math.atan2(rise, run)
    half = ((BOTTOM.x1 - BOTTOM.x0) / 2000, math.hypot(run, rise) / 2, thickness / 2)
    y = BOTTOM.y0 / 1000 - run / 2 + math.sin(angle) * thickness / 2
    z = rise / 2 - math.cos(angle) * thickness / 2
    return (
        f'<geom name="ramp" type="box" size="{half[0]} {half[1]} {half[2]}" '
        f'pos="{(BOTTOM.x0 + BOTTOM.x1) / 2000} {y} {z}" euler="{math.degrees(angle)} 0 0"/>'
    )


def scene_xml(ball: Ball) -> str:
    r = BALL_RADIUS_MM / 1000
    t = TABLE_MM / 2000
    # The bottom block's top is a soft pad, set in from its edges: it wins its contacts with
    # the ball (priority 2), so a ball that climbs the block stops there. Against everything
    # else the ball's own physics decide (priority 1): its friction, its bounce.
    obstacles = [
        _box_xml(box, f"obstacle{i}", BRIDGE_Z0_MM if box is BRIDGE else 0.0)
        for i, box in enumerate(OBSTACLES)
    ]
    inset = 15.0
    pad = Box("pad", BOTTOM.x0 + inset, BOTTOM.y0 + inset, BOTTOM.x1 - inset, BOTTOM.y1 - inset, 1)
    soft = 'priority="2" friction="1 0.05 0.05" solref="0.02 1"'
    obstacles += [_box_xml(pad, "pad", BOTTOM.height_mm, soft), _ramp_xml()]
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
        self._ball_geom = self.model.geom("ball").id
        self._obstacles = {self.model.geom(f"obstacle{i}").id for i in range(len(OBSTACLES))}
        self._obstacles.add(self.model.geom("ramp").id)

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

    def _ball_touches_obstacle(self) -> bool:
        for i in range(self.data.ncon):
            pair = {int(self.data.contact[i].geom1), int(self.data.contact[i].geom2)}
            if self._ball_geom in pair and pair & self._obstacles:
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
        collided = bounced = jammed = False
        px, py = start
        max_x = before[0]
        steps = int(MAX_SECONDS / TIMESTEP)
        for n in range(steps):
            t = n * TIMESTEP
            if t <= stroke_seconds and not (collided or jammed):
                along = min(length, speed_mm_s * t)
                px, py = start[0] + direction[0] * along, start[1] + direction[1] * along
                # MuJoCo does not collide a mocap body with the (static) obstacles, so the
                # arm's contact is read from the footprints; on contact it stops and lifts.
                collided = any(box.distance(px, py) < PUSHER_RADIUS_MM for box in OBSTACLES)
                self.data.mocap_pos[0] = (px / 1000, py / 1000, PUSHER_Z)
            if t > stroke_seconds or collided or jammed:
                self.data.mocap_pos[0] = (0.5, 0.5, 1.0)  # retracted
            mujoco.mj_step(self.model, self.data)
            touching = self._ball_touches_obstacle()
            bounced |= touching
            if touching and not jammed and t <= stroke_seconds:
                # The arm's force limit: pressing the ball against an obstacle stops the stroke.
                bx, by, _ = self.ball_position()
                near = math.dist((bx, by), (px, py)) < BALL_RADIUS_MM + PUSHER_RADIUS_MM + 3
                jammed = near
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
