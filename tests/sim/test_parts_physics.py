"""Parts organization physics in MuJoCo: parts that overlap collide, an overhang reaches over
a foot (in that order only), and the least packing the score counts on can be reached."""

from __future__ import annotations

import pytest

from sim_harness.parts.env import PartsOrganizationEnv, bounds
from sim_harness.parts.menu import Plan
from sim_harness.parts.physics import check
from sim_harness.parts.shapes import ORDER, PARTS
from sim_harness.parts.tray import place

BLACK_U_OPEN_RIGHT = place(PARTS["black-U"], 180, (0, 2))  # its low [a,c] in column 4
WHITE_U_OVER_IT = place(PARTS["white-U"], 0, (0, 3))  # its raised [a,c] in column 4


def test_a_part_alone_settles_flat() -> None:
    for name in ORDER:
        outcome = check([], place(PARTS[name], 90, (0, 0)))
        assert outcome.safe, name
        assert outcome.tilt_deg < 1.0


def test_parts_that_overlap_collide() -> None:
    red_l = place(PARTS["red-L"], 0, (0, 0))
    outcome = check([red_l], place(PARTS["red-q"], 0, (0, 0)))
    assert not outcome.safe
    assert outcome.tag == "collision"
    assert outcome.blocked_at_mm == pytest.approx(30.0, abs=1.5)  # it sat on the L's top


def test_an_overhang_fits_over_a_foot_in_the_shared_cells() -> None:
    shared = set(BLACK_U_OPEN_RIGHT.cells) & set(WHITE_U_OVER_IT.cells)
    assert len(shared) == 2
    assert check([BLACK_U_OPEN_RIGHT], WHITE_U_OVER_IT).safe


def test_a_foot_cannot_go_in_under_an_overhang_already_placed() -> None:
    outcome = check([WHITE_U_OVER_IT], BLACK_U_OPEN_RIGHT)
    assert outcome.tag == "collision"
    assert outcome.blocked_at_mm > 20  # it met the overhang on the way down


def test_the_wrong_side_of_the_overhang_collides() -> None:
    # At 180 degrees the white U's full [b,d] lands on the black U's low feet.
    assert not check([BLACK_U_OPEN_RIGHT], place(PARTS["white-U"], 180, (0, 3))).safe


# Hand-made packings that share every overhang cell with a foot: (rotation, anchor) per part.
LEAST = {
    "standard": [(0, (0, 0)), (180, (0, 2)), (0, (0, 3)), (0, (0, 5)), (90, (1, 2)), (90, (1, 0))],
    "ood": [(270, (0, 0)), (180, (0, 6)), (0, (0, 7)), (270, (0, 2)), (0, (0, 9)), (0, (1, 1))],
}


@pytest.mark.parametrize("level", ["standard", "ood"])
def test_the_least_packing_is_reachable_and_scores_full_marks(level: str) -> None:
    env = PartsOrganizationEnv(level)
    env.reset()
    info: dict[str, object] = {}
    for name, (rotation, anchor) in zip(ORDER, LEAST[level], strict=True):
        info = env.step(Plan(PARTS[name], rotation, anchor).text)[4]
        assert info["fail_tag"] is None, name
    assert info["occupancy"] == bounds(level)[0]
    assert info["packing_score"] == 5.0
    assert info["success"] is True
    assert info["score"] == 6 + 5.0
