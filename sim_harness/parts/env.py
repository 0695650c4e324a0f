"""The parts-organization task with the Gymnasium API.

An episode places the six parts in their fixed order. Each step is one placement: invalid
plans (-2) are refused before the arm moves; valid ones are lowered into the tray in MuJoCo
(+1 placed safely, -1 a collision or a part that did not settle flat). A part is skipped
after 3 failures, the episode ends at 5. ``info`` carries, as in the other tasks, the state
the placement acted in, an error code (0, or -2 for an invalid plan), whether the part was
placed (``progress``), the step's score and the episode's, success, and every candidate
placement of the next part with its state.
"""

from __future__ import annotations

import string
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
from gymnasium import spaces

from sim_harness.parts.menu import Plan, candidates, parse, state, valid
from sim_harness.parts.physics import check
from sim_harness.parts.score import (
    EPISODE_FAILURES,
    PART_FAILURES,
    feedback,
    packing_score,
)
from sim_harness.parts.shapes import ORDER, OVERHANG_CELLS, PARTS
from sim_harness.parts.tray import PREPLACED, Tray, cell_number

PLANNER_TASK = (
    "Place the six parts, one after the other, on the 3 x 10 grid (cells 1-30, row by row) "
    "so that they cover as few cells as possible. A part may share cells with one already "
    "placed where their shapes let one reach over the other; a placement must stay within 3 "
    "columns of the occupied cells. +1 a safe placement, -1 a collision, -2 an invalid plan."
)
ACTION_MENU = {
    "place(<cells>, rotation=<0|90|180|270>)": (
        "put the current part on the listed cells (their numbers, ascending) at that rotation"
    ),
}
LEVELS = ("standard", "ood")  # an empty tray; parts already at cells 14-16 and 23-25
# A packing succeeds when every part went in and it covers at most this many cells more than
# the least any packing can.
SUCCESS_SLACK = 1


@dataclass(frozen=True)
class PartsEpisode:
    """An episode's start. The parts come in their fixed order and the tray is the level's,
    so every episode starts alike; they differ in the planner's draws."""

    level: str


def make_episode(seed: int, level: str = "standard") -> PartsEpisode:
    if level not in LEVELS:
        raise ValueError(f"unknown tray {level!r}; expected one of {', '.join(LEVELS)}")
    return PartsEpisode(level)


def failure_kind(state: dict[str, Any], tag: str | None) -> str:
    return f"place_{tag or 'failed'}"


def bounds(level: str) -> tuple[int, int]:
    """The least and the most cells a packing of the six parts can cover."""
    fixed = sum(len(item.cells) for item in PREPLACED) if level == "ood" else 0
    most = fixed + sum(PARTS[name].cells for name in ORDER)
    return most - OVERHANG_CELLS, most


class PartsOrganizationEnv(gym.Env[dict[str, Any], str]):
    def __init__(self, level: str = "standard") -> None:
        self.level = level
        self.observation_space = spaces.Dict(
            {"text": spaces.Text(max_length=4000, charset=string.printable)}
        )
        self.action_space = spaces.Text(max_length=128, charset=string.printable)
        self.tray = Tray()
        self.index = 0  # the part in hand
        self.failures = self.part_failures = 0
        self.skipped: list[str] = []
        self.score = 0.0
        self._menu: dict[str, dict[str, Any]] = {}

    def _candidates(self) -> list[tuple[str, dict[str, Any], None]]:
        if self.index >= len(ORDER):
            self._menu = {}
            return []
        offered = candidates(self.tray, PARTS[ORDER[self.index]])
        self._menu = {text: s for text, s, _ in offered}
        return offered

    def _observe(self) -> dict[str, Any]:
        covered = sorted(cell_number(c) for c in self.tray.occupied())
        low, high = self.tray.window()
        part = ORDER[self.index] if self.index < len(ORDER) else "none"
        lines = [
            f"- {text}: {s['new_cells']} new cells, {s['shared_cells']} shared"
            + (
                f" with {s['neighbour']} (height {s['neighbour_height']})"
                if s["shared_cells"]
                else ""
            )
            for text, s in self._menu.items()
        ]
        return {
            "text": (
                f"Part to place: {part} (part {self.index + 1} of {len(ORDER)}). Covered cells: "
                f"{', '.join(map(str, covered)) or 'none'}. Selectable columns: {low + 1}-"
                f"{high + 1}. Failures: {self.failures} of {EPISODE_FAILURES}.\n"
                "Candidate placements:\n" + "\n".join(lines)
            )
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        episode: PartsEpisode = (options or {}).get("episode") or make_episode(0, self.level)
        if episode.level != self.level:
            raise ValueError(f"an episode of the {episode.level} tray in the {self.level} one")
        self.tray = Tray(list(PREPLACED) if self.level == "ood" else [])
        self.index = self.failures = self.part_failures = 0
        self.skipped = []
        self.score = 0.0
        offered = self._candidates()
        return self._observe(), {"candidates": offered, "episode": episode}

    def occupancy(self) -> int:
        """Cells covered, a skipped part counted as if it took cells of its own."""
        return len(self.tray.occupied()) + sum(PARTS[name].cells for name in self.skipped)

    def _attempt(self, text: str) -> tuple[dict[str, Any], str | None, Plan | None]:
        part = PARTS[ORDER[self.index]]
        plan = parse(text, part)
        if text in self._menu:
            acted = self._menu[text]
        elif plan is not None:
            acted = state(self.tray, plan)
        else:
            acted = {"action_type": "place", "part": part.name, "shape": part.shape}
        if plan is None or not valid(self.tray, plan):
            return acted, "invalid", plan
        outcome = check(self.tray.placed, plan.placed)
        return acted, outcome.tag, plan

    def step(self, action: str) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        acted, tag, plan = self._attempt(action)
        gained = float(feedback(tag))
        if tag is None and plan is not None:
            self.tray.placed.append(plan.placed)
            self.index += 1
            self.part_failures = 0
        else:
            self.failures += 1
            self.part_failures += 1
            if self.part_failures >= PART_FAILURES and self.failures < EPISODE_FAILURES:
                self.skipped.append(ORDER[self.index])
                self.index += 1
                self.part_failures = 0
        cut_short = self.failures >= EPISODE_FAILURES
        done = cut_short or self.index >= len(ORDER)
        least, most = bounds(self.level)
        packed = 0.0
        if done and not cut_short:
            packed = packing_score(self.occupancy(), least, most)
            gained += packed
        self.score += gained
        success = done and not cut_short and not self.skipped
        success = success and self.occupancy() <= least + SUCCESS_SLACK
        offered = [] if done else self._candidates()
        if done:
            self._menu = {}
        info = {
            "symbolic_state": acted,
            "error_code": -2 if tag == "invalid" else 0,
            "progress": tag is None,
            "fail_tag": tag,
            "success": success,
            "action": action,
            "args": {"cells": plan.numbers, "rotation": plan.rotation} if plan else {},
            "step_score": gained,
            "packing_score": packed,
            "score": self.score,
            "occupancy": self.occupancy(),
            "candidates": offered,
        }
        return self._observe(), gained, success, done and not success, info
