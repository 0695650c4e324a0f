"""The MuJoCo executor: teleport, then let physics settle it.

Each move is simulated in a scene of its own: the slab, the bricks in the board (held by it, so
static) and the moving brick, a free body. Bricks are box geoms (their voxels merged, each box
shrunk by 1 mm sideways so bricks that only touch do not collide). An insert carries the brick
down from above its slot in 2 mm steps and stops at the first contact (blocked); at its slot it
is let go and simulated for half a second, and it is in when it stayed within 5 mm and a
quaternion error of 0.02 of its pose (otherwise it is taken back into the hand). Taking a brick
out lifts it the same way. Rendering is on demand only.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from sim_harness.bricks.board import Board, boxes
from sim_harness.bricks.world import Insertion, World

VOXEL = 0.01  # metres
SHRINK = 0.001  # sideways: bricks side by side never touch
LIFT = 0.0001  # up and down: a brick rests on the one below with a hair's gap
SWEEP_STEP = 0.002
SETTLE_STEPS = 250
POSITION_TOLERANCE = 0.005
QUATERNION_TOLERANCE = 0.02
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
SCENE_CACHE = 64


def _xml(board: Board, placed: Collection[str], moving: str | None) -> str:
    """The scene of one move: the slab, the bricks in the board (held by it: static) and the
    brick being moved (a free body). Bricks elsewhere take no part in it."""
    half = board.size * VOXEL / 2
    slab_half = board.slab * VOXEL / 2
    parts = [
        '<mujoco model="bricks">',
        '<option timestep="0.002" gravity="0 0 -9.81"/>',
        '<visual><quality shadowsize="0"/></visual>',
        '<default><geom friction="0.8 0.01 0.001" solref="0.004 1" margin="0"/></default>',
        "<worldbody>",
        '<light pos="0.2 0.2 1.2" dir="0 0 -1"/>',
        '<geom name="floor" type="plane" size="5 5 0.1" rgba="0.8 0.8 0.8 1"/>',
        f'<geom name="slab" type="box" pos="{half} {half} {slab_half - LIFT / 2}" '
        f'size="{half} {half} {slab_half - LIFT / 2}" rgba="0.55 0.45 0.35 1"/>',
        f'<camera name="overview" pos="{half} {-0.9 * half} {3.2 * half}" '
        'xyaxes="1 0 0 0 0.8 0.6" fovy="50"/>',
    ]
    for brick in board.bricks:
        if brick.color not in placed and brick.color != moving:
            continue
        joint = "<freejoint/>" if brick.color == moving else ""
        parts.append(f'<body name="{brick.color}" pos="0 0 0">{joint}')
        for (x0, y0, z0), (x1, y1, z1) in boxes(brick.voxels):
            centre = [(a + b) / 2 * VOXEL for a, b in ((x0, x1), (y0, y1), (z0, z1))]
            size = [(b - a) / 2 * VOXEL - SHRINK for a, b in ((x0, x1), (y0, y1))]
            size.append((z1 - z0) / 2 * VOXEL - LIFT)
            parts.append(
                f'<geom type="box" pos="{centre[0]:.4f} {centre[1]:.4f} {centre[2]:.4f}" '
                f'size="{size[0]:.4f} {size[1]:.4f} {size[2]:.4f}" density="700" '
                f'rgba="{_rgba(brick.color)}"/>'
            )
        parts.append("</body>")
    parts += ["</worldbody>", "</mujoco>"]
    return "\n".join(parts)


_RGB = {
    "red": "0.85 0.15 0.15",
    "blue": "0.15 0.3 0.85",
    "green": "0.15 0.7 0.25",
    "yellow": "0.95 0.85 0.2",
    "orange": "0.95 0.55 0.1",
    "purple": "0.55 0.25 0.7",
    "brown": "0.5 0.3 0.15",
    "pink": "0.95 0.55 0.7",
    "gray": "0.5 0.5 0.5",
}


def _rgba(color: str) -> str:
    return f"{_RGB.get(color, '0.7 0.7 0.7')} 1"


def quaternion_error(q: np.ndarray, target: np.ndarray = IDENTITY) -> float:
    """Distance between unit quaternions, sign-blind (q and -q are one rotation)."""
    return float(min(np.linalg.norm(q - target), np.linalg.norm(q + target)))


@dataclass
class _Scene:
    board: Board  # kept so its id cannot be reused by another board while cached
    model: Any
    data: Any
    body: int
    height: float


class MujocoPhysics:
    name = "mujoco"

    def __init__(self) -> None:
        self._scenes: OrderedDict[tuple[int, frozenset[str], str], _Scene] = OrderedDict()

    def _scene(self, board: Board, placed: Collection[str], moving: str) -> _Scene:
        key = (id(board), frozenset(placed), moving)
        scene = self._scenes.get(key)
        if scene is None or scene.board is not board:
            model = mujoco.MjModel.from_xml_string(_xml(board, placed, moving))
            tops = [z for b in board.bricks for _, _, z in b.voxels]
            scene = _Scene(
                board, model, mujoco.MjData(model), model.body(moving).id, (max(tops) + 2) * VOXEL
            )
            self._scenes[key] = scene
            while len(self._scenes) > SCENE_CACHE:
                self._scenes.popitem(last=False)
        mujoco.mj_resetData(scene.model, scene.data)
        return scene

    @staticmethod
    def _at(scene: _Scene, height: float) -> bool:
        """Put the moving brick ``height`` above its slot; True when it touches anything."""
        scene.data.qpos[:3] = (0.0, 0.0, height)
        scene.data.qpos[3:7] = IDENTITY
        mujoco.mj_forward(scene.model, scene.data)
        contacts = scene.data.contact
        for index in range(scene.data.ncon):
            b1 = scene.model.geom_bodyid[contacts.geom1[index]]
            b2 = scene.model.geom_bodyid[contacts.geom2[index]]
            if scene.body in (b1, b2) and contacts.dist[index] < 0:
                return True
        return False

    def _sweep(self, scene: _Scene, heights: np.ndarray) -> bool:
        return not any(self._at(scene, float(h)) for h in heights)

    def insert(self, world: World, color: str) -> Insertion:
        scene = self._scene(world.board, world.inserted, color)
        if not self._sweep(scene, np.arange(scene.height, -1e-9, -SWEEP_STEP)):
            return "blocked"
        self._at(scene, 0.0)
        start = scene.data.xipos[scene.body].copy()
        for _ in range(SETTLE_STEPS):
            mujoco.mj_step(scene.model, scene.data)
        moved = float(np.linalg.norm(scene.data.xipos[scene.body] - start))
        turned = quaternion_error(scene.data.xquat[scene.body])
        return "in" if moved < POSITION_TOLERANCE and turned < QUATERNION_TOLERANCE else "unseated"

    def removable(self, world: World, color: str) -> bool:
        scene = self._scene(world.board, set(world.inserted) - {color}, color)
        return self._sweep(scene, np.arange(SWEEP_STEP, scene.height + SWEEP_STEP, SWEEP_STEP))

    def sync(self, world: World) -> None:
        return None  # every move builds its scene from the world

    def render(self, world: World, width: int = 512, height: int = 512) -> np.ndarray:
        """An RGB image of the board (needs an offscreen GL: MUJOCO_GL=egl or osmesa)."""
        model = mujoco.MjModel.from_xml_string(_xml(world.board, world.inserted, None))
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        with mujoco.Renderer(model, height, width) as renderer:
            renderer.update_scene(data, camera="overview")
            return np.asarray(renderer.render())
