"""Parts organization scoring and plans against hand-made cases: the packing score, the
feedback per placement, the failure limits, invalid plans, and what the state shows."""

from __future__ import annotations

import pytest

from sim_harness.parts.env import PartsOrganizationEnv, bounds
from sim_harness.parts.menu import Plan, candidates, parse, state
from sim_harness.parts.score import feedback, packing_score
from sim_harness.parts.shapes import ORDER, PARTS
from sim_harness.parts.tray import PREPLACED, Tray, place


def test_the_packing_score_runs_from_five_at_the_least_to_zero_at_the_most() -> None:
    assert bounds("standard") == (16, 19)
    assert bounds("ood") == (22, 25)
    assert packing_score(16, 16, 19) == 5.0
    assert packing_score(19, 16, 19) == 0.0
    assert packing_score(17, 16, 19) == pytest.approx(5 - 5 / 3)
    assert packing_score(12, 16, 19) == 5.0  # clipped
    assert packing_score(21, 16, 19) == 0.0


def test_feedback_per_placement() -> None:
    assert feedback(None) == 1
    assert feedback("collision") == -1
    assert feedback("not_flat") == -1
    assert feedback("invalid") == -2


def test_the_window_is_three_columns_past_the_occupied_span() -> None:
    assert Tray().window() == (0, 3)
    assert Tray([place(PARTS["red-L"], 0, (0, 0))]).window() == (0, 4)
    assert Tray(list(PREPLACED)).window() == (0, 8)  # columns 3-6 taken (1-based)


def test_a_placement_outside_the_window_is_invalid_and_never_reaches_the_tray() -> None:
    env = PartsOrganizationEnv()
    _, info = env.reset()
    outside = Plan(PARTS["red-L"], 0, (0, 3)).text  # columns 4-5 of an empty tray
    assert {t: s for t, s, _ in info["candidates"]}[outside]["in_window"] is False
    _, reward, _, _, info = env.step(outside)
    assert (reward, info["error_code"], info["fail_tag"]) == (-2, -2, "invalid")
    assert env.tray.occupied() == set()


def test_cells_that_are_not_the_parts_shape_are_an_invalid_plan() -> None:
    part = PARTS["black-I"]
    assert parse("place(10, 11, rotation=0)", part) is None  # wraps past the right edge
    assert parse("place(21, 31, rotation=0)", part) is None  # past the last row
    assert parse("place(1, 11, rotation=45)", part) is None
    assert parse("place(1, 11, rotation=0)", part) == Plan(part, 0, (0, 0))
    assert parse("place(1, 11, rotation=180)", part) == Plan(part, 180, (0, -1))


def test_three_failures_skip_a_part_and_five_end_the_episode() -> None:
    env = PartsOrganizationEnv()
    env.reset()
    bad = "place(40, rotation=0)"
    for _ in range(3):
        _, _, terminated, truncated, info = env.step(bad)
        assert not terminated
        assert not truncated
    assert env.skipped == ["red-L"]
    assert ORDER[env.index] == "black-U"
    env.step(bad)
    _, _, terminated, truncated, info = env.step(bad)
    assert truncated
    assert not terminated
    assert info["score"] == -10
    assert info["packing_score"] == 0.0
    assert info["success"] is False


def test_a_packing_with_no_shared_cell_completes_without_success() -> None:
    env = PartsOrganizationEnv()
    env.reset()
    plans = [(0, (0, 0)), (0, (0, 2)), (0, (0, 4)), (0, (0, 6)), (0, (0, 8)), (90, (1, 8))]
    for name, (rotation, anchor) in zip(ORDER, plans, strict=True):
        _, _, _, truncated, info = env.step(Plan(PARTS[name], rotation, anchor).text)
    assert info["occupancy"] == 19
    assert (info["score"], info["success"], truncated) == (6.0, False, True)


def test_the_state_shows_the_shared_cells_and_the_neighbours_height_not_the_profile() -> None:
    tray = Tray([place(PARTS["black-U"], 180, (0, 2))])
    over = state(tray, Plan(PARTS["white-U"], 0, (0, 3)))
    assert over["shared_cells"] == 2
    assert over["new_cells"] == 2
    assert over["shared_region"] == "ac"
    assert over["neighbour"] == "black-U"
    assert over["neighbour_region"] == "ac"
    assert over["neighbour_height"] == 1
    assert over["shared_floor_taken"] is True
    assert over["in_window"] is True
    on_top = state(tray, Plan(PARTS["white-U"], 0, (0, 2)))
    assert on_top["shared_cells"] == 4
    assert on_top["neighbour_height"] == 3
    assert not any(isinstance(v, (tuple, dict)) for v in over.values())


def test_the_menu_offers_the_window_and_its_near_misses() -> None:
    offered = candidates(Tray(), PARTS["red-L"])
    states = [s for _, s, _ in offered]
    assert len({t for t, _, _ in offered}) == len(offered)
    assert {s["rotation"] for s in states} == {0, 90, 180, 270}
    assert any(s["in_window"] for s in states)
    assert any(not s["in_grid"] for s in states)  # spilling past the bottom row
    assert max(s["columns_from_boundary"] for s in states) == 4
