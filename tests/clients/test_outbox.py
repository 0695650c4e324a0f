"""The durable outbox: the server is down for a while, the robot keeps working, the server
comes back, and every experience arrives exactly once."""

from __future__ import annotations

import time
from pathlib import Path

from physmem_client import Experience, MemoryClient, Outbox, RetryPolicy, TaskCard
from physmem_client.episode import Episode

from tests.conftest import ADMIN
from tests.e2e.server import Server
from tests.synthetic import World

ONCE = RetryPolicy(attempts=1)


def _stored(server: Server) -> list[str]:
    with MemoryClient(server.url, ADMIN, "lab") as client:
        return [e.client_id or "" for e in client.experiences(limit=500)]


def test_outage_loses_nothing_and_duplicates_nothing(tmp_path: Path) -> None:
    server = Server(f"sqlite:///{tmp_path / 'o.db'}", tmp_path, ADMIN).start()
    try:
        with MemoryClient(server.url, ADMIN) as admin:
            admin.create_space("lab", TaskCard(name="lab"))
        client = MemoryClient(server.url, ADMIN, "lab", retry=ONCE, timeout=2.0)
        outbox = Outbox(tmp_path / "outbox.db", client, robot="r1", max_backoff=0.2)
        outbox.start()
        world = World(seed=2)
        for number in range(3):
            with Episode(outbox, str(number), robot="r1") as episode:
                for item in world.episode(number):
                    episode.record(
                        item["action"]["type"],
                        item["outcome"]["success"],
                        symbolic_state=item["symbolic_state"],
                    )
                episode.finish(True)
        assert outbox.flush(20)
        server.kill()  # the network goes away mid-deployment
        for number in range(3, 8):
            with Episode(outbox, str(number), robot="r1") as episode:
                for item in world.episode(number):
                    episode.record(
                        item["action"]["type"],
                        item["outcome"]["success"],
                        symbolic_state=item["symbolic_state"],
                    )
                episode.finish(number % 2 == 0)
        time.sleep(0.5)
        assert outbox.pending() == 5 * 7  # six experiences and one end per episode, all kept
        server.start()  # same port, same database
        assert outbox.flush(30), f"{outbox.pending()} items never went out"
        assert outbox.rejected() == []
        outbox.close()
        client.close()
        ids = _stored(server)
        assert len(ids) == 8 * 6
        assert len(set(ids)) == len(ids)
        with MemoryClient(server.url, ADMIN, "lab") as admin:
            assert admin.stats().episodes_ended == 8
    finally:
        server.stop()


def test_a_crash_before_sending_resends_on_restart(tmp_path: Path) -> None:
    server = Server(f"sqlite:///{tmp_path / 'o.db'}", tmp_path, ADMIN).start()
    try:
        with MemoryClient(server.url, ADMIN) as admin:
            admin.create_space("lab", TaskCard(name="lab"))
        path = tmp_path / "outbox.db"
        client = MemoryClient(server.url, ADMIN, "lab", retry=ONCE)
        crashed = Outbox(path, client, robot="r2")  # never started: dies with items on disk
        items = [Experience.model_validate(e) for e in World(seed=4).episode(0)]
        for item in items:
            crashed.record(item)
        crashed.record(items[0])  # a repeat of the same client_id is kept once
        del crashed
        with Outbox(path, client, robot="r2") as restarted:
            assert restarted.pending() == 6
            assert restarted.flush(20)
        client.close()
        assert sorted(_stored(server)) == sorted(i.client_id or "" for i in items)
    finally:
        server.stop()


def test_a_refused_item_does_not_block_the_rest(tmp_path: Path) -> None:
    server = Server(f"sqlite:///{tmp_path / 'o.db'}", tmp_path, ADMIN).start()
    try:
        with MemoryClient(server.url, ADMIN) as admin:
            admin.create_space("lab", TaskCard(name="lab"))
        client = MemoryClient(server.url, ADMIN, "lab", retry=ONCE)
        good = [Experience.model_validate(e) for e in World(seed=4).episode(0)]
        with Outbox(tmp_path / "outbox.db", client) as outbox:
            client.record(good[0])
            changed = good[0].model_copy(update={"step": 99})  # same client_id, other body
            outbox.record(changed)
            for item in good[1:]:
                outbox.record(item)
            assert outbox.flush(20)
            rejected = outbox.rejected()
        client.close()
        assert [r[0] for r in rejected] == [good[0].client_id]
        assert rejected[0][1].startswith("409")
        assert len(_stored(server)) == 6
    finally:
        server.stop()
