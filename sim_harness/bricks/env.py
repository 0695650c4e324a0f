"""The brick-insertion task with the Gymnasium API.

The observation is what a camera would show, in words (and an image when rendering is on):
which bricks are in the board, on the table (and whether lying), and in the hand. It never
shows the dependency graph. ``info`` carries what memory needs: the symbolic state the action
acted in, the error code, whether it made progress, and success; and, for planners that read
memory rules, each candidate action with the state it would act in.
"""

from __future__ import annotations

import string
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sim_harness.bricks.generator import Episode, generate
from sim_harness.bricks.symbolic import SymbolicPhysics
from sim_harness.bricks.world import Action, Outcome, Physics, World, start, step, symbolic_state

# What a language-model planner is told of the task, and the token count of every condition.
PLANNER_TASK = "Insert every brick into its slot in the board."
ACTION_MENU = {
    "pick up <color>": "grasp a brick from the table or the board",
    "put down <color>": "put the held brick on the table",
    "reorient <color>": "turn the held brick over",
    "insert <color>": "insert the held brick into its slot",
    "done": "declare the board finished",
}


def physics_for(name: str) -> Physics:
    if name == "symbolic":
        return SymbolicPhysics()
    if name == "mujoco":
        from sim_harness.bricks.physical import MujocoPhysics

        return MujocoPhysics()
    raise ValueError(f"unknown executor {name!r}; expected symbolic or mujoco")


def candidates(world: World) -> list[Action]:
    """The actions that make sense to consider now (the planner may still name others)."""
    if world.held is not None:
        held = world.held
        return [Action("insert", held), Action("reorient", held), Action("putdown", held)]
    found = [Action("pick", c) for c in world.board.colors]
    return [*found, Action("done")]


def then(world: World, action: Action) -> dict[str, Any] | None:
    """For picking a brick off the table: the state inserting it right after would act in."""
    if action.type != "pick" or world.held is not None or world.location(action.color) != "table":
        return None
    ahead = replace(world, held=action.color, inserted=set(world.inserted), history=[])
    return symbolic_state(ahead, Action("insert", action.color))


def describe(world: World) -> str:
    board = world.board
    parts = []
    for where, label in (("board", "In the board"), ("table", "On the table")):
        items = []
        for color in board.colors:
            if world.location(color) != where:
                continue
            turned = ", lying on its side" if color in world.lying and where != "board" else ""
            items.append(f"{color} ({board.brick(color).signature}{turned})")
        parts.append(f"{label}: {', '.join(items) if items else 'nothing'}.")
    if world.held:
        turned = ", lying on its side" if world.held in world.lying else ""
        parts.append(f"In the hand: {world.held} ({board.brick(world.held).signature}{turned}).")
    else:
        parts.append("In the hand: nothing.")
    parts.append(f"Steps left: {world.episode.step_limit - world.steps}.")
    return " ".join(parts)


class BrickInsertionEnv(gym.Env[dict[str, Any], str]):
    metadata = {"render_modes": ["rgb_array"]}  # noqa: RUF012 (the Gymnasium convention)

    def __init__(
        self,
        difficulty: str = "medium",
        executor: str = "symbolic",
        render_mode: str | None = None,
        image_size: int = 512,
    ) -> None:
        self.difficulty = difficulty
        self.physics = physics_for(executor)
        self.render_mode = render_mode
        self.image_size = image_size
        text = spaces.Text(max_length=4000, charset=string.printable)
        observation: dict[str, spaces.Space[Any]] = {"text": text}
        if render_mode == "rgb_array":
            observation["image"] = spaces.Box(0, 255, (image_size, image_size, 3), np.uint8)
        self.observation_space = spaces.Dict(observation)
        self.action_space = spaces.Text(max_length=64, charset=string.printable)
        self.world: World | None = None

    def _observe(self) -> dict[str, Any]:
        assert self.world is not None
        observation: dict[str, Any] = {"text": describe(self.world)}
        if self.render_mode == "rgb_array":
            observation["image"] = self.render()
        return observation

    def _candidates(self) -> list[tuple[str, dict[str, Any], dict[str, Any] | None]]:
        assert self.world is not None
        return [
            (a.text, symbolic_state(self.world, a), then(self.world, a))
            for a in candidates(self.world)
        ]

    def _in_the_way_of(self, action: Action) -> list[str]:
        """For a brick just taken out of the board: the bricks not in it whose insertion
        path it crossed (what a camera over the board shows of the slots it covered)."""
        assert self.world is not None
        world, color = self.world, action.color
        if action.type != "pick" or color in world.inserted:
            return []
        board = world.board
        return sorted(
            other
            for other in board.colors
            if other != color
            and other not in world.inserted
            and color in board.above(other, {color})
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        episode: Episode = options.get("episode") or generate(
            int(seed if seed is not None else self.np_random.integers(2**31)), self.difficulty
        )
        self.world = start(episode, options.get("slots", "upright"))
        return self._observe(), {"candidates": self._candidates(), "episode": episode}

    def step(self, action: str) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        assert self.world is not None, "call reset() first"
        try:
            parsed = Action.parse(action)
        except ValueError:
            parsed = Action("pick", "")  # an unreadable action is an invalid one
        state = symbolic_state(self.world, parsed)
        was_in = parsed.color in self.world.inserted
        outcome: Outcome = step(self.world, parsed, self.physics)
        terminated = outcome.success or parsed.type == "done"
        truncated = outcome.finished and not terminated
        info = {
            "symbolic_state": state,
            "error_code": outcome.error_code,
            "progress": outcome.progress,
            "fail_tag": outcome.fail_tag,
            "success": outcome.success,
            "action": parsed.text,
            "in_the_way_of": self._in_the_way_of(parsed) if was_in else [],
            "candidates": [] if outcome.finished else self._candidates(),
        }
        return self._observe(), float(outcome.success), terminated, truncated, info

    def render(self) -> Any:
        assert self.world is not None
        physics = self.physics
        if not hasattr(physics, "render"):
            from sim_harness.bricks.physical import MujocoPhysics

            physics = MujocoPhysics()
        return physics.render(self.world, self.image_size, self.image_size)
