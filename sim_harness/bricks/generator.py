"""The seeded board generator: beams stacked across each other, L-shapes and nails.

Each beam starts at least one voxel higher than the one before and crosses an earlier beam
at its middle, so it rests balanced there. Where two bricks overlap, the later one takes the
shared voxels and the earlier one keeps a notch (from the fourth brick on, half the time the
later one gets the notch instead); either way the earlier one must go in first. Nails go
down through a crossing of two beams and hang by their head. Boards whose partial assemblies
would balance on a knife's edge, or whose dependencies form a cycle, are drawn again.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import combinations

import numpy as np

from sim_harness.bricks.board import COLORS, SUPPORT_MARGIN, Board, Brick, Voxel

DIFFICULTIES = {"easy": (2, 3), "medium": (4, 5), "hard": (6, 8)}
# An episode may take STEP_FACTOR times the oracle's number of steps, plus STEP_EXTRA: the same
# rule at every difficulty, set once with the `prior` planner's calibration (sim_harness/
# README.md) so that the planner following the task's true laws meets it (85% of hard
# episodes), while the planner's own wasted decisions without memory run it out. Not to be
# touched afterwards.
STEP_FACTOR = 4
STEP_EXTRA = 2
BEAM_HEIGHT = 3
MAX_TRIES = 400


@dataclass(frozen=True)
class Episode:
    """A board and the state an episode starts from."""

    board: Board
    difficulty: str
    seed: int
    inserted: frozenset[str]
    lying: frozenset[str]
    oracle_steps: int = 0

    @property
    def step_limit(self) -> int:
        return STEP_FACTOR * self.oracle_steps + STEP_EXTRA


@dataclass
class _Draft:
    kind: str
    voxels: set[Voxel]
    axis: int  # 0: along x, 1: along y (nails: -1)


def _beam(rng: np.random.Generator, size: int, base: int, over: _Draft | None) -> _Draft:
    length = int(rng.integers(10, size - 5))
    width = int(rng.integers(3, 5))
    if over is None:
        axis = int(rng.integers(0, 2))
        centre = (int(rng.integers(length // 2 + 1, size - length // 2 - 1)), size // 2)
        if axis == 1:
            centre = centre[::-1]
    else:
        # Cross the earlier beam at its middle, perpendicular to it.
        axis = 1 - over.axis
        xs = sorted({v[0] for v in over.voxels})
        ys = sorted({v[1] for v in over.voxels})
        mid = (xs[len(xs) // 2], ys[len(ys) // 2])
        shift = int(rng.integers(-(len(xs if over.axis == 0 else ys) // 4), 1 + len(xs) // 4))
        centre = (mid[0] + shift, mid[1]) if over.axis == 0 else (mid[0], mid[1] + shift)
    half_l, half_w = length // 2, width // 2
    voxels: set[Voxel] = set()
    for a in range(-half_l, length - half_l):
        for b in range(-half_w, width - half_w):
            x, y = (centre[0] + a, centre[1] + b) if axis == 0 else (centre[0] + b, centre[1] + a)
            for z in range(base, base + BEAM_HEIGHT):
                voxels.add((x, y, z))
    return _Draft("beam", voxels, axis)


def _l_arm(rng: np.random.Generator, beam: _Draft) -> None:
    """Turn a beam into an L: a short arm at one end, perpendicular, on the same layer."""
    lowest = min(v[2] for v in beam.voxels)
    along = 0 if beam.axis == 0 else 1
    ends = sorted({v[along] for v in beam.voxels})
    end = ends[-1] if rng.random() < 0.5 else ends[0]
    across = sorted({v[1 - along] for v in beam.voxels})
    arm = int(rng.integers(3, 6))
    for step in range(1, arm + 1):
        for offset in (0, 1, 2):
            position = [0, 0]
            position[along] = end - offset if end == ends[-1] else end + offset
            position[1 - along] = across[-1] + step
            for z in range(lowest, lowest + BEAM_HEIGHT):
                beam.voxels.add((position[0], position[1], z))
    beam.kind = "L"


def _nail(drafts: list[_Draft], lower: int, upper: int) -> _Draft | None:
    """A nail down through where beams ``lower`` and ``upper`` cross; it hangs by its head."""
    below, above = drafts[lower].voxels, drafts[upper].voxels
    shared_columns = {(x, y) for x, y, _ in below} & {(x, y) for x, y, _ in above}
    if not shared_columns:
        return None
    middle = np.mean(sorted(shared_columns), axis=0)
    column = min(shared_columns, key=lambda c: (abs(c[0] - middle[0]) + abs(c[1] - middle[1]), c))
    heights = [z for x, y, z in below | above if (x, y) == column]
    top, bottom = max(heights), min(heights)
    # The shank stops one voxel short of the hole's floor: the nail hangs by its head.
    voxels = {(column[0], column[1], z) for z in range(bottom + 2, top + 1)}
    below.discard((column[0], column[1], bottom + 1))
    above.discard((column[0], column[1], bottom + 1))
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            voxels.add((column[0] + dx, column[1] + dy, top + 1))
    return _Draft("nail", voxels, -1)


def _claim(drafts: list[_Draft], rng: np.random.Generator) -> None:
    """Resolve overlaps in drawing order: later bricks take shared voxels, or (from the
    fourth brick on, half the time) leave them to the earlier one and get a notch."""
    for later in range(1, len(drafts)):
        for earlier in range(later):
            shared = drafts[later].voxels & drafts[earlier].voxels
            if not shared:
                continue
            nail = drafts[later].kind == "nail"
            if nail or later < 3 or rng.random() < 0.5:
                drafts[earlier].voxels -= shared
            else:
                drafts[later].voxels -= shared


def _connected(voxels: set[Voxel]) -> bool:
    if not voxels:
        return False
    start = next(iter(voxels))
    seen, todo = {start}, [start]
    while todo:
        x, y, z = todo.pop()
        for d in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            n = (x + d[0], y + d[1], z + d[2])
            if n in voxels and n not in seen:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(voxels)


def _clear_of_knife_edges(board: Board) -> bool:
    """Every brick, under every subset of the bricks it could rest on, is clearly stable or
    clearly not: physics and the symbolic rule then always agree."""
    for brick in board.bricks:
        under = sorted(
            {board.owner[(x, y, z - 1)] for x, y, z in brick.voxels if (x, y, z - 1) in board.owner}
            - {brick.color}
        )
        for count in range(len(under) + 1):
            for subset in combinations(under, count):
                margin = board.support_margin(brick.color, set(subset))
                if abs(margin) < SUPPORT_MARGIN:
                    return False
        if board.support_margin(brick.color, set(board.colors) - {brick.color}) <= 0:
            return False
    return True


def _draw(rng: np.random.Generator, count: int) -> Board | None:
    size = int(rng.integers(25, 41))
    slab = int(rng.integers(4, 8))
    nails = 0 if count < 3 else int(rng.integers(0, min(2, count - 2) + 1))
    beams = count - nails
    drafts: list[_Draft] = []
    base = slab
    for index in range(beams):
        over = None
        if index:
            # Rest on a beam whose top the new one still reaches, one voxel up or more.
            reachable = [d for d in drafts if min(v[2] for v in d.voxels) + BEAM_HEIGHT > base]
            over = reachable[int(rng.integers(0, len(reachable)))]
            base += 1
        drafts.append(_beam(rng, size, base, over))
        if index and rng.random() < 0.2:
            _l_arm(rng, drafts[-1])
    crossings = [
        (i, j)
        for i, j in combinations(range(len(drafts)), 2)
        if {(x, y) for x, y, _ in drafts[i].voxels} & {(x, y) for x, y, _ in drafts[j].voxels}
    ]
    rng.shuffle(crossings)
    for lower, upper in crossings[:nails]:
        nail = _nail(drafts, lower, upper)
        if nail is not None:
            drafts.append(nail)
    if len(drafts) != count:
        return None
    _claim(drafts, rng)
    if any(not _connected(d.voxels) for d in drafts):
        return None
    if any(x < 0 or y < 0 or x >= size or y >= size for d in drafts for x, y, _ in d.voxels):
        return None
    colors = list(COLORS)
    rng.shuffle(colors)
    bricks = tuple(Brick(colors[i], d.kind, frozenset(d.voxels)) for i, d in enumerate(drafts))
    owner = {v: b.color for b in bricks for v in b.voxels}
    board = Board(size=size, slab=slab, bricks=bricks, owner=owner)
    try:
        board.order()
    except ValueError:
        return None
    return board if _clear_of_knife_edges(board) else None


def _start(rng: np.random.Generator, board: Board) -> tuple[frozenset[str], frozenset[str]]:
    """1 to n-1 bricks already in (each resting, though maybe in the wrong order), half of
    the rest lying on their side."""
    colors = list(board.colors)
    for _ in range(MAX_TRIES):
        count = int(rng.integers(1, len(colors)))
        chosen = set(rng.choice(colors, size=count, replace=False).tolist())
        if all(board.seats(c, chosen - {c}) for c in chosen):
            rest = [c for c in colors if c not in chosen]
            lying = set(rng.choice(rest, size=len(rest) // 2, replace=False).tolist())
            return frozenset(chosen), frozenset(lying)
    return frozenset(), frozenset()


def _oracle_steps(episode: Episode) -> int:
    from sim_harness.bricks.symbolic import SymbolicPhysics
    from sim_harness.bricks.world import start, step
    from sim_harness.planners.oracle import Oracle

    probe = replace(episode, oracle_steps=10_000)
    world, oracle, physics = start(probe), Oracle(), SymbolicPhysics()
    while not step(world, oracle.act(world), physics).finished:
        pass
    if not world.solved:
        raise RuntimeError(f"the oracle cannot solve seed {episode.seed} ({episode.difficulty})")
    return world.steps


def generate(seed: int, difficulty: str) -> Episode:
    """The episode for ``seed``: the same seed always gives the same board and start."""
    low, high = DIFFICULTIES[difficulty]
    rng = np.random.default_rng([seed, list(DIFFICULTIES).index(difficulty)])
    for _ in range(MAX_TRIES):
        count = int(rng.integers(low, high + 1))
        board = _draw(rng, count)
        if board is not None:
            inserted, lying = _start(rng, board)
            episode = Episode(board, difficulty, seed, inserted, lying)
            return replace(episode, oracle_steps=_oracle_steps(episode))
    raise RuntimeError(f"no board for seed {seed} ({difficulty}) in {MAX_TRIES} draws")
