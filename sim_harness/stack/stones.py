"""The balance stones: their surfaces, shapes and sizes, the names the paper gives them
(``{surface}_{shape}_{size}_{orientation}``), what a camera shows of each (its top surface)
and what it hides (where its mass sits).

Lengths are in millimetres; every stone's body frame has its origin at the middle of its
footprint, on the surface it rests on, with z up.
"""

from __future__ import annotations

import math
import random
import zlib
from dataclasses import dataclass

# Sliding friction of each surface, highest first (the paper's ranking 3M > BLK > WHT > WOOD
# > PAINT). Two surfaces in contact slide on the geometric mean of theirs.
FRICTION = {"3M": 1.2, "BLK": 0.8, "WHT": 0.5, "WOOD": 0.3, "PAINT": 0.12}
SURFACES = tuple(FRICTION)
TABLE_FRICTION = 0.6
SIZES = {"S": 0.75, "M": 1.0, "L": 1.3}
# Each shape and the orientation it lies in: C compact, H a bar lying, V a bar standing.
ORIENTATION = {
    "SQR": "C",
    "HEX": "C",
    "DMND_H": "H",
    "DMND_V": "V",
    "PENT": "C",
    "OVAL": "C",
    "TREE": "H",
}
SHAPES = tuple(ORIENTATION)
# What the top of each shape offers the stone above it.
TOP = {
    "SQR": "flat",
    "HEX": "flat",
    "DMND_H": "ridge",
    "DMND_V": "flat",
    "PENT": "tilted",
    "OVAL": "curved",
    "TREE": "ridge",
}
PENT_TILT_DEG = 12.0  # the pentagon's top face slopes this much
DENSITY = 700.0  # kg/m^3, wood under tape
BALLAST_SHARE = 0.35  # of a stone's mass, in its hidden off-centre lump


@dataclass(frozen=True)
class Stone:
    surface: str
    shape: str  # a key of ORIENTATION
    size: str
    # The hidden physics: where the stone's ballast sits, as shares of its half width.
    com_shift: tuple[float, float] = (0.0, 0.0)
    top_tilt: tuple[float, float] = (0.0, 0.0)  # slope of a flat-looking top along x, y

    @property
    def orientation(self) -> str:
        return ORIENTATION[self.shape]

    @property
    def cross_section(self) -> str:
        """The shape's name without its orientation (the paper's DMND for both bars)."""
        return self.shape.split("_")[0]

    @property
    def name(self) -> str:
        return f"{self.surface}_{self.cross_section}_{self.size}_{self.orientation}"

    @property
    def scale(self) -> float:
        return SIZES[self.size]

    @property
    def half_width(self) -> float:
        """Half the footprint's extent along x (the direction placements are offset in)."""
        return _HALF_WIDTH[self.shape] * self.scale

    @property
    def height(self) -> float:
        return _HEIGHT[self.shape] * self.scale

    @property
    def top(self) -> str:
        return TOP[self.shape]

    @property
    def top_area_cm2(self) -> float:
        return top_area_cm2(self.cross_section, self.orientation, self.size)


_HALF_WIDTH = {
    "SQR": 35.0,
    "HEX": 32.0,
    "DMND_H": 65.0,
    "DMND_V": 15.0,
    "PENT": 34.0,
    "OVAL": 42.0,
    "TREE": 60.0,
}
_HEIGHT = {
    "SQR": 35.0,
    "HEX": 35.0,
    "DMND_H": 28.0,
    "DMND_V": 110.0,
    "PENT": 32.0,
    "OVAL": 54.0,
    "TREE": 18.0,
}
_TOP_AREA = {
    "SQR": 49.0,
    "HEX": 26.6,
    "DMND_H": 1.3,
    "DMND_V": 3.3,
    "PENT": 27.5,
    "OVAL": 0.0,
    "TREE": 0.0,
}


TOP_TILT_DEG = 7.0  # a flat-looking top is off level by up to this much (hidden)


def shape_key(cross_section: str, orientation: str) -> str:
    """The shape a name's parts stand for (DMND is a bar, lying or standing)."""
    return f"{cross_section}_{orientation}" if cross_section == "DMND" else cross_section


def lean_after_deg(tilt_deg: float, cross_section: str, orientation: str) -> float:
    """How far off level the tower's top will be once a stone of this shape sits on a top
    ``tilt_deg`` off level, as far as a camera can tell before it is placed: a stone laid on
    a top keeps its lean, and a top that visibly slopes (the pentagon's) adds its slope in a
    direction of its own, so the two combine as a vector whose length is, on average, about
    the hypotenuse of the two. A flat-looking top's hidden slope is not in it."""
    slope = PENT_TILT_DEG if TOP[shape_key(cross_section, orientation)] == "tilted" else 0.0
    return math.hypot(tilt_deg, slope)


def top_area_cm2(cross_section: str, orientation: str, size: str) -> float:
    """The area a stone above can rest on, as the wrist camera judges it."""
    return round(_TOP_AREA[shape_key(cross_section, orientation)] * SIZES[size] ** 2, 1)


def hidden(name: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """A stone's ballast position (shares of its half width) and its top's tilt (slope along
    x and y), fixed by its name: the same stone is the same stone in every episode."""
    rng = random.Random(zlib.crc32(name.encode()))
    shift = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))
    angle = rng.uniform(0, 2 * math.pi)
    slope = math.tan(math.radians(rng.uniform(2.0, TOP_TILT_DEG)))
    return shift, (slope * math.cos(angle), slope * math.sin(angle))


