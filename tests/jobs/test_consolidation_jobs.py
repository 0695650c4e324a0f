"""Jobs: which spaces are due, one cycle per space at a time, and the tick."""

from __future__ import annotations

import threading
import time
from datetime import UTC, datetime, timedelta
from typing import Any

import pytest

from service.db.base import utcnow
from service.db.engine import build_engine
from service.db.session import Database
from service.jobs.consolidation import Consolidator, due
from service.jobs.locks import SpaceLocks
from service.metrics import Metrics
from service.models import Space
from service.settings import Settings
from tests.conftest import Api
from tests.synthetic import World, play


def _space(**fields: object) -> Space:
    values: dict[str, object] = {
        "name": "s",
        "task": {"name": "s"},
        "config": {"consolidation_tick_seconds": 10},
        "episodes_ended": 0,
        "last_consolidated_episode": 0,
        "pending_surprises": 0,
        "last_consolidated_at": None,
        **fields,
    }
    return Space(**values)


def test_due_by_surprise_is_debounced_and_by_interval_is_not() -> None:
    now = utcnow()
    assert due(_space(), now) is None
    assert due(_space(pending_surprises=1), now) == "surprise"
    recent = now - timedelta(seconds=5)
    assert due(_space(pending_surprises=1, last_consolidated_at=recent), now) is None
    assert (
        due(_space(pending_surprises=1, last_consolidated_at=recent), now + timedelta(seconds=6))
        == "surprise"
    )
    assert due(_space(episodes_ended=50, last_consolidated_at=recent), now) == "interval"


def _consolidator(settings: Settings) -> Consolidator:
    database = Database(build_engine(settings))
    return Consolidator(
        database, SpaceLocks(database.engine, settings.data_dir / "locks"), Metrics()
    )


def test_the_lock_admits_one_worker_per_space(api: Api, app_settings: Settings) -> None:
    first, second = _consolidator(app_settings), _consolidator(app_settings)
    with first.locks.hold(1) as held:
        assert held
        with second.locks.hold(1) as other:
            assert not other
        with second.locks.hold(2) as different_space:
            assert different_space
    with second.locks.hold(1) as free_again:
        assert free_again
    first.database.dispose()
    second.database.dispose()


def test_concurrent_ticks_consolidate_each_space_once(api: Api, app_settings: Settings) -> None:
    for name in ("a", "b"):
        api.space(name)
        play(api, name, World(seed=1), 0, consolidate=False)
    workers = [_consolidator(app_settings) for _ in range(3)]
    reports: list[str] = []
    lock = threading.Lock()

    def tick(worker: Consolidator) -> None:
        for report in worker.tick():
            with lock:
                reports.append(str(report.space_id))

    threads = [threading.Thread(target=tick, args=(w,)) for w in workers]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert sorted(reports) == sorted(set(reports))
    assert len(reports) == 2
    for name in ("a", "b"):
        stats = api.get(f"/v1/spaces/{name}/stats").json()
        assert len(stats["reports"]) == 1
        assert stats["pending_surprises"] == 0
    assert all(w.tick() == [] for w in workers)  # nothing is due any more
    for worker in workers:
        worker.database.dispose()


def test_a_report_starts_when_its_cycle_starts(api: Api, monkeypatch: pytest.MonkeyPatch) -> None:
    from service.operations import consolidation

    api.space("syn")
    play(api, "syn", World(seed=2), 0, consolidate=False)
    thinking = consolidation._decide

    def slow(*args: Any, **kwargs: Any) -> Any:
        time.sleep(0.5)  # a model taking its time
        return thinking(*args, **kwargs)

    monkeypatch.setattr(consolidation, "_decide", slow)
    asked = datetime.now(UTC)
    report = api.post("/v1/spaces/syn/consolidate").json()
    answered = datetime.now(UTC)
    started = datetime.fromisoformat(report["started_at"])
    assert asked - timedelta(milliseconds=50) <= started <= asked + timedelta(milliseconds=250)
    ended = started + timedelta(milliseconds=report["duration_ms"])
    assert ended <= answered + timedelta(milliseconds=50)
    [stored] = api.get("/v1/spaces/syn/stats").json()["reports"]
    assert stored["started_at"] == report["started_at"]
