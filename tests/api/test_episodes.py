"""Episode end: the clock, decay and retirement, collection, idempotence."""

from __future__ import annotations

import random

import pytest
from sqlalchemy import select, update

from service.db.engine import build_engine
from service.db.session import Database
from service.loop.forgetting import Stored, collect
from service.models import Experience, Space
from service.operations import episodes
from service.settings import Settings
from tests.conftest import Api, experience


def end(api: Api, label: str, success: bool = True) -> dict[str, object]:
    response = api.post(f"/v1/spaces/lab/episodes/{label}/end", json={"success": success})
    assert response.status_code == 200, response.text
    return dict(response.json())


def test_end_ticks_the_clock_once(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json={"experiences": [experience(i) for i in range(3)]})
    first = end(api, "1")
    assert first["number"] == 1
    assert first["experiences"] == 3
    assert first["mean_rho"] == 0.0
    again = api.post("/v1/spaces/lab/episodes/1/end", json={"success": False})
    assert again.json() == first
    assert again.headers["idempotent-replayed"] == "true"
    assert end(api, "2")["number"] == 2
    assert api.get("/v1/spaces/lab").json()["episodes_ended"] == 2


def test_unreinforced_principles_decay_until_retired(api: Api) -> None:
    api.space(retire_importance=0.98)
    pid = api.post(
        "/v1/spaces/lab/principles",
        json={
            "type": "AVOID",
            "statement": "Avoid it.",
            "actions": ["insert"],
            "when": {"key": "blocked", "op": "eq", "value": True},
        },
    ).json()["id"]
    pinned = api.post(
        "/v1/spaces/lab/principles", json={"type": "AVOID", "statement": "Pinned.", "pinned": True}
    ).json()["id"]
    result = end(api, "1")
    assert result["decayed"] == 1
    assert result["retired"] == 0
    assert api.get(f"/v1/spaces/lab/principles/{pid}").json()["importance"] == 0.995
    # A matching, consistent experience reinforces the principle: no decay that episode.
    reinforcing = experience(0, episode="2", success=False, state={"blocked": True})
    assert api.post("/v1/spaces/lab/experiences", json=reinforcing).json()["rho"] == 1.0
    assert end(api, "2")["decayed"] == 0
    # 0.995 ** 4 = 0.9801 is still above the floor; the fifth unreinforced episode retires it.
    assert [end(api, label)["retired"] for label in ("3", "4", "5", "6")] == [0, 0, 0, 1]
    rule = api.get(f"/v1/spaces/lab/principles/{pid}").json()
    assert rule["status"] == "retired"
    assert rule["importance"] < 0.98
    assert api.get(f"/v1/spaces/lab/principles/{pinned}").json()["importance"] == 1.0
    history = api.get(f"/v1/spaces/lab/principles/{pid}/history").json()["items"]
    assert history[-1]["change"] == "retire"
    assert history[-1]["key_id"] is None


def test_forgetting_switch_stops_decay(api: Api) -> None:
    api.space(forgetting=False)
    pid = api.post(
        "/v1/spaces/lab/principles", json={"type": "AVOID", "statement": "Avoid it."}
    ).json()["id"]
    assert end(api, "1")["decayed"] == 0
    assert api.get(f"/v1/spaces/lab/principles/{pid}").json()["importance"] == 1.0


def test_collection_keeps_episodic_memory_at_capacity(api: Api) -> None:
    api.space(n_max=10)
    batch = [experience(i, success=i % 2 == 0) for i in range(14)]
    api.post("/v1/spaces/lab/experiences", json={"experiences": batch})
    assert end(api, "1")["collected"] == 4
    left = api.get("/v1/spaces/lab/experiences").json()["items"]
    assert len(left) == 10
    # Failures go before successes: the four oldest failures (steps 1, 3, 5, 7) are gone.
    assert sorted(e["step"] for e in left) == [0, 2, 4, 6, 8, 9, 10, 11, 12, 13]


def test_consolidation_due_by_interval(api: Api) -> None:
    api.space(consolidation_interval_episodes=2)
    assert end(api, "1")["consolidation_due"] is False
    assert end(api, "2")["consolidation_due"] is True
    api.post("/v1/spaces/lab/consolidate")
    assert end(api, "3")["consolidation_due"] is False


@pytest.mark.parametrize("n_max", [150, 120, 90, 40, 10])
def test_collection_picks_what_the_loop_would(
    api: Api, app_settings: Settings, monkeypatch: pytest.MonkeyPatch, n_max: int
) -> None:
    """The service chooses in SQL what ``loop.forgetting.collect`` chooses over every row:
    expired folded experiences, then folded, failures, successes, oldest first."""
    monkeypatch.setattr(episodes, "COLLECT_BATCH", 7)
    api.space(n_max=1000, folded_ttl_episodes=3)
    rng = random.Random(n_max)
    for episode in range(8):
        batch = [experience(n, episode=str(episode), success=rng.random() < 0.5) for n in range(20)]
        assert api.post("/v1/spaces/lab/experiences", json={"experiences": batch}).is_success
        end(api, str(episode))
    database = Database(build_engine(app_settings))
    with database.unit_of_work() as session:
        space_id = session.scalar(select(Space.id).where(Space.name == "lab"))
        ids = list(session.scalars(select(Experience.id).where(Experience.space_id == space_id)))
        folded = rng.sample(ids, 60)
        session.execute(update(Experience).where(Experience.id.in_(folded)).values(folded=True))
        rows = session.execute(
            select(
                Experience.id, Experience.folded, Experience.success, Experience.recorded_episode
            ).where(Experience.space_id == space_id)
        )
        stored = [Stored(*row) for row in rows]
    expected = collect(stored, n_max, ttl_episodes=3, episode=9)
    assert api.patch("/v1/spaces/lab", json={"config": {"n_max": n_max}}).is_success
    assert end(api, "last")["collected"] == len(expected)
    with database.unit_of_work(write=False) as session:
        left = set(session.scalars(select(Experience.id).where(Experience.space_id == space_id)))
    database.dispose()
    assert left == {s.id for s in stored} - set(expected)
