"""Two replicas of the service on one database: no lost updates, no silent overwrites, one
consolidation of a space at a time, and the scheduler picks up after a crash."""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.conftest import ADMIN, experience
from tests.e2e.server import Server
from tests.synthetic import World

HEADERS = {"Authorization": f"Bearer {ADMIN}"}


@pytest.fixture
def replicas(database_url: str, tmp_path: Path) -> Iterator[tuple[Server, Server]]:
    env = {"PHYSMEM_SCHEDULER_TICK_SECONDS": "0.2", "PHYSMEM_DATA_DIR": str(tmp_path / "var")}
    first = Server(database_url, tmp_path, ADMIN, env).start()
    second = Server(database_url, tmp_path, ADMIN, env).start()
    yield first, second
    first.stop()
    second.stop()


def _lab_with_principle(
    server: Server, statement: str, when: dict[str, Any], **fields: Any
) -> dict[str, Any]:
    """A space "lab" with one AVOID principle about inserts; the principle as created."""
    httpx.post(
        server.url + "/v1/spaces", headers=HEADERS, json={"name": "lab", "task": {"name": "lab"}}
    ).raise_for_status()
    body = {"type": "AVOID", "statement": statement, "actions": ["insert"], "when": when}
    answer = httpx.post(
        server.url + "/v1/spaces/lab/principles", headers=HEADERS, json={**body, **fields}
    )
    answer.raise_for_status()
    return dict(answer.json())


