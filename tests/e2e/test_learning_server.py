"""End to end over a real uvicorn: the loop learns hidden rules, drops a stale one, and the
in-process scheduler consolidates without being asked."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from tests.conftest import ADMIN
from tests.e2e.server import Server
from tests.synthetic import (
    World,
    contradicts_blocking,
    play,
    served_principles,
    serves_blocked_rule,
    truth,
)


@pytest.fixture
def client(database_url: str, tmp_path: Path) -> Iterator[httpx.Client]:
    server = Server(
        database_url, tmp_path, ADMIN, {"PHYSMEM_SCHEDULER_TICK_SECONDS": "0.3"}
    ).start()
    with httpx.Client(
        base_url=server.url, headers={"Authorization": f"Bearer {ADMIN}"}, timeout=30
    ) as http:
        yield http
    server.stop()


def test_learns_then_unlearns_over_http(client: httpx.Client) -> None:
    client.post(
        "/v1/spaces",
        json={
            "name": "syn",
            "task": {"name": "syn"},
            "config": {"consolidation_tick_seconds": 3600},
        },
    ).raise_for_status()
    world = World(seed=11)
    for episode in range(30):
        play(client, "syn", world, episode)
    served = served_principles(client, "syn")
    assert {"key": "target_blocked_by_colors", "op": "nonempty"} in [p["when"] for p in served]
    assert all(truth(p) >= 0.95 for p in served), [p["statement"] for p in served]
    world.blocking_matters = False
    contradictions = 0
    for episode in range(30, 60):
        items = world.episode(episode)
        contradictions += contradicts_blocking(items)
        play(client, "syn", world, episode, items=items)
        if not serves_blocked_rule(client, "syn"):
            break
    assert not serves_blocked_rule(client, "syn")
    assert contradictions <= 6
    assert all(truth(p, blocking_matters=False) >= 0.95 for p in served_principles(client, "syn"))


def test_the_scheduler_consolidates_by_itself(client: httpx.Client) -> None:
    client.post(
        "/v1/spaces",
        json={
            "name": "auto",
            "task": {"name": "auto"},
            "config": {"consolidation_tick_seconds": 0.2},
        },
    ).raise_for_status()
    world = World(seed=11)
    deadline = time.monotonic() + 60
    episode = 0
    while time.monotonic() < deadline and not serves_blocked_rule(client, "auto"):
        if episode < 60:
            play(client, "auto", world, episode, consolidate=False)
            episode += 1
        time.sleep(0.4)
    assert serves_blocked_rule(client, "auto"), f"not learned after {episode} episodes"
    reports = client.get("/v1/spaces/auto/stats").json()["reports"]
    assert reports
    assert {r["trigger"] for r in reports} <= {"surprise", "interval"}
