"""Context from a replica's copy of the space: no database work on a hit, writes through the
same replica served at once, another replica's writes within the configured seconds."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import event

from service.app import create_app
from service.db.session import Committed
from service.operations.common import config_of
from service.operations.context import INLINE_CANDIDATES
from service.operations.served import VITALS_EPISODES, SpaceHeads
from service.repositories.spaces import SpaceHead
from service.settings import Settings
from tests.conftest import ADMIN, Api, experience

STATE = json.dumps({"slot": 3, "blocked_by": ["red"]})


@contextmanager
def replica(settings: Settings, **overrides: Any) -> Iterator[tuple[Api, list[str]]]:
    """An app on the shared database, and the SQL statements it sends from now on."""
    values = {**settings.model_dump(), **overrides}
    app = create_app(Settings(_env_file=None, **values))  # type: ignore[call-arg]
    statements: list[str] = []
    engine = app.state.runtime.database.engine
    listener = lambda *args: statements.append(str(args[2]))  # noqa: E731
    event.listen(engine, "before_cursor_execute", listener)
    with TestClient(app) as client:
        yield Api(client, ADMIN), statements


def served(api: Api, space: str = "lab", **params: Any) -> list[str]:
    response = api.get(
        f"/v1/spaces/{space}/context", params={"action_type": "insert", "state": STATE, **params}
    )
    assert response.status_code == 200, response.text
    return [p["statement"] for p in response.json()["principles"]]


def principle(api: Api, statement: str, **fields: Any) -> str:
    body = {"type": "AVOID", "statement": statement, "actions": ["insert"], **fields}
    response = api.post("/v1/spaces/lab/principles", json=body)
    assert response.status_code == 201, response.text
    return str(response.json()["id"])


def test_a_warm_read_sends_no_sql(migrated: Settings) -> None:
    with replica(migrated, space_cache_seconds=600) as (api, statements):
        api.space()
        principle(api, "Slot three jams.", when={"key": "slot", "op": "eq", "value": 3})
        assert served(api) == ["Slot three jams."]
        statements.clear()
        for _ in range(5):
            assert served(api) == ["Slot three jams."]
        assert statements == []


def test_writes_through_this_replica_are_served_at_once(migrated: Settings) -> None:
    with replica(migrated, space_cache_seconds=600) as (api, _):
        api.space()
        first = principle(api, "First rule.", confidence=0.9)
        assert served(api) == ["First rule."]
        principle(api, "Second rule.", confidence=0.8, when={"key": "slot", "op": "lt", "value": 9})
        assert served(api) == ["First rule.", "Second rule."]
        api.patch(f"/v1/spaces/lab/principles/{first}", json={"status": "retired"})
        assert served(api) == ["Second rule."]
        etag = api.get("/v1/spaces/lab").headers["ETag"]
        changed = api.patch(
            "/v1/spaces/lab",
            json={"config": {"principles_in_prompt": 0}},
            headers={"If-Match": etag},
        )
        assert changed.status_code == 200, changed.text
        assert served(api) == []
        assert api.delete("/v1/spaces/lab").status_code == 204
        assert api.get("/v1/spaces/lab/context").status_code == 404


def test_a_demotion_on_record_patches_this_replicas_rules_instead_of_reading_them(
    migrated: Settings,
) -> None:
    with replica(migrated, space_cache_seconds=600) as (api, statements):
        api.space()
        jams = principle(
            api, "Slot three jams.", when={"key": "slot", "op": "eq", "value": 3}, support=20
        )
        principle(api, "Red blocks.", when={"key": "blocked_by", "op": "nonempty"})
        assert sorted(served(api)) == ["Red blocks.", "Slot three jams."]
        state = {"slot": 3, "blocked_by": []}  # slot three no longer jams
        for n in range(3):
            body = experience(n, success=True, state=state, episode="d")
            answer = api.post("/v1/spaces/lab/experiences", json=body)
            assert answer.status_code == 201, answer.text
        assert answer.json()["demoted"] == [jams]
        statements.clear()
        assert served(api) == ["Red blocks."]
        assert not any("FROM rules" in sql for sql in statements), statements
        # Until a cycle attributes the three to it, it is offered as a hypothesis under test.
        hypotheses = api.get(
            "/v1/spaces/lab/context", params={"action_type": "insert", "state": STATE}
        ).json()["hypotheses"]
        assert [h["id"] for h in hypotheses] == [jams]
        assert api.post("/v1/spaces/lab/consolidate").status_code == 200
        assert served(api) == ["Red blocks."]
        hypotheses = api.get(
            "/v1/spaces/lab/context", params={"action_type": "insert", "state": STATE}
        ).json()["hypotheses"]
        assert hypotheses == []  # then its failing window keeps it out


def test_the_episode_clock_reaches_the_served_importance(migrated: Settings) -> None:
    with replica(migrated, space_cache_seconds=600) as (api, _):
        api.space(decay_gamma=0.5)
        principle(api, "Fades.")
        before = api.get("/v1/spaces/lab/context").json()["principles"][0]["importance"]
        api.post("/v1/spaces/lab/episodes/e1/end", json={"success": True})
        after = api.get("/v1/spaces/lab/context").json()["principles"][0]["importance"]
        assert after < before


def test_another_replicas_writes_are_seen_within_the_configured_seconds(
    migrated: Settings,
) -> None:
    with (
        replica(migrated, space_cache_seconds=0) as (writer, _),
        replica(migrated, space_cache_seconds=0) as (uncached, _),
        replica(migrated, space_cache_seconds=0.5) as (cached, _),
    ):
        writer.space()
        principle(writer, "Old rule.")
        assert served(uncached) == served(cached) == ["Old rule."]
        principle(writer, "New rule.", confidence=0.5, when={"key": "slot", "op": "ge", "value": 0})
        assert served(uncached) == ["Old rule.", "New rule."]
        deadline = time.monotonic() + 10
        while served(cached) != ["Old rule.", "New rule."]:
            assert time.monotonic() < deadline, "the other replica's rule never arrived"
            time.sleep(0.05)


def test_many_candidates_are_answered_the_same_off_the_event_loop(migrated: Settings) -> None:
    rules = [
        {
            "type": "AVOID",
            "statement": f"Rule {i}.",
            "actions": ["insert"],
            "when": {"key": "slot", "op": "lt", "value": 10 + i},
            "confidence": 0.9 - i / 1000,
        }
        for i in range(INLINE_CANDIDATES + 10)
    ]
    rules.append({**rules[0], "statement": "Best rule.", "when": {}, "confidence": 0.99})
    with (
        replica(migrated, space_cache_seconds=600) as (api, _),
        replica(migrated, space_cache_seconds=0) as (uncached, _),
    ):
        api.space()
        assert api.post("/v1/spaces/lab/import", json={"principles": rules}).status_code == 200
        assert served(api, k=3) == served(uncached, k=3) == ["Best rule.", "Rule 0.", "Rule 1."]


def test_a_row_read_across_a_commit_is_not_kept() -> None:
    heads = SpaceHeads(ttl=600)
    row = SpaceHead(id=1, name="lab", config={}, rules_revision=4, episodes_ended=0)
    ticket = heads.ticket()
    heads.forget(
        Committed(frozenset({2}), frozenset())
    )  # a commit lands while the row is being read
    heads.keep(row, ticket)
    assert heads.fresh("lab") is None
    heads.keep(row, heads.ticket())
    assert heads.fresh("lab") == row
    heads.forget(Committed(frozenset({1}), frozenset()))
    assert heads.fresh("lab") is None


def test_reinforcement_reaches_the_served_importance_within_a_few_episodes(
    migrated: Settings,
) -> None:
    """Reinforcing does not change the rules revision (it happens on most experiences); the
    served importance catches up once the clock has moved VITALS_EPISODES past the copy."""
    with replica(migrated, space_cache_seconds=600) as (api, _):
        api.space(decay_gamma=0.9)
        rule = principle(api, "Blocked slots jam.", when={"key": "blocked", "op": "eq", "value": 1})

        def importances() -> tuple[float, float]:
            served = api.get("/v1/spaces/lab/context").json()["principles"][0]["importance"]
            stored = api.get(f"/v1/spaces/lab/principles/{rule}").json()["importance"]
            return served, stored

        state = {"action_type": "insert", "blocked": 1}
        lags = []
        for episode in range(3 * VITALS_EPISODES):
            if episode % 2 == 0:  # reinforced in every other episode
                body = experience(episode, episode=str(episode), state=state)
                assert api.post("/v1/spaces/lab/experiences", json=body).json()["rho"] == 1.0
            api.post(f"/v1/spaces/lab/episodes/{episode}/end", json={"success": True})
            served, stored = importances()
            assert served <= stored + 1e-9
            lags.append(stored / served)
        assert max(lags) <= 0.9 ** -(VITALS_EPISODES + 1) + 1e-9
        assert min(lags) == 1.0  # caught up at least once
        assert max(lags) > 1.0  # and the lag is real: this test sees the cache at work


def test_a_space_made_after_a_deleted_one_serves_its_own_rules(migrated: Settings) -> None:
    with replica(migrated, space_cache_seconds=600) as (api, _):
        api.space()
        principle(api, "Rule of the first lab.")
        assert served(api) == ["Rule of the first lab."]
        assert api.delete("/v1/spaces/lab").status_code == 204
        api.space()  # may be given the deleted space's id
        principle(api, "Rule of the second lab.", when={"key": "slot", "op": "eq", "value": 3})
        assert served(api) == ["Rule of the second lab."]


def test_a_config_patch_reaches_the_next_read_of_every_replica(migrated: Settings) -> None:
    """A config is validated once per version of its space; a PATCH is the next version."""
    with (
        replica(migrated, space_cache_seconds=600) as (writer, _),
        replica(migrated, space_cache_seconds=0) as (reader, _),
    ):
        writer.space(probe_after_episodes=1)
        for n in range(3):
            when = {"key": "slot", "op": "lt", "value": 9 + n}
            principle(writer, f"Rule {n}.", when=when, confidence=0.9 - n / 10)
        for n in range(2):
            writer.post(f"/v1/spaces/lab/episodes/{n}/end", json={"success": True})

        def due(api: Api) -> set[str | None]:
            items = api.get("/v1/spaces/lab/principles").json()["items"]
            return {rule["probe_due"] for rule in items}

        for api in (writer, reader):
            assert len(served(api)) == 3
            assert due(api) == {"not tried for 2 episodes"}
        config = {"principles_in_prompt": 1, "probes": False}
        assert writer.patch("/v1/spaces/lab", json={"config": config}).status_code == 200
        for api in (writer, reader):
            assert served(api) == ["Rule 0."]
            assert due(api) == {None}
        assert reader.patch("/v1/spaces/lab", json={"config": {"probes": True}}).is_success
        for api in (writer, reader):
            assert due(api) == {"not tried for 2 episodes"}
            assert api.get("/v1/spaces/lab").json()["config"]["probes"] is True


def test_a_config_is_taken_from_its_row_even_under_a_version_seen_before() -> None:
    # A PATCH that rolled back may have left its config here under the version the next
    # PATCH commits with.
    first = SpaceHead(
        id=10**9, name="lab", config={"n_max": 50}, rules_revision=0, episodes_ended=0, version=2
    )
    second = replace(first, config={"n_max": 60})
    assert config_of(first).n_max == 50
    assert config_of(second).n_max == 60
    assert config_of(replace(first, version=3)).n_max == 50
