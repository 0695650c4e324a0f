"""The pushes a decision offers, and the symbolic state each would act in.

A push is aimed at a named point of the course (the place in front of the archway, the hole,
the ways round the middle block, the target), at one of three speeds and with a short or a
full stroke. The pusher starts behind the ball, on the far side from the aim, and its end is
clipped to the 150 mm circle round its start. The state holds what the top-down camera and
the safety mask show (zone, distances, whether the way to the aim is clear, whether the
push's points are safe) and the push itself; the ball's physics are not in it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

from sim_harness.ball.scene import (
    ARCH_X0,
    ARCH_X1,
    BALL_RADIUS_MM,
    BRIDGE,
    HOLE,
    HOLE_Y0,
    HOLE_Y1,
    MIDDLE,
    OBSTACLES,
    PUSHER_RADIUS_MM,
    TARGET,
    Box,
    clearance,
)

SPEEDS = {"low": 150, "medium": 300, "high": 450}
STROKES = {"short": 50.0, "full": 150.0}
MAX_STROKE_MM = 150.0
BEHIND_MM = BALL_RADIUS_MM + PUSHER_RADIUS_MM + 5.0  # where the pusher starts
DIRECTIONS = (
    "right",
    "bottom-right",
    "bottom",
    "bottom-left",
    "left",
    "top-left",
    "top",
    "top-right",
)
AIMS = {
    "pre_archway": (230.0, HOLE[1]),
    "hole": (440.0, HOLE[1]),
    "around_top": (560.0, 260.0),
    "around_bottom": (580.0, 640.0),
    "target": TARGET,
}


@dataclass(frozen=True)
class Push:
    """A push in image coordinates (mm), as the planner states it."""

    start_direction: str
    end_direction: str
    start: tuple[float, float]
    end: tuple[float, float]
    speed: str

    @property
    def text(self) -> str:
        sx, sy = self.start
        ex, ey = self.end
        return (
            f'push("{self.start_direction}", "{self.end_direction}", '
            f'{round(sy)}, {round(sx)}, {round(ey)}, {round(ex)}, "{self.speed}")'
        )

    @property
    def speed_mm_s(self) -> int:
        return SPEEDS[self.speed]


def compass(dx: float, dy: float) -> str:
    """The nearest of the eight directions (image y grows downwards)."""
    octant = round(math.atan2(dy, dx) / (math.pi / 4)) % 8
    return DIRECTIONS[octant]


def clip(start: tuple[float, float], end: tuple[float, float]) -> tuple[float, float]:
    """The end point, pulled into the 150 mm circle round the start."""
    length = math.dist(start, end)
    if length <= MAX_STROKE_MM:
        return end
    scale = MAX_STROKE_MM / length
    return (start[0] + (end[0] - start[0]) * scale, start[1] + (end[1] - start[1]) * scale)


def zone(x: float, y: float) -> str:
    if x < ARCH_X0:
        return "B" if HOLE_Y0 <= y <= HOLE_Y1 else "A"
    if y > MIDDLE.y1 + 40 and x > ARCH_X1:
        return "danger"  # beside the bottom block
    return "C" if x < MIDDLE.x0 else "D"


def past_archway(x: float) -> bool:
    return x > ARCH_X1


def aims(x: float, y: float) -> list[str]:
    """The aim points a push from here may take."""
    if not past_archway(x):
        names = ["pre_archway", "hole"]
    elif x < MIDDLE.x0 and MIDDLE.y0 - BALL_RADIUS_MM < y < MIDDLE.y1 + BALL_RADIUS_MM:
        names = ["around_top", "around_bottom", "target"]
    else:
        names = ["target"]
    return [n for n in names if math.dist((x, y), AIMS[n]) > 40]


def _via(point: tuple[float, float], *waypoints: tuple[float, float]) -> float:
    legs = [point, *waypoints, TARGET]
    return sum(math.dist(a, b) for a, b in itertools.pairwise(legs))


def course_distance(x: float, y: float) -> float:
    """How far the ball still has to go: through the hole, round the middle block (over or
    under it, whichever is shorter from here), to the target."""
    top, bottom = AIMS["around_top"], AIMS["around_bottom"]
    if not past_archway(x):
        return _via((x, y), (ARCH_X0, HOLE[1]), AIMS["hole"], top)
    if x < MIDDLE.x1 and MIDDLE.y0 - BALL_RADIUS_MM < y < MIDDLE.y1 + BALL_RADIUS_MM:
        return min(_via((x, y), top), _via((x, y), bottom))
    return math.dist((x, y), TARGET)


def _segment_distance(a: tuple[float, float], b: tuple[float, float], box: Box) -> float:
    """Least distance from the segment a-b to a footprint, by sampling every 5 mm."""
    n = max(1, int(math.dist(a, b) / 5))
    return min(
        box.distance(a[0] + (b[0] - a[0]) * i / n, a[1] + (b[1] - a[1]) * i / n)
        for i in range(n + 1)
    )


def path_clear(ball: tuple[float, float], aim: tuple[float, float]) -> bool:
    """Whether the ball can roll straight to the aim (it passes under the bridge)."""
    return all(
        _segment_distance(ball, aim, box) > BALL_RADIUS_MM for box in OBSTACLES if box is not BRIDGE
    )


def push_for(ball: tuple[float, float], aim: str, speed: str, stroke: str) -> Push:
    x, y = ball
    ax, ay = AIMS[aim]
    length = math.dist(ball, (ax, ay))
    ux, uy = (ax - x) / length, (ay - y) / length
    start = (x - ux * BEHIND_MM, y - uy * BEHIND_MM)
    end = clip(start, (start[0] + ux * STROKES[stroke], start[1] + uy * STROKES[stroke]))
    return Push(compass(-ux, -uy), compass(ux, uy), start, end, speed)


def _mm(value: float) -> int:
    return int(round(value / 10.0) * 10)


def state_of(ball: tuple[float, float], aim: str, push: Push, stroke: str) -> dict[str, Any]:
    x, y = ball
    return {
        "action_type": "push",
        "zone": zone(x, y),
        "aim": aim,
        "end_direction": push.end_direction,
        "speed": push.speed,
        "speed_mm_s": push.speed_mm_s,
        "stroke_mm": int(STROKES[stroke]),
        "aim_distance_mm": _mm(math.dist(ball, AIMS[aim])),
        "distance_to_archway_mm": _mm(math.dist(ball, HOLE)),
        "distance_to_target_mm": _mm(math.dist(ball, TARGET)),
        "path_clear": path_clear(ball, AIMS[aim]),
        "points_safe": clearance(*push.start) > 0 and clearance(*push.end) > 0,
    }


Candidate = tuple[str, dict[str, Any], None]


def candidates(ball: tuple[float, float]) -> list[tuple[Candidate, Push]]:
    """Every push offered from here: each aim x speed x stroke, with its state."""
    found = []
    for aim in aims(*ball):
        for speed in SPEEDS:
            for stroke in STROKES:
                push = push_for(ball, aim, speed, stroke)
                found.append(((push.text, state_of(ball, aim, push, stroke), None), push))
    return found
