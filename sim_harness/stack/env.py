"""The balanced-stacking task with the Gymnasium API.

The observation is what the cameras show, in words: the tower so far (bottom first), the
stones still on the table, and how far the tower's top is off level. ``info`` carries what
memory needs, as in the other tasks: the state the placement acted in, an error code (0, or
-1 for an output that names no offered placement), whether every stone stayed up
(``progress``), the step's score and the episode's, success, and every candidate placement
with its state. Where each stone's mass sits and how its top really slopes are not shown.
"""

from __future__ import annotations

import random
import re
import string
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
from gymnasium import spaces

from sim_harness.stack.menu import candidates
from sim_harness.stack.physics import Tower
from sim_harness.stack.score import PlacementEvents, finished, step_score, succeeded
from sim_harness.stack.sets import STONE_SETS, draw
from sim_harness.stack.stones import Stone

PLANNER_TASK = (
    "Stack all five balance stones into one stable tower. Each step, choose the next stone "
    "and where it goes on the tower's top: on the top stone's middle or offset from it. A "
    "stone that stays up on layer i scores +i; every stone that falls scores -2 and ends the "
    "episode."
)
ACTION_MENU = {
    'stack("<stone>", <offset mm>)': (
        "lower the named stone onto the tower's top, its middle this many mm (0, 15 or 30) "
        "along x from the top stone's middle, and let go; the first stone goes on the mark"
    ),
}
# Execution noise of the arm: where the stone is let go (mm) and its turn (degrees).
PLACE_NOISE_MM = 2.5
YAW_NOISE_DEG = 4.0
MAX_DECISIONS = 11  # placements and invalid outputs
_STACK = re.compile(r'stack\(\s*"([A-Za-z0-9_]+)"\s*,\s*(\d+)\s*\)')


@dataclass(frozen=True)
class StackEpisode:
    level: str  # the stone set it draws from
    stones: tuple[Stone, ...]
    noise_seed: int


def make_episode(seed: int, level: str = "seen") -> StackEpisode:
    rng = random.Random(seed)
    return StackEpisode(level, draw(STONE_SETS[level], rng), rng.randrange(2**31))


def parse(text: str) -> tuple[str, int] | None:
    found = _STACK.fullmatch(text.strip())
    return None if found is None else (found.group(1), int(found.group(2)))


def failure_kind(state: dict[str, Any], tag: str | None) -> str:
    """A failed placement, in the words of the task (for the failure breakdown)."""
    return f"stack_{tag or 'failed'}"


def _line(text: str, state: dict[str, Any]) -> str:
    """A candidate placement as the planner's prompt lists it."""
    stone = f"{state['surface']} {state['shape']} {state['size']} {state['orientation']}"
    if state["layer"] == 1:
        return f"- {text}: {stone} as the base, on the mark"
    return (
        f"- {text}: {stone} onto the {state['support_surface']} {state['support_shape']} "
        f"({state['support_top']} top, {state['support_top_area_cm2']} cm2; layer "
        f"{state['layer']}), offset {state['offset_mm']} mm"
    )


