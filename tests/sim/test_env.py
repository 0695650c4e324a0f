"""The Gymnasium environment and the `prior` planner."""

from __future__ import annotations

import random
import statistics
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env

from sim_harness.bricks.env import BrickInsertionEnv
from sim_harness.bricks.generator import generate
from sim_harness.memory import ORACLE_RULES, InProcessRules, Memory, Vote
from sim_harness.planners.prior import PriorParams, PriorPlanner
from sim_harness.runner import episode_seed


def test_the_environment_follows_the_gymnasium_api() -> None:
    env = BrickInsertionEnv("medium")
    check_env(env, skip_render_check=True)
    observation, info = env.reset(seed=4)
    assert env.observation_space.contains(observation)
    assert "In the hand: nothing." in observation["text"]
    assert all(len(c) == 3 for c in info["candidates"])
    text, state, _ = info["candidates"][0]
    assert state["action_type"] == "pick"
    observation, reward, _, _, info = env.step(text)
    assert set(info) >= {"symbolic_state", "error_code", "progress", "success", "candidates"}
    assert set(info["symbolic_state"]) >= {
        "action_type",
        "target_signature",
        "holding_signature",
        "dependencies_satisfied",
        "target_blocked_by_colors",
        "remaining_pieces",
        "progress",
    }
    assert reward == float(info["success"])


def test_the_observation_does_not_reveal_the_dependencies() -> None:
    env = BrickInsertionEnv("hard")
    for seed in range(20):
        observation, _ = env.reset(seed=seed)
        text = observation["text"].lower()
        for hidden in ("block", "depend", "before", "after", "first", "ready"):
            assert hidden not in text


def test_an_unreadable_action_is_an_invalid_one() -> None:
    env = BrickInsertionEnv("easy")
    env.reset(seed=1)
    _, _, terminated, _, info = env.step("dance")
    assert info["error_code"] == -1
    assert not terminated


def _rate(difficulty: str, episodes: int, memory: Memory, params: PriorParams) -> float:
    env = BrickInsertionEnv(difficulty)
    planner = PriorPlanner(params)
    wins = []
    for index in range(episodes):
        episode = generate(episode_seed(9, index), difficulty)
        _, info = env.reset(options={"episode": episode})
        rng = random.Random(index)
        history: list[tuple[str, bool]] = []
        while True:
            choice = planner.choose(info["candidates"], history, memory, rng)
            _, _, terminated, truncated, info = env.step(choice.text)
            history.append((info["action"], info["error_code"] == 0 and info["progress"]))
            if terminated or truncated:
                wins.append(bool(info["success"]))
                break
    return statistics.fmean(wins)


@pytest.mark.parametrize(
    ("difficulty", "paper"), [("easy", 0.83), ("medium", 0.53), ("hard", 0.28)]
)
def test_without_memory_the_prior_lands_near_the_papers_no_memory_rates(
    difficulty: str, paper: float
) -> None:
    assert abs(_rate(difficulty, 300, Memory(), PriorParams()) - paper) <= 0.08


def test_a_planner_that_follows_the_true_laws_meets_the_step_limit() -> None:
    assert _rate("hard", 100, InProcessRules(ORACLE_RULES), PriorParams()) >= 0.75


def test_memory_that_tells_the_truth_helps_and_compliance_scales_it() -> None:
    alone = _rate("medium", 150, Memory(), PriorParams())
    helped = _rate("medium", 150, InProcessRules(ORACLE_RULES), PriorParams())
    deaf = _rate("medium", 150, InProcessRules(ORACLE_RULES), PriorParams(compliance=0.0))
    assert helped >= alone + 0.2
    assert abs(deaf - alone) <= 0.05


def test_a_hypothesis_weighs_less_than_a_principle() -> None:
    planner = PriorPlanner(PriorParams(grounding_noise=0.0, compliance=1.0))
    candidates = [
        ("insert red", {"action_type": "insert", "target_orientation": "upright"}, None),
        ("put down red", {"action_type": "putdown"}, None),
    ]

    class Says(Memory):
        def __init__(self, testing: bool) -> None:
            self.testing = testing

        def votes(
            self,
            action_type: str,
            text: str,
            state: Mapping[str, Any],
            seen: Mapping[str, Any] | None = None,
        ) -> list[Vote]:
            if action_type != "insert":
                return []
            return [
                Vote(
                    "failure",
                    1.0,
                    self.testing,
                    "r1",
                    "hypothesis" if self.testing else "principle",
                )
            ]

    def inserts(memory: Memory) -> float:
        rng = random.Random(0)
        picks = [planner.choose(candidates, [], memory, rng) for _ in range(2000)]
        return sum(p.text == "insert red" for p in picks) / len(picks)

    assert inserts(Memory()) > inserts(Says(testing=True)) > inserts(Says(testing=False))
    chosen = planner.choose(candidates, [], Says(testing=False), random.Random(1))
    if chosen.text == "insert red":
        assert chosen.applied == (("principle", "r1"),)


def test_gymnasium_registration() -> None:
    import sim_harness  # noqa: F401  (registers the environment)

    env = gym.make("PhysMemBricks-v0", difficulty="easy")
    observation, _ = env.reset(seed=2)
    assert "On the table" in observation["text"]
    env.close()


def test_taking_out_a_brick_that_went_in_too_early_names_the_bricks_it_blocked() -> None:
    env = BrickInsertionEnv("medium")
    checked = 0
    for seed in range(40):
        env.reset(seed=seed)
        world = env.world
        assert world is not None
        early = [
            c
            for c in world.board.colors
            if not world.board.before[c] <= world.inserted
            and world.location(c) == "table"
            and c not in world.lying
        ]
        if not early or world.board.above(early[0], world.inserted):
            continue
        color = early[0]
        env.step(f"pick up {color}")
        _, _, _, _, info = env.step(f"insert {color}")
        if not info["progress"]:
            continue
        assert info["in_the_way_of"] == []  # an insert takes nothing out
        _, _, _, _, info = env.step(f"pick up {color}")
        missing = {c for c in world.board.before[color] if c not in world.inserted}
        assert missing
        assert set(info["in_the_way_of"]) == missing
        checked += 1
    assert checked >= 3
