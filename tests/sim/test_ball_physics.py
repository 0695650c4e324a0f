"""Ball navigation physics in MuJoCo: how far a push sends each ball, and the bottom block."""

from __future__ import annotations

import pytest

from sim_harness.ball.physics import Table
from sim_harness.ball.scene import BALLS

# An open stretch of the table, left of the archway: the ball is pushed straight down.
BALL_AT = (150.0, 100.0)


def _travel(ball: str, speed: float, stroke: float = 150.0) -> float:
    table = Table(BALLS[ball])
    table.place(*BALL_AT)
    x, y = BALL_AT
    outcome = table.push((x, y - 50), (x, y - 50 + stroke), speed)
    assert not outcome.collided
    assert not outcome.off_table
    return outcome.travelled_mm


@pytest.mark.parametrize("ball", ["soccer", "tennis", "plastic"])
def test_a_ball_pushed_harder_goes_farther(ball: str) -> None:
    low, medium, high = (_travel(ball, speed) for speed in (150, 300, 450))
    assert medium > low + 40
    assert high > medium + 40


def test_the_tennis_ball_stops_sooner_and_the_plastic_one_later() -> None:
    for speed in (150, 300):
        soccer = _travel("soccer", speed)
        assert _travel("tennis", speed) < soccer - 30
        assert _travel("plastic", speed) > soccer + 20


def test_a_fast_ball_rolls_up_onto_the_bottom_block_and_sticks_a_slow_one_rolls_back() -> None:
    table = Table(BALLS["soccer"])
    outcomes = {}
    for speed in (150, 300, 450):
        table.place(700, 520)  # above the low bottom block (y 700-830), pushed down at it
        outcomes[speed] = table.push((700, 470), (700, 620), speed)
    assert outcomes[450].stuck
    assert outcomes[450].end[1] > 700
    for speed in (150, 300):
        assert not outcomes[speed].stuck
        assert outcomes[speed].bounced  # up its ramp and back down
        assert outcomes[speed].end[1] < 640


def test_the_ball_goes_through_the_hole_and_the_wall_stops_it_elsewhere() -> None:
    table = Table(BALLS["soccer"])
    table.place(230, 440)  # in front of the hole
    through = table.push((180, 440), (280, 440), 300)
    assert through.end[0] > 340
    assert not through.collided
    table.place(230, 200)  # in front of the wall above the hole
    walled = table.push((180, 200), (330, 200), 150)
    assert walled.bounced
    assert walled.end[0] < 300
    assert not walled.off_table  # the arm stops when it presses the ball against the wall


def test_a_stroke_into_an_obstacle_is_a_collision() -> None:
    table = Table(BALLS["soccer"])
    table.place(150, 440)
    swept = table.push((200, 300), (330, 300), 150)  # the pusher alone, into the archway
    assert swept.collided
    assert swept.travelled_mm < 1