class StackingEnv(gym.Env[dict[str, Any], str]):
    def __init__(self, level: str = "seen") -> None:
        self.level = level
        self.observation_space = spaces.Dict(
            {"text": spaces.Text(max_length=4000, charset=string.printable)}
        )
        self.action_space = spaces.Text(max_length=128, charset=string.printable)
        self.episode = make_episode(0, level)
        self.tower_model = Tower(self.episode.stones)
        self.tower: list[Stone] = []
        self.remaining: list[Stone] = []
        self.score = self.decisions = self.invalid_in_a_row = self.placements = 0
        self.rng = random.Random(0)
        self._menu: dict[str, tuple[dict[str, Any], Stone, int]] = {}

    def _tilt(self) -> float:
        if not self.tower:
            return 0.0
        return self.tower_model.tilt_deg(self.episode.stones.index(self.tower[-1]))

    def _candidates(self) -> list[tuple[str, dict[str, Any], None]]:
        offered = candidates(self.remaining, self.tower, self._tilt())
        self._menu = {c[0]: (c[1], item, offset) for c, (item, offset) in offered}
        return [c for c, _ in offered]

    def _observe(self) -> dict[str, Any]:
        tower = ", ".join(s.name for s in self.tower) or "empty"
        return {
            "text": (
                f"Tower (bottom first): {tower}; its top is {round(self._tilt())} degrees off "
                f"level. On the table: {', '.join(s.name for s in self.remaining) or 'none'}. "
                f"Layer {len(self.tower) + 1} of 5, placement {self.placements + 1} of 8."
                "\nCandidate placements:\n"
                + "\n".join(_line(text, state) for text, (state, _, _) in self._menu.items())
            )
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        episode: StackEpisode = (options or {}).get("episode") or make_episode(
            seed or 0, self.level
        )
        if episode.level != self.level:
            raise ValueError(f"an episode of the {episode.level} stones at the {self.level} task")
        self.episode = episode
        self.tower_model = Tower(episode.stones)
        self.tower, self.remaining = [], list(episode.stones)
        self.score = self.decisions = self.invalid_in_a_row = self.placements = 0
        self.rng = random.Random(episode.noise_seed)
        offered = self._candidates()
        return self._observe(), {"candidates": offered, "episode": episode}

    def _place(self, item: Stone, offset: int) -> tuple[int, str | None]:
        """Run the placement; the number of stones that fell and why it failed."""
        index = self.episode.stones.index(item)
        x = y = 0.0
        if self.tower:
            below = self.episode.stones.index(self.tower[-1])
            x, y, _ = self.tower_model.position_mm(below)
            x += offset
        x += self.rng.gauss(0.0, PLACE_NOISE_MM)
        y += self.rng.gauss(0.0, PLACE_NOISE_MM)
        final = len(self.tower) == len(self.episode.stones) - 1
        placed = self.tower_model.place(
            index, x, y, self.rng.gauss(0.0, YAW_NOISE_DEG), final=final
        )
        if not placed.fallen:
            return 0, None
        return len(placed.fallen), "fell" if placed.fallen == (index,) else "collapse"

    def step(self, action: str) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        self.decisions += 1
        chosen = self._menu.get(action.strip())
        layer = len(self.tower) + 1
        tag: str | None
        if chosen is None:
            self.invalid_in_a_row += 1
            found = parse(action)
            state: dict[str, Any] = {"action_type": "stack", "layer": layer}
            if found is not None:
                state["stone"] = found[0]
            events = PlacementEvents(layer, invalid=True, placements=self.placements)
            tag = "invalid"
            args: dict[str, Any] = {}
        else:
            self.invalid_in_a_row = 0
            state, item, offset = chosen
            self.placements += 1
            fallen, tag = self._place(item, offset)
            if tag == "fell":
                self.tower_model.take_back(self.episode.stones.index(item))
            else:
                self.tower.append(item)
                self.remaining.remove(item)
            events = PlacementEvents(
                layer, fallen=fallen, collapsed=tag == "collapse", placements=self.placements
            )
            args = {"stone": item.name, "offset_mm": offset}
        gained = step_score(events)
        self.score += gained
        done = finished(events, self.invalid_in_a_row) or self.decisions >= MAX_DECISIONS
        success = succeeded(events)
        offered = [] if done else self._candidates()
        if done:
            self._menu = {}
        info = {
            "symbolic_state": state,
            "error_code": -1 if events.invalid else 0,
            "progress": tag is None,
            "fail_tag": tag,
            "success": success,
            "action": action,
            "args": args,
            "step_score": gained,
            "score": self.score,
            "candidates": offered,
        }
        return self._observe(), float(gained), success, done and not success, info
