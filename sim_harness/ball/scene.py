"""The ball-navigation table: its layout in image coordinates and its balls.

The top-down camera's image spans the 1 m table, so one image unit (0-1000, x to the right, y
down) is one millimetre. Obstacles are axis-aligned boxes given by their footprint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TABLE_MM = 1000.0
BALL_RADIUS_MM = 30.0
PUSHER_RADIUS_MM = 15.0
# How far the safety mask grows every obstacle (and shrinks the table) before a push's start
# and end points are checked against it.
SAFETY_MARGIN_MM = 15.0


@dataclass(frozen=True)
class Box:
    """An obstacle's footprint (mm) and height."""

    name: str
    x0: float
    y0: float
    x1: float
    y1: float
    height_mm: float

    def distance(self, x: float, y: float) -> float:
        """From a point to the footprint (0 inside)."""
        dx = max(self.x0 - x, 0.0, x - self.x1)
        dy = max(self.y0 - y, 0.0, y - self.y1)
        return math.hypot(dx, dy)

    def contains(self, x: float, y: float) -> bool:
        return self.x0 <= x <= self.x1 and self.y0 <= y <= self.y1


# The archway: a wall across the table's left part with a bridge hole the ball must pass
# under (the bridge over it is part of the archway: the gripper may not enter the hole).
ARCH_X0, ARCH_X1 = 300.0, 340.0
HOLE_Y0, HOLE_Y1 = 385.0, 495.0
HOLE = (0.5 * (ARCH_X0 + ARCH_X1), 0.5 * (HOLE_Y0 + HOLE_Y1))
ARCH_ABOVE = Box("archway", ARCH_X0, 0.0, ARCH_X1, HOLE_Y0, 90.0)
ARCH_BELOW = Box("archway", ARCH_X0, HOLE_Y1, ARCH_X1, TABLE_MM, 90.0)
BRIDGE = Box("bridge", ARCH_X0, HOLE_Y0, ARCH_X1, HOLE_Y1, 20.0)  # from 75 mm up
BRIDGE_Z0_MM = 75.0
MIDDLE = Box("middle_block", 540.0, 360.0, 620.0, 580.0, 90.0)
# The bottom block is low: a ball rolling at it fast enough climbs its edge and stops on its
# soft top, out of the gripper's reach.
BOTTOM = Box("bottom_block", 420.0, 700.0, 780.0, 830.0, 12.0)
OBSTACLES = (ARCH_ABOVE, ARCH_BELOW, BRIDGE, MIDDLE, BOTTOM)
TARGET = (840.0, 440.0)
TARGET_RADIUS_MM = 70.0
# Where episodes start: left of the archway, above the hole's level.
START_X = (90.0, 230.0)
START_Y = (120.0, 300.0)


@dataclass(frozen=True)
class Ball:
    """A ball's hidden physics: sliding, torsional and rolling friction, how bouncy its
    contacts are (MuJoCo solref: time constant and damping ratio; lower damping bounces
    more) and its mass."""

    name: str
    friction: tuple[float, float, float]
    solref: tuple[float, float]
    mass_kg: float


SOCCER = Ball("soccer", (0.6, 0.005, 0.0011), (0.008, 0.35), 0.10)
TENNIS = Ball("tennis", (0.9, 0.008, 0.0025), (0.008, 0.7), 0.058)
PLASTIC = Ball("plastic", (0.35, 0.003, 0.0006), (0.008, 0.25), 0.03)
BALLS = {ball.name: ball for ball in (SOCCER, TENNIS, PLASTIC)}
IN_DISTRIBUTION = ("soccer",)


def clearance(x: float, y: float) -> float:
    """How far a point is from the nearest unsafe region (0 inside one): obstacles grown by the
    safety margin, and the table's border."""
    near = min(box.distance(x, y) for box in OBSTACLES) - SAFETY_MARGIN_MM
    edge = min(x, y, TABLE_MM - x, TABLE_MM - y) - SAFETY_MARGIN_MM
    return max(0.0, min(near, edge))
