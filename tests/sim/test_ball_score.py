"""Ball navigation scoring and episode ends, against hand-made cases, and the environment's
accounting of a short scripted episode."""

from __future__ import annotations

import pytest

from sim_harness.ball.env import BallEpisode, BallNavigationEnv
from sim_harness.ball.menu import push_for
from sim_harness.ball.score import StepEvents, finished, step_score


@pytest.mark.parametrize(
    ("events", "score"),
    [
        (StepEvents(1, unsafe=True), -2),
        (StepEvents(1, unsafe=False, travelled_mm=3.0), 0),
        (StepEvents(1, unsafe=False, travelled_mm=120.0), 1),
        (StepEvents(2, unsafe=False, travelled_mm=120.0, collided=True), -1),
        (StepEvents(2, unsafe=False, travelled_mm=200.0, through_hole=True), 4),
        # On the target at step 4: moved +1, +5, and 2 x (6 - 4).
        (StepEvents(4, unsafe=False, travelled_mm=300.0, on_target=True), 10),
        (StepEvents(6, unsafe=False, travelled_mm=300.0, on_target=True), 6),
        (StepEvents(1, unsafe=False, travelled_mm=300.0, on_target=True), 16),
    ],
)
def test_step_scores(events: StepEvents, score: int) -> None:
    assert step_score(events) == score


def test_episode_ends() -> None:
    moving = StepEvents(2, unsafe=False, travelled_mm=100.0)
    assert not finished(moving, 0)
    assert finished(StepEvents(2, unsafe=False, on_target=True), 0)
    assert finished(StepEvents(3, unsafe=True), 3)
    assert not finished(StepEvents(3, unsafe=True), 2)
    assert finished(StepEvents(6, unsafe=False), 0)
    assert finished(StepEvents(2, unsafe=False, off_table=True), 0)
    assert finished(StepEvents(2, unsafe=False, stuck=True), 0)


def _env_at(x: float, y: float) -> BallNavigationEnv:
    env = BallNavigationEnv("soccer")
    env.reset(options={"episode": BallEpisode("soccer", (x, y), noise_seed=1)})
    return env


def test_three_unsafe_outputs_in_a_row_end_the_episode_at_minus_six() -> None:
    env = _env_at(150, 200)
    unsafe = 'push("left", "right", 200, 5, 200, 150, "low")'  # starts at the table's edge
    for number in range(3):
        _, reward, terminated, truncated, info = env.step(unsafe)
        assert reward == -2
        assert info["fail_tag"] == "unsafe"
        assert info["error_code"] == -1
        assert truncated == (number == 2)
        assert not terminated
    assert info["score"] == -6


def test_through_the_hole_scores_and_the_state_is_the_candidates() -> None:
    env = _env_at(230, 440)  # in front of the hole
    push = push_for((230, 440), "hole", "medium", "short")
    offered = {text: state for text, state, _ in env._candidates()}
    assert push.text in offered
    _, reward, _, _, info = env.step(push.text)
    assert info["symbolic_state"] == offered[push.text]
    assert info["symbolic_state"]["speed_mm_s"] == 300
    assert info["ball"][0] > 340  # past the archway
    assert reward == 1 + 3
    assert info["progress"] is True
    assert info["args"]["speed"] == "medium"


def test_an_unreadable_push_is_an_unsafe_output() -> None:
    env = _env_at(150, 200)
    _, reward, _, _, info = env.step("push the ball please")
    assert reward == -2
    assert info["symbolic_state"]["aim"] == "none"
