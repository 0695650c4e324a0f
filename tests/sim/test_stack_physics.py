"""Balanced stacking physics in MuJoCo: friction on a sloping top, an egg as a base, an
offset past the support's edge, and a tower of flat stones that stands."""

from __future__ import annotations

from sim_harness.stack.physics import Tower
from sim_harness.stack.stones import stone


def _stack(*placements: tuple[str, float]) -> list[tuple[int, ...]]:
    """Place stones ("SURFACE SHAPE SIZE", offset mm along x from the stone below) one on
    another; what fell at each placement."""
    stones = [stone(*name.split()) for name, _ in placements]
    tower = Tower(stones)
    fallen = []
    for index, (_, offset) in enumerate(placements):
        x = y = 0.0
        if index:
            x, y, _ = tower.position_mm(index - 1)
        fallen.append(tower.place(index, x + offset, y).fallen)
    return fallen


def test_a_high_friction_stone_holds_on_a_pentagons_slope_where_a_painted_one_slides() -> None:
    assert _stack(("WOOD PENT L", 0), ("3M SQR S", 0)) == [(), ()]
    assert _stack(("WOOD PENT L", 0), ("PAINT SQR S", 0)) == [(), (1,)]


def test_an_egg_as_the_base_topples_what_is_put_on_it_even_with_the_best_grip() -> None:
    assert _stack(("3M OVAL L", 0), ("3M SQR S", 0))[1] == (1,)
    assert _stack(("3M SQR L", 0), ("3M SQR S", 0))[1] == ()  # a box base holds it


def test_a_stone_set_past_the_supports_edge_falls_and_one_on_its_middle_stays() -> None:
    assert _stack(("3M SQR S", 0), ("3M SQR M", 35))[1] == (1,)
    assert _stack(("3M SQR S", 0), ("3M SQR M", 0))[1] == ()


def test_nothing_stands_on_a_lying_bars_ridge() -> None:
    assert _stack(("WHT DMND_H L", 0), ("3M SQR M", 0))[1] == (1,)


def test_a_tower_of_flat_stones_big_first_stands_five_high() -> None:
    fallen = _stack(
        ("3M SQR L", 0), ("BLK SQR M", 0), ("WOOD HEX S", 0), ("WHT HEX M", 0), ("3M OVAL M", 0)
    )
    assert fallen == [(), (), (), (), ()]
