"""A brick board in 1 cm voxels, and the geometry every executor and planner agrees on.

Bricks are inserted straight down into their final voxels and lifted straight up to come out,
so one question decides both: is any voxel of another brick above mine, in my columns? A
brick also has to rest: the centre of its footprint must lie inside the hull of the voxels
that sit on the slab or on a brick already in (with a margin, so physics has no doubt).
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

Voxel = tuple[int, int, int]
COLORS = ("red", "blue", "green", "yellow", "orange", "purple", "brown", "pink", "gray")
# A centre of mass this close to the edge of its support (in voxels) would leave the outcome
# to numerical luck; the generator rejects such boards.
SUPPORT_MARGIN = 0.5


@dataclass(frozen=True)
class Brick:
    color: str
    kind: str  # "beam", "L", "nail"
    voxels: frozenset[Voxel]

    @cached_property
    def columns(self) -> dict[tuple[int, int], int]:
        """Each (x, y) column of the brick and its lowest voxel there."""
        low: dict[tuple[int, int], int] = {}
        for x, y, z in self.voxels:
            low[(x, y)] = min(z, low.get((x, y), z))
        return low

    @cached_property
    def centre(self) -> tuple[float, float, float]:
        points = np.array(sorted(self.voxels), dtype=float) + 0.5
        cx, cy, cz = points.mean(axis=0)
        return float(cx), float(cy), float(cz)

    @cached_property
    def signature(self) -> str:
        if self.kind == "nail":
            return "nail"
        if self.kind == "L":
            return "L-shaped brick"
        xs = {v[0] for v in self.voxels}
        ys = {v[1] for v in self.voxels}
        length = max(len(xs), len(ys))
        return "long beam" if length >= 18 else "short beam"


def _hull_distance(points: np.ndarray, target: np.ndarray) -> float:
    """Signed distance of ``target`` inside the convex hull of ``points`` (negative: outside).
    Points are unit squares' corners, so the hull is never degenerate."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    # Each facet: normal . x + offset <= 0 inside.
    distances = -(hull.equations[:, :2] @ target + hull.equations[:, 2])
    return float(distances.min())


def _corners(columns: Iterable[tuple[int, int]]) -> np.ndarray:
    corners = [(x + dx, y + dy) for x, y in columns for dx in (0, 1) for dy in (0, 1)]
    return np.array(sorted(set(corners)), dtype=float)


@dataclass(frozen=True)
class Board:
    size: int  # voxels along x and y
    slab: int  # slab thickness: the slab fills z < slab
    bricks: tuple[Brick, ...]
    owner: Mapping[Voxel, str] = field(default_factory=dict)

    def brick(self, color: str) -> Brick:
        return next(b for b in self.bricks if b.color == color)

    @cached_property
    def colors(self) -> tuple[str, ...]:
        return tuple(b.color for b in self.bricks)

    @cached_property
    def _over(self) -> dict[str, tuple[str, ...]]:
        """For each brick, the bricks with a voxel above its own in one of its columns (in
        the board's order), computed once per board."""
        over: dict[str, tuple[str, ...]] = {}
        for target in self.bricks:
            low = target.columns
            over[target.color] = tuple(
                other.color
                for other in self.bricks
                if other.color != target.color
                and any((x, y) in low and z > low[(x, y)] for x, y, z in other.voxels)
            )
        return over

    def above(self, color: str, placed: Collection[str]) -> list[str]:
        """Bricks in ``placed`` with a voxel above ``color``'s in one of its columns: they
        block its insertion, and its removal."""
        return [other for other in self._over[color] if other in placed]

    @cached_property
    def before(self) -> dict[str, frozenset[str]]:
        """The dependency DAG: the bricks that must be in before each brick can go in
        without blocking them (their insertion path crosses its final voxels)."""
        return {
            b.color: frozenset(c for c in self.colors if b.color in self.above(c, {b.color}))
            for b in self.bricks
        }

    @cached_property
    def _beneath(self) -> dict[str, frozenset[str]]:
        """For each brick, the owners of the voxels right under its own."""
        return {
            b.color: frozenset(
                self.owner[(x, y, z - 1)] for x, y, z in b.voxels if (x, y, z - 1) in self.owner
            )
            for b in self.bricks
        }

    @cached_property
    def _margins(self) -> dict[tuple[str, frozenset[str]], float]:
        return {}

    def support_margin(self, color: str, placed: Collection[str]) -> float:
        """How far inside its support the brick's centre is (negative: it would tip or fall).
        It depends only on which of the bricks under it are placed, so it is kept per set."""
        under = self._beneath[color] & frozenset(placed)
        known = self._margins.get((color, under))
        if known is not None:
            return known
        brick = self.brick(color)
        resting = [
            (x, y)
            for x, y, z in brick.voxels
            if z == self.slab or self.owner.get((x, y, z - 1)) in under
        ]
        margin = (
            _hull_distance(_corners(resting), np.array(brick.centre[:2]))
            if resting
            else -float(self.size)
        )
        self._margins[(color, under)] = margin
        return margin

    def seats(self, color: str, placed: Collection[str]) -> bool:
        return self.support_margin(color, placed) > 0

    def order(self) -> list[str]:
        """One topological order of the DAG (the oracle's default)."""
        done: list[str] = []
        left = set(self.colors)
        while left:
            ready = sorted(c for c in left if self.before[c] <= set(done))
            if not ready:
                raise ValueError("the dependency graph has a cycle")
            done.append(ready[0])
            left.remove(ready[0])
        return done


def boxes(voxels: Collection[Voxel]) -> list[tuple[Voxel, Voxel]]:
    """Merge voxels into a few axis-aligned boxes (min corner, max corner exclusive): greedy
    runs along x, then rows along y, then layers along z."""
    left = set(voxels)
    merged: list[tuple[Voxel, Voxel]] = []
    while left:
        x0, y0, z0 = min(left, key=lambda v: (v[2], v[1], v[0]))
        x1 = x0
        while (x1 + 1, y0, z0) in left:
            x1 += 1
        y1 = y0
        while all((x, y1 + 1, z0) in left for x in range(x0, x1 + 1)):
            y1 += 1
        z1 = z0
        while all((x, y, z1 + 1) in left for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)):
            z1 += 1
        for x in range(x0, x1 + 1):
            for y in range(y0, y1 + 1):
                for z in range(z0, z1 + 1):
                    left.discard((x, y, z))
        merged.append(((x0, y0, z0), (x1 + 1, y1 + 1, z1 + 1)))
    return merged