def stone(surface: str, shape: str, size: str) -> Stone:
    shift, tilt = hidden(Stone(surface, shape, size).name)
    return Stone(surface, shape, size, shift, tilt)


def _prism(
    points: list[tuple[float, float]], height: float, tilt: tuple[float, float]
) -> list[float]:
    """Vertices (m) of a prism over a footprint (mm); its top rises by ``tilt`` per mm."""
    vertices: list[float] = []
    for x, y in points:
        vertices += [x / 1000, y / 1000, 0.0]
        vertices += [x / 1000, y / 1000, (height + tilt[0] * x + tilt[1] * y) / 1000]
    return vertices


def _polygon(sides: int, radius: float, turn: float = 0.0) -> list[tuple[float, float]]:
    return [
        (
            radius * math.cos(turn + 2 * math.pi * k / sides),
            radius * math.sin(turn + 2 * math.pi * k / sides),
        )
        for k in range(sides)
    ]


def meshes(item: Stone, key: str) -> dict[str, list[float]]:
    """The convex meshes (name: vertices in m) the stone's geoms use."""
    s = item.scale
    if item.shape == "SQR":
        square = [(35 * s, 35 * s), (-35 * s, 35 * s), (-35 * s, -35 * s), (35 * s, -35 * s)]
        return {key: _prism(square, 35 * s, item.top_tilt)}
    if item.shape == "HEX":
        return {key: _prism(_polygon(6, 32 * s), 35 * s, item.top_tilt)}
    if item.shape == "PENT":
        tilt = math.tan(math.radians(PENT_TILT_DEG))
        return {key: _prism(_polygon(5, 34 * s, math.pi / 2), 32 * s, (tilt, 0.0))}
    if item.shape == "DMND_H":
        # A diamond bar lying along x on a flat: 34 wide at the foot, 40 at mid height, a
        # sharp ridge on top.
        half, h = 65 * s, 28 * s
        section = [(17 * s, 0.0), (20 * s, h / 2), (0.5 * s, h), (-0.5 * s, h), (-20 * s, h / 2)]
        section += [(-17 * s, 0.0)]
        vertices: list[float] = []
        for y, z in section:
            for x in (-half, half):
                vertices += [x / 1000, y / 1000, z / 1000]
        return {key: vertices}
    if item.shape == "DMND_V":
        # Standing on end: a narrow diamond foot, widening to the top.
        foot = [(12 * s, 0.0), (0.0, 9 * s), (-12 * s, 0.0), (0.0, -9 * s)]
        head = [(15 * s, 0.0), (0.0, 11 * s), (-15 * s, 0.0), (0.0, -11 * s)]
        vertices = []
        for x, y in foot:
            vertices += [x / 1000, y / 1000, 0.0]
        for x, y in head:
            vertices += [x / 1000, y / 1000, 110 * s / 1000]
        return {key: vertices}
    return {}


def geoms_xml(item: Stone, key: str) -> list[tuple[str, str]]:
    """(geom name, geom element) of the stone's colliding geoms, and its ballast last."""
    s = item.scale
    m = 1000.0
    found: list[tuple[str, str]] = []
    if item.shape in ("SQR", "HEX", "PENT", "DMND_H", "DMND_V"):
        found.append((f"{key}_g0", f'type="mesh" mesh="{key}"'))
    elif item.shape == "OVAL":
        # Stable alone (its underside curves wider than its centre of mass is high), but a
        # stone on top lifts the centre of mass past that and the egg rolls over.
        a, b, c = 42 * s / m, 34 * s / m, 27 * s / m
        found.append((f"{key}_g0", f'type="ellipsoid" size="{a} {b} {c}" pos="0 0 {c}"'))
    elif item.shape == "TREE":
        r = 9 * s / m
        found.append(
            (f"{key}_g0", f'type="capsule" size="{r}" fromto="{-0.05 * s} 0 {r} {0.05 * s} 0 {r}"')
        )
        found.append(
            (
                f"{key}_g1",
                f'type="capsule" size="{r * 0.8}" '
                f'fromto="{0.01 * s} 0 {r} {0.045 * s} {0.035 * s} {r * 0.8}"',
            )
        )
    mass = DENSITY * _volume(item) * 1e-9
    dx, dy = item.com_shift
    half = item.half_width / m
    ballast = (
        f'type="sphere" size="{0.004 * s}" mass="{BALLAST_SHARE * mass}" '
        f'pos="{dx * half} {dy * half} {item.height / m * 0.4}"'
    )
    found.append((f"{key}_ballast", ballast))
    return found


def _volume(item: Stone) -> float:
    """Roughly (mm^3), for the stone's mass."""
    s3 = item.scale**3
    base = {
        "SQR": 70 * 70 * 35,
        "HEX": 2.598 * 32**2 * 35,
        "DMND_H": 130 * 30 * 28,
        "DMND_V": 0.5 * 27 * 20 * 110,
        "PENT": 2.378 * 34**2 * 32,
        "OVAL": 4.19 * 42 * 34 * 27,
        "TREE": 3.14 * 81 * 150,
    }[item.shape]
    return base * s3
