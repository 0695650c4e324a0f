"""The tasks the runner can run, each behind the same small seam: its environment, its
episodes, what the planner is told, its task card, and how a failed action is named.

A task's ``levels`` are what a cell varies besides memory: the brick task's difficulties, the
ball task's balls (whose physics the planner is not shown).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from physmem_client.models import TaskCard


class Environment(Protocol):
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]: ...

    def step(self, action: str) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class Task:
    name: str
    card: TaskCard
    planner_task: str
    action_menu: Mapping[str, str]
    levels: tuple[str, ...]
    default_level: str
    conditions: tuple[str, ...]
    planners: tuple[str, ...]
    make_env: Callable[[str, str], Environment]  # (level, executor)
    # What ``reset`` is given for episode ``index`` of a seed: (episode seed, level, drifted).
    reset_options: Callable[[int, str, bool], dict[str, Any]]
    failure_kind: Callable[[dict[str, Any], str | None], str]
    make_prior: Callable[[dict[str, float]], Any]  # the prior planner, from its parameters
    prior_params: Callable[[dict[str, float]], dict[str, float]]  # them all, for the results
    scored: bool = False  # whether episodes have a score besides success
    chat_max_tokens: int = 32  # the reply length the ``openai`` planner allows for an action


def _brick() -> Task:
    from sim_harness.bricks.env import ACTION_MENU, PLANNER_TASK, BrickInsertionEnv
    from sim_harness.bricks.generator import DIFFICULTIES, generate
    from sim_harness.memory import CONDITIONS, TASK
    from sim_harness.planners.prior import PriorParams, PriorPlanner
    from sim_harness.runner import failure_kind

    return Task(
        name="brick",
        card=TASK,
        planner_task=PLANNER_TASK,
        action_menu=ACTION_MENU,
        levels=tuple(DIFFICULTIES),
        default_level="medium",
        conditions=CONDITIONS,
        planners=("prior", "oracle", "openai"),
        make_env=BrickInsertionEnv,
        reset_options=lambda seed, level, drifted: {
            "episode": generate(seed, level),
            "slots": "lying" if drifted else "upright",
        },
        failure_kind=failure_kind,
        make_prior=lambda params: PriorPlanner(PriorParams(**params)),
        prior_params=lambda params: PriorParams(**params).as_dict(),
    )


def _ball() -> Task:
    from sim_harness.ball.env import (
        ACTION_MENU,
        PLANNER_TASK,
        BallNavigationEnv,
        failure_kind,
        make_episode,
    )
    from sim_harness.ball.scene import BALLS
    from sim_harness.memory import SCORED_CONDITIONS
    from sim_harness.planners.ball_prior import BallPriorParams, BallPriorPlanner

    return Task(
        name="ball",
        card=TaskCard(
            name="ball-navigation",
            description=(
                "Push a ball through the archway's hole, round the middle block and onto the "
                "target in at most 6 pushes, without landing it on the bottom block."
            ),
            actions=["push"],
            key_properties=["speed_mm_s", "aim_distance_mm", "aim", "path_clear", "zone"],
        ),
        planner_task=PLANNER_TASK,
        action_menu=ACTION_MENU,
        levels=tuple(BALLS),
        default_level="soccer",
        conditions=SCORED_CONDITIONS,
        planners=("prior", "openai"),
        make_env=lambda level, executor: BallNavigationEnv(level),
        reset_options=lambda seed, level, drifted: {"episode": make_episode(seed, level)},
        failure_kind=failure_kind,
        make_prior=lambda params: BallPriorPlanner(BallPriorParams(**params)),
        prior_params=lambda params: BallPriorParams(**params).as_dict(),
        scored=True,
        chat_max_tokens=64,
    )


def _parts() -> Task:
    from sim_harness.memory import SCORED_CONDITIONS
    from sim_harness.parts.env import (
        ACTION_MENU,
        LEVELS,
        PLANNER_TASK,
        PartsOrganizationEnv,
        failure_kind,
        make_episode,
    )
    from sim_harness.planners.parts_prior import PartsPriorParams, PartsPriorPlanner

    return Task(
        name="parts",
        card=TaskCard(
            name="parts-organization",
            description=(
                "Place six parts one after the other on a 3 x 10 grid, covering as few cells "
                "as possible; some parts can share cells where one reaches over the other."
            ),
            actions=["place"],
            key_properties=["part", "rotation", "shared_cells", "neighbour_height", "in_window"],
        ),
        planner_task=PLANNER_TASK,
        action_menu=ACTION_MENU,
        levels=LEVELS,
        default_level="standard",
        conditions=SCORED_CONDITIONS,
        planners=("prior", "openai"),
        make_env=lambda level, executor: PartsOrganizationEnv(level),
        reset_options=lambda seed, level, drifted: {"episode": make_episode(seed, level)},
        failure_kind=failure_kind,
        make_prior=lambda params: PartsPriorPlanner(PartsPriorParams(**params)),
        prior_params=lambda params: PartsPriorParams(**params).as_dict(),
        scored=True,
        chat_max_tokens=64,
    )


def _stack() -> Task:
    from sim_harness.memory import SCORED_CONDITIONS
    from sim_harness.planners.stack_prior import StackPriorParams, StackPriorPlanner
    from sim_harness.stack.env import (
        ACTION_MENU,
        PLANNER_TASK,
        StackingEnv,
        failure_kind,
        make_episode,
    )
    from sim_harness.stack.sets import STONE_SETS

    return Task(
        name="stack",
        card=TaskCard(
            name="balanced-stacking",
            description=(
                "Stack five balance stones into one stable tower: +i for a stone that stays "
                "on layer i, -2 for every stone that falls; a fall of the tower ends the episode."
            ),
            actions=["stack"],
            # A stone slides on its own surface and the one under it; what it rests on is
            # the support's top, and the lean it meets adds up from every stone below.
            key_properties=[
                "surface",
                "shape",
                "size",
                "layer",
                "offset_mm",
                "support_surface",
                "support_shape",
                "support_top",
                "tower_tilt_deg",
            ],
        ),
        planner_task=PLANNER_TASK,
        action_menu=ACTION_MENU,
        levels=tuple(STONE_SETS),
        default_level="seen",
        conditions=SCORED_CONDITIONS,
        planners=("prior", "openai"),
        make_env=lambda level, executor: StackingEnv(level),
        reset_options=lambda seed, level, drifted: {"episode": make_episode(seed, level)},
        failure_kind=failure_kind,
        make_prior=lambda params: StackPriorPlanner(StackPriorParams(**params)),
        prior_params=lambda params: StackPriorParams(**params).as_dict(),
        scored=True,
        chat_max_tokens=48,
    )


TASKS: dict[str, Callable[[], Task]] = {
    "brick": _brick,
    "ball": _ball,
    "parts": _parts,
    "stack": _stack,
}


def task_named(name: str) -> Task:
    try:
        return TASKS[name]()
    except KeyError:
        raise ValueError(f"unknown task {name!r}; expected one of {', '.join(TASKS)}") from None
