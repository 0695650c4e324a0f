"""kill -9 of a real server during concurrent writes loses no acknowledged experience and
creates no duplicate."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from tests.conftest import ADMIN, experience
from tests.e2e.server import Server

WRITERS = 8


@pytest.fixture
def server(database_url: str, tmp_path: Path) -> Iterator[Server]:
    running = Server(database_url, tmp_path, ADMIN).start()
    yield running
    running.stop()


def _writer(
    base: str,
    headers: dict[str, str],
    writer: int,
    stop: threading.Event,
    acked: set[str],
    attempted: list[dict[str, object]],
    lock: threading.Lock,
) -> None:
    with httpx.Client(base_url=base, headers=headers, timeout=5) as client:
        n = 0
        while not stop.is_set() and n < 2000:
            # Alternate single writes and small batches.
            items = [experience(n + i, episode=f"w{writer}") for i in range(1 + n % 3)]
            for item in items:
                item["client_id"] = f"w{writer}-{item['step']}"
            n += len(items)
            with lock:
                attempted.extend(items)
            body = items[0] if len(items) == 1 else {"experiences": items}
            try:
                response = client.post("/v1/spaces/lab/experiences", json=body)
            except httpx.HTTPError:
                return
            if response.status_code in (200, 201):
                with lock:
                    acked.update(str(i["client_id"]) for i in items)


def test_kill_9_during_concurrent_writes(server: Server) -> None:
    headers = {"Authorization": f"Bearer {ADMIN}"}
    httpx.post(
        server.url + "/v1/spaces", headers=headers, json={"name": "lab", "task": {"name": "lab"}}
    ).raise_for_status()
    stop = threading.Event()
    acked: set[str] = set()
    attempted: list[dict[str, object]] = []
    lock = threading.Lock()
    threads = [
        threading.Thread(
            target=_writer, args=(server.url, headers, w, stop, acked, attempted, lock)
        )
        for w in range(WRITERS)
    ]
    for thread in threads:
        thread.start()
    while len(acked) < 400 and all(t.is_alive() for t in threads):
        threading.Event().wait(0.05)
    server.kill()
    stop.set()
    for thread in threads:
        thread.join(10)
    assert len(acked) >= 400, "the writers never got going"

    server.start()
    stored: list[str] = []
    with httpx.Client(base_url=server.url, headers=headers, timeout=10) as client:
        cursor = None
        while True:
            params = {"limit": 500, **({"cursor": cursor} if cursor else {})}
            page = client.get("/v1/spaces/lab/experiences", params=params).json()
            stored += [e["client_id"] for e in page["items"]]
            if (cursor := page["next_cursor"]) is None:
                break
        assert len(stored) == len(set(stored)), "a duplicate was stored"
        assert acked <= set(stored), f"lost {len(acked - set(stored))} acknowledged writes"
        # Every retry, acknowledged or not, lands at most once.
        for start in range(0, len(attempted), 500):
            chunk = attempted[start : start + 500]
            answer = client.post("/v1/spaces/lab/experiences", json={"experiences": chunk})
            assert answer.status_code in (200, 201), answer.text[:300]
        total = client.get("/v1/spaces/lab/stats").json()["tiers"]["experiences"]
        assert total == len({str(i["client_id"]) for i in attempted})
