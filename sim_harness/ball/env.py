"""The ball-navigation task with the Gymnasium API.

The observation is what the top-down camera shows, in words: where the ball is, its zone, and
the course. ``info`` carries what memory needs, as in the brick task: the state the push acted
in, an error code (0, or -1 for a push the safety mask refused), whether the push did what it
was aimed to do (``progress``), the step's score and the episode's, success, and every
candidate push with its state. The ball's physics (which ball it is) are not shown.
"""

from __future__ import annotations

import math
import random
import re
import string
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
from gymnasium import spaces

from sim_harness.ball.menu import Push, candidates, clip, course_distance, past_archway, zone
from sim_harness.ball.physics import PushOutcome, Table
from sim_harness.ball.scene import (
    BALLS,
    START_X,
    START_Y,
    TARGET,
    TARGET_RADIUS_MM,
    clearance,
)
from sim_harness.ball.score import StepEvents, finished, step_score

PLANNER_TASK = (
    "Push the ball through the archway's hole on the left, round the middle block and onto "
    "the target on the right, in at most 6 pushes. A ball that rolls onto the low bottom "
    "block is stuck there; a ball that leaves the table is lost."
)
ACTION_MENU = {
    'push("<start dir>", "<end dir>", sy, sx, ey, ex, "<speed>")': (
        "sweep the gripper from (sy, sx) to (ey, ex) in 0-1000 image coordinates at low, "
        "medium or high speed (150 / 300 / 450 mm/s); the end is clipped to 150 mm"
    ),
}
# A push did its job when it took the ball at least this much nearer the target, measured
# along the course (sim_harness.ball.menu.course_distance).
MIN_GAIN_MM = 40.0
# Execution noise of the arm: direction (degrees) and speed (share), one draw per push.
ANGLE_NOISE_DEG = 2.0
SPEED_NOISE = 0.04
_PUSH = re.compile(
    r'push\(\s*"([a-z-]+)"\s*,\s*"([a-z-]+)"\s*,\s*(-?\d+)\s*,\s*(-?\d+)\s*,'
    r'\s*(-?\d+)\s*,\s*(-?\d+)\s*,\s*"(low|medium|high)"\s*\)'
)


@dataclass(frozen=True)
class BallEpisode:
    ball: str
    start: tuple[float, float]
    noise_seed: int


def make_episode(seed: int, ball: str = "soccer") -> BallEpisode:
    rng = random.Random(seed)
    start = (rng.uniform(*START_X), rng.uniform(*START_Y))
    return BallEpisode(ball, start, rng.randrange(2**31))


def parse(text: str) -> Push | None:
    found = _PUSH.fullmatch(text.strip())
    if found is None:
        return None
    a, b, sy, sx, ey, ex, speed = found.groups()
    return Push(a, b, (float(sx), float(sy)), (float(ex), float(ey)), speed)


def on_target(x: float, y: float) -> bool:
    return math.dist((x, y), TARGET) <= TARGET_RADIUS_MM


def fail_tag(outcome: PushOutcome) -> str | None:
    """Why a push did not bring the ball nearer the target along the course (None: it did)."""
    if outcome.collided:
        return "collision"
    if outcome.off_table:
        return "off_table"
    if outcome.stuck:
        return "stuck"
    if on_target(*outcome.end):
        return None
    if course_distance(*outcome.start) - course_distance(*outcome.end) >= MIN_GAIN_MM:
        return None
    return "rebound" if outcome.bounced else "no_progress"


def _line(text: str, state: dict[str, Any]) -> str:
    """A candidate push as the planner's prompt lists it, with what the camera shows of it."""
    return (
        f"- {text}: aim {state['aim']}, {state['aim_distance_mm']} mm away, "
        f"{state['speed_mm_s']} mm/s, {state['stroke_mm']} mm stroke, "
        f"{'clear' if state['path_clear'] else 'blocked'} way, "
        f"{'safe' if state['points_safe'] else 'unsafe'} points"
    )


def _args(push: Push | None) -> dict[str, Any]:
    if push is None:
        return {}
    return {
        "start_direction": push.start_direction,
        "end_direction": push.end_direction,
        "start": [round(push.start[1]), round(push.start[0])],  # (y, x), as the planner says
        "end": [round(push.end[1]), round(push.end[0])],
        "speed": push.speed,
    }


def failure_kind(state: dict[str, Any], tag: str | None) -> str:
    """A failed push, in the words of the task (for the failure breakdown)."""
    return f"push_{tag or 'failed'}"


