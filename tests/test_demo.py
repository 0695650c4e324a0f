"""`physmem demo`: the stacking world's laws, and one real run against a service on loopback."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from physmem_client import MemoryClient
from physmem_client.launcher import local_service

from service.cli import main
from service.demo.run import HEAVY_HIGH, stale
from service.demo.world import Box, World, breaks, choose

HEAVY = Box("a", "heavy", fragile=False, color="red")
LIGHT = Box("b", "light", fragile=False, color="red")
FRAGILE = Box("c", "light", fragile=True, color="blue")
HEAVY_FRAGILE = Box("d", "heavy", fragile=True, color="blue")


@pytest.mark.parametrize(
    ("box", "layer", "changed", "fails"),
    [
        (HEAVY, 1, False, False),
        (HEAVY, 2, False, False),
        (HEAVY, 3, False, True),
        (HEAVY, 5, False, True),
        (LIGHT, 5, False, False),
        (FRAGILE, 4, False, False),
        (HEAVY_FRAGILE, 3, False, True),
        (HEAVY, 5, True, False),
        (LIGHT, 3, True, False),
        (FRAGILE, 1, True, True),
        (FRAGILE, 5, True, True),
        (HEAVY_FRAGILE, 2, True, True),
    ],
)
def test_the_law_before_and_after_the_change(
    box: Box, layer: int, changed: bool, fails: bool
) -> None:
    assert breaks(box, layer, changed) is fails


def test_placements_go_against_the_law_about_5_percent_of_the_time() -> None:
    world = World(seed=3)
    crushed = sum(not world.place(HEAVY, 4) for _ in range(2000)) / 2000
    held = sum(world.place(LIGHT, 4) for _ in range(2000)) / 2000
    assert 0.92 < crushed < 0.98
    assert 0.92 < held < 0.98


def test_the_planner_avoids_what_memory_warns_against_while_it_can() -> None:
    rng = random.Random(0)
    heavy_warned = lambda state: state["weight"] == "heavy"  # noqa: E731
    for _ in range(20):
        assert choose([HEAVY, LIGHT, HEAVY_FRAGILE], 4, heavy_warned, rng) is LIGHT
    every_box = {choose([HEAVY, HEAVY_FRAGILE], 4, heavy_warned, rng).name for _ in range(40)}
    assert every_box == {"a", "d"}  # nothing left that memory allows: any box
    assert {choose([HEAVY, LIGHT], 4, lambda _: False, rng).name for _ in range(40)} == {"a", "b"}


def test_a_run_learns_the_law_and_drops_it_when_the_physics_change(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "demo.png"
    with local_service() as (url, key):
        assert main(["demo", "--server", url, "--key", "pm_not_a_key", "--quiet"]) == 1
        code = main(
            [
                "demo",
                "--server",
                url,
                "--key",
                key,
                "--episodes",
                "24",
                "--seed",
                "1",
                "--out",
                str(png),
            ]
        )
        with MemoryClient(url, key) as memory:
            (space,) = memory.list_spaces()
            memory.space = space.name
            rules = memory.rules("hypothesis") + memory.rules("principle")
            served = memory.context(action_type="place", state=HEAVY_HIGH).principles
    out = capsys.readouterr().out
    assert code == 0
    lines = out.splitlines()
    change = next(i for i, line in enumerate(lines) if "THE PHYSICS CHANGE" in line)
    law = [r for r in rules if stale(r.expect, r.when) and "layer" in r.statement]
    assert law, [r.statement for r in rules]
    promoted = [
        i for i, line in enumerate(lines) if "PROMOTED" in line and law[0].statement in line
    ]
    demoted = [i for i, line in enumerate(lines) if "DEMOTED" in line and law[0].statement in line]
    assert promoted, out
    assert promoted[0] < change, out
    assert demoted, out
    assert demoted[0] > change, out
    # What the service holds after the run agrees with what was narrated: the law is no
    # longer a principle, and nothing served says a sturdy heavy box high up falls.
    assert space.episodes_ended == 24
    assert not any(r.tier == "principle" and r.status == "active" for r in law)
    assert not any(stale(p.expect, p.when) for p in served)
    assert lines[-1].startswith("summary: first principle after episode")
    assert "stale principle demoted after the change: yes" in lines[-1]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