def test_reinforcement_counts_survive_concurrent_writers(replicas: tuple[Server, Server]) -> None:
    a, b = replicas
    rule = _lab_with_principle(
        a, "Blocked inserts fail.", {"key": "blocked", "op": "eq", "value": True}, pinned=True
    )
    per_writer = 40

    def write(server: Server, writer: int) -> None:
        with httpx.Client(base_url=server.url, headers=HEADERS, timeout=30) as client:
            for n in range(per_writer):
                body = experience(n, episode=f"w{writer}", state={"blocked": True})
                body["client_id"] = f"w{writer}-{n}"
                assert client.post("/v1/spaces/lab/experiences", json=body).json()["rho"] == 1.0

    threads = [threading.Thread(target=write, args=(a if w % 2 else b, w)) for w in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(120)
    stored = httpx.get(f"{a.url}/v1/spaces/lab/principles/{rule['id']}", headers=HEADERS).json()
    assert stored["reinforcements"] == 8 * per_writer


def test_conflicting_edits_on_two_replicas(replicas: tuple[Server, Server]) -> None:
    a, b = replicas
    httpx.post(
        a.url + "/v1/spaces", headers=HEADERS, json={"name": "lab", "task": {"name": "lab"}}
    ).raise_for_status()
    created = httpx.post(
        a.url + "/v1/spaces/lab/principles",
        headers=HEADERS,
        json={"type": "AVOID", "statement": "Avoid it."},
    )
    path = f"/v1/spaces/lab/principles/{created.json()['id']}"
    for round_ in range(10):
        etag = httpx.get(a.url + path, headers=HEADERS).headers["etag"]
        answers: list[int] = []

        def patch(server: Server, value: float, tag: str, into: list[int]) -> None:
            headers = {**HEADERS, "If-Match": tag}
            into.append(
                httpx.patch(
                    server.url + path, json={"confidence": value}, headers=headers
                ).status_code
            )

        threads = [
            threading.Thread(target=patch, args=(s, v, etag, answers))
            for s, v in ((a, 0.1 + round_ / 100), (b, 0.5 + round_ / 100))
        ]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(30)
        assert sorted(answers) == [200, 412], answers
    history = httpx.get(a.url + path + "/history", headers=HEADERS).json()["items"]
    assert len(history) == 11  # the create and exactly one update a round


def test_one_cycle_of_a_space_at_a_time(replicas: tuple[Server, Server]) -> None:
    a, b = replicas
    for name in ("s1", "s2"):
        httpx.post(
            a.url + "/v1/spaces",
            headers=HEADERS,
            json={
                "name": name,
                "task": {"name": name},
                "config": {"consolidation_tick_seconds": 0.1},
            },
        ).raise_for_status()
    world = World(seed=9)
    for episode in range(12):
        for name, server in (("s1", a), ("s2", b)):
            items = world.episode(episode)
            httpx.post(
                f"{server.url}/v1/spaces/{name}/experiences",
                headers=HEADERS,
                json={"experiences": items},
            ).raise_for_status()
        time.sleep(0.15)
    time.sleep(1.0)
    for name in ("s1", "s2"):
        reports = httpx.get(f"{a.url}/v1/spaces/{name}/stats", headers=HEADERS).json()["reports"]
        assert len(reports) >= 2, name
        spans = sorted(
            (
                datetime.fromisoformat(r["started_at"]),
                datetime.fromisoformat(r["started_at"]) + timedelta(milliseconds=r["duration_ms"]),
            )
            for r in reports
        )
        for (_, end), (start, _) in itertools.pairwise(spans):
            assert start >= end - timedelta(milliseconds=5), f"{name}: cycles overlapped"


def test_a_restart_resumes_the_scheduler(database_url: str, tmp_path: Path) -> None:
    quiet = Server(database_url, tmp_path, ADMIN, {"PHYSMEM_SCHEDULER": "false"}).start()
    httpx.post(
        quiet.url + "/v1/spaces",
        headers=HEADERS,
        json={
            "name": "lab",
            "task": {"name": "lab"},
            "config": {"consolidation_tick_seconds": 0.1},
        },
    ).raise_for_status()
    httpx.post(
        quiet.url + "/v1/spaces/lab/experiences",
        headers=HEADERS,
        json={"experiences": World(seed=1).episode(0)},
    ).raise_for_status()
    quiet.kill()
    server = Server(database_url, tmp_path, ADMIN, {"PHYSMEM_SCHEDULER_TICK_SECONDS": "0.2"})
    server.start()
    try:
        deadline = time.monotonic() + 20
        stats: dict[str, object] = {}
        while time.monotonic() < deadline:
            stats = httpx.get(server.url + "/v1/spaces/lab/stats", headers=HEADERS).json()
            # A cycle whose drafting fails keeps the surprises for the next one: wait for
            # them to be consolidated, not for the first report.
            if stats["reports"] and stats["pending_surprises"] == 0:
                break
            time.sleep(0.2)
        assert stats["reports"], "the pending surprises were never consolidated"
        assert stats["pending_surprises"] == 0, stats["reports"][-1]
    finally:
        server.stop()


def test_links_written_by_two_replicas_at_once_land_once(
    replicas: tuple[Server, Server],
) -> None:
    a, b = replicas
    httpx.post(
        a.url + "/v1/spaces",
        headers=HEADERS,
        json={
            "name": "lab",
            "task": {"name": "lab"},
            "config": {"hindsight": {"blame_key": "blocked_by", "object_key": "color"}},
        },
    ).raise_for_status()
    episodes = 6

    def batch(episode: int) -> dict[str, object]:
        first = experience(0, episode=f"e{episode}", success=True, state={"color": "green"})
        second = experience(1, episode=f"e{episode}", success=True, caused_by=[first["client_id"]])
        third = experience(2, episode=f"e{episode}", state={"blocked_by": ["green"]})
        return {"experiences": [first, second, third]}

    def write(server: Server) -> None:
        with httpx.Client(base_url=server.url, headers=HEADERS, timeout=30) as client:
            for episode in range(episodes):
                answer = client.post("/v1/spaces/lab/experiences", json=batch(episode))
                assert answer.status_code in (200, 201), answer.text

    threads = [threading.Thread(target=write, args=(server,)) for server in (a, b, a, b)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    tiers = httpx.get(a.url + "/v1/spaces/lab/stats", headers=HEADERS).json()["tiers"]
    # Per episode one explicit link and one inferred, however many writers raced.
    assert (tiers["experiences"], tiers["consequences"]) == (3 * episodes, 2 * episodes)
    assert tiers["consequences_inferred"] == episodes


def test_contradictions_through_two_replicas_at_once_demote_a_principle_once(
    replicas: tuple[Server, Server],
) -> None:
    a, b = replicas
    rule = _lab_with_principle(
        a,
        "Lying bricks do not go in.",
        {"key": "lying", "op": "eq", "value": True},
        confidence=0.95,
        support=20,
    )
    demoted: list[str] = []

    def write(server: Server, writer: int) -> None:
        with httpx.Client(base_url=server.url, headers=HEADERS, timeout=30) as client:
            for n in range(6):  # the physics changed: lying bricks now go in
                body = experience(n, success=True, episode=f"w{writer}", state={"lying": True})
                body["client_id"] = f"w{writer}-{n}"
                answer = client.post("/v1/spaces/lab/experiences", json=body)
                assert answer.status_code == 201, answer.text
                demoted.extend(answer.json()["demoted"])

    threads = [threading.Thread(target=write, args=(a if w % 2 else b, w)) for w in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    # Under the space's lock each write sees the others' contradictions: the third of them
    # demotes it, once, whichever replica took it and whatever the scheduler's cycles did.
    assert demoted == [rule["id"]]
    history = httpx.get(
        f"{a.url}/v1/spaces/lab/hypotheses/{rule['id']}/history", headers=HEADERS
    ).json()["items"]
    assert [h["change"] for h in history].count("demote") == 1
    for server in (a, b):  # neither replica serves it any more
        context = httpx.get(
            server.url + "/v1/spaces/lab/context",
            headers=HEADERS,
            params={"action_type": "insert", "state": '{"lying": true}'},
        ).json()
        assert context["principles"] == []