class BallNavigationEnv(gym.Env[dict[str, Any], str]):
    def __init__(self, ball: str = "soccer") -> None:
        self.ball = ball
        self.table = Table(BALLS[ball])
        self.observation_space = spaces.Dict(
            {"text": spaces.Text(max_length=2000, charset=string.printable)}
        )
        self.action_space = spaces.Text(max_length=128, charset=string.printable)
        self.position = (0.0, 0.0)
        self.steps = 0
        self.score = 0
        self.unsafe_in_a_row = 0
        self.passed = False
        self.rng = random.Random(0)
        self._menu: dict[str, dict[str, Any]] = {}

    def _candidates(self) -> list[tuple[str, dict[str, Any], None]]:
        offered = [c for c, _ in candidates(self.position)]
        self._menu = {text: state for text, state, _ in offered}
        return offered

    def _observe(self) -> dict[str, Any]:
        x, y = self.position
        return {
            "text": (
                f"The ball is at (y={round(y)}, x={round(x)}), zone {zone(x, y)}; "
                f"{'past' if self.passed else 'before'} the archway; step {self.steps + 1} of 6. "
                "The archway runs down the table at x=300-340 with its hole at y=385-495; the "
                "middle block spans x=540-620, y=360-580; the low bottom block x=420-780, "
                "y=700-830; the target is centred at (y=440, x=840).\nCandidate pushes:\n"
                + "\n".join(_line(text, state) for text, state in self._menu.items())
            )
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        super().reset(seed=seed)
        episode: BallEpisode = (options or {}).get("episode") or make_episode(seed or 0, self.ball)
        if episode.ball != self.ball:
            raise ValueError(f"an episode of the {episode.ball} ball on the {self.ball} table")
        self.position = episode.start
        self.table.place(*episode.start)
        self.rng = random.Random(episode.noise_seed)
        self.steps = self.score = self.unsafe_in_a_row = 0
        self.passed = False
        offered = self._candidates()
        return self._observe(), {"candidates": offered, "episode": episode}

    def _state(self, text: str, push: Push | None) -> dict[str, Any]:
        if text in self._menu:
            return self._menu[text]
        x, y = self.position
        state: dict[str, Any] = {"action_type": "push", "zone": zone(x, y), "aim": "none"}
        if push is not None:
            state.update(speed=push.speed, speed_mm_s=push.speed_mm_s)
        return state

    def _run(self, push: Push) -> PushOutcome:
        """The arm's push, with its execution noise."""
        end = clip(push.start, push.end)
        angle = math.radians(self.rng.gauss(0.0, ANGLE_NOISE_DEG))
        dx, dy = end[0] - push.start[0], end[1] - push.start[1]
        turned = (
            push.start[0] + dx * math.cos(angle) - dy * math.sin(angle),
            push.start[1] + dx * math.sin(angle) + dy * math.cos(angle),
        )
        speed = push.speed_mm_s * (1.0 + self.rng.gauss(0.0, SPEED_NOISE))
        return self.table.push(push.start, turned, speed)

    def step(self, action: str) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        self.steps += 1
        push = parse(action)
        state = self._state(action, push)
        unsafe = push is None or not (clearance(*push.start) > 0 and clearance(*push.end) > 0)
        outcome: PushOutcome | None = None
        tag: str | None = "unsafe"
        if unsafe or push is None:
            self.unsafe_in_a_row += 1
            events = StepEvents(self.steps, unsafe=True)
        else:
            self.unsafe_in_a_row = 0
            outcome = self._run(push)
            self.position = outcome.end
            through = not self.passed and past_archway(outcome.end[0]) and not outcome.off_table
            self.passed |= through
            events = StepEvents(
                self.steps,
                unsafe=False,
                travelled_mm=outcome.travelled_mm,
                collided=outcome.collided,
                through_hole=through,
                on_target=not outcome.off_table and on_target(*outcome.end),
                off_table=outcome.off_table,
                stuck=outcome.stuck,
            )
            tag = fail_tag(outcome)
        gained = step_score(events)
        self.score += gained
        done = finished(events, self.unsafe_in_a_row)
        if done:
            self._menu = {}
        offered = [] if done else self._candidates()
        info = {
            "symbolic_state": state,
            "error_code": -1 if unsafe else 0,
            "progress": tag is None,
            "fail_tag": tag,
            "success": events.on_target,
            "action": action,
            "args": _args(push),
            "step_score": gained,
            "score": self.score,
            "ball": self.position,
            "candidates": offered,
        }
        return self._observe(), float(gained), events.on_target, done and not events.on_target, info
