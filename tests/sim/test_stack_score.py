"""Balanced stacking scoring and episode rules against hand-made cases, and an episode run
through the env with scripted placements."""

from __future__ import annotations

import pytest

from sim_harness.stack.env import StackEpisode, StackingEnv, parse
from sim_harness.stack.menu import action_text
from sim_harness.stack.score import PlacementEvents, finished, step_score, succeeded
from sim_harness.stack.stones import stone


@pytest.mark.parametrize(
    ("events", "score"),
    [
        (PlacementEvents(1), 1),
        (PlacementEvents(4), 4),
        (PlacementEvents(5), 5),
        (PlacementEvents(2, fallen=1), -2),
        (PlacementEvents(4, fallen=3), -6),
        (PlacementEvents(3, invalid=True), 0),
    ],
)
def test_a_stone_that_stays_on_layer_i_scores_i_and_each_fallen_one_minus_two(
    events: PlacementEvents, score: int
) -> None:
    assert step_score(events) == score


def test_an_episode_ends_on_a_collapse_five_stones_eight_placements_or_three_invalid() -> None:
    assert not finished(PlacementEvents(2, fallen=1), 0)  # it alone fell: try again
    assert finished(PlacementEvents(3, fallen=3, collapsed=True), 0)
    assert finished(PlacementEvents(3, fallen=1, placements=8), 0)
    assert finished(PlacementEvents(5), 0)
    assert succeeded(PlacementEvents(5))
    assert not succeeded(PlacementEvents(5, fallen=1))
    assert not finished(PlacementEvents(4), 0)
    assert not finished(PlacementEvents(3, invalid=True), 2)
    assert finished(PlacementEvents(3, invalid=True), 3)


def _episode(*names: str) -> StackEpisode:
    return StackEpisode("seen", tuple(stone(*n.split()) for n in names), 5)


def test_a_good_tower_scores_fifteen_and_succeeds() -> None:
    episode = _episode("3M SQR L", "BLK SQR M", "WOOD HEX S", "WHT HEX M", "3M OVAL M")
    env = StackingEnv("seen")
    _, info = env.reset(options={"episode": episode})
    assert len(info["candidates"]) == 5  # the base: each stone, on the mark
    total = 0.0
    for item in episode.stones:
        _, reward, terminated, truncated, info = env.step(action_text(item, 0))
        total += reward
    assert terminated
    assert not truncated
    assert info["success"]
    assert info["score"] == total == 1 + 2 + 3 + 4 + 5


def test_a_stone_that_falls_alone_scores_minus_two_and_goes_back_to_the_table() -> None:
    episode = _episode("3M OVAL L", "3M SQR S", "BLK SQR M", "WHT HEX M", "WOOD HEX S")
    env = StackingEnv("seen")
    _, info = env.reset(options={"episode": episode})
    _, first, _, _, info = env.step(action_text(episode.stones[0], 0))
    assert first == 1
    assert len(info["candidates"]) == 4 * 3  # four stones left, three offsets each
    _, reward, terminated, truncated, info = env.step(action_text(episode.stones[1], 0))
    assert reward == -2
    assert not truncated
    assert not terminated
    assert info["score"] == -1
    assert info["fail_tag"] == "fell"
    assert len(info["candidates"]) == 4 * 3  # the fallen stone is offered again
    state = info["symbolic_state"]
    assert state["support_shape"] == "OVAL"
    assert state["support_top"] == "curved"
    assert (state["surface"], state["shape"], state["size"], state["orientation"]) == (
        "3M", "SQR", "S", "C"
    )  # fmt: skip
    assert not {"com_shift", "top_tilt", "stone"} & set(state)  # the hidden physics


def test_a_stone_that_brings_the_tower_down_ends_the_episode() -> None:
    episode = _episode("PAINT SQR L", "PAINT SQR M", "WOOD SQR L", "WHT HEX M", "WOOD HEX S")
    env = StackingEnv("seen")
    env.reset(options={"episode": episode})
    env.step(action_text(episode.stones[0], 0))
    env.step(action_text(episode.stones[1], 15))
    _, reward, terminated, truncated, info = env.step(action_text(episode.stones[2], 30))
    assert info["fail_tag"] == "collapse"
    assert reward <= -4  # the large box and the medium one under it, at least
    assert truncated
    assert not terminated


def test_an_output_that_names_no_offered_placement_places_nothing() -> None:
    episode = _episode("3M SQR L", "BLK SQR M", "WOOD HEX S", "WHT HEX M", "3M OVAL M")
    env = StackingEnv("seen")
    env.reset(options={"episode": episode})
    for _ in range(2):
        _, reward, terminated, truncated, info = env.step('stack("NO_SUCH_STONE", 0)')
        assert (reward, terminated, truncated, info["error_code"]) == (0, False, False, -1)
    _, _, _, truncated, info = env.step("topple it")
    assert truncated
    assert info["fail_tag"] == "invalid"
    assert parse('stack("3M_SQR_L_C", 15)') == ("3M_SQR_L_C", 15)
    assert parse("stack(3M, 15)") is None
