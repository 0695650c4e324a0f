"""Spaces: task card and config, partial updates, isolation, deletion."""

from __future__ import annotations

import threading

from sqlalchemy import create_engine, select

from service.auth import Principal
from service.db.engine import build_engine
from service.db.session import Database
from service.errors import PreconditionFailed
from service.models import Space
from service.operations import spaces
from service.reflection.endpoints import EndpointPolicy
from service.schemas.space import SpaceConfig, SpaceConfigPatch, SpaceUpdate
from service.settings import Settings
from tests.conftest import Api, experience


def test_config_patch_covers_every_config_field() -> None:
    assert set(SpaceConfigPatch.model_fields) == set(SpaceConfig.model_fields)


def test_create_fills_the_paper_defaults(api: Api) -> None:
    body = api.space("lab", n_max=500)
    config = body["config"]
    assert config["n_max"] == 500
    assert config["promote_confidence"] == 0.8
    assert config["decay_gamma"] == 0.995
    assert config["hypotheses_per_cluster"] == 2
    assert config["demote_window"] == 5
    assert config["demote_contradictions"] == 3
    assert all(
        config[s]
        for s in (
            "resonance",
            "verification",
            "forgetting",
            "folding",
            "working_memory",
            "episodic",
        )
    )
    assert api.post("/v1/spaces", json={"name": "lab", "task": {"name": "x"}}).status_code == 409


def test_names_and_configs_are_validated(api: Api) -> None:
    for name in ("Lab", "-x", "a" * 65, "has space"):
        response = api.post("/v1/spaces", json={"name": name, "task": {"name": "x"}})
        assert response.status_code == 422, name
    bad = api.post(
        "/v1/spaces",
        json={"name": "x", "task": {"name": "x"}, "config": {"hypotheses_per_cluster": 4}},
    )
    assert bad.status_code == 422
    assert "hypotheses_per_cluster" in bad.text
    unknown = api.post(
        "/v1/spaces", json={"name": "x", "task": {"name": "x"}, "config": {"n_maxx": 4}}
    )
    assert unknown.status_code == 422
    assert "n_maxx" in unknown.text


def test_patch_merges_and_honours_if_match(api: Api) -> None:
    api.space()
    etag = api.get("/v1/spaces/lab").headers["etag"]
    changed = api.patch(
        "/v1/spaces/lab", json={"config": {"folding": False}}, headers={"If-Match": etag}
    )
    assert changed.status_code == 200
    config = changed.json()["config"]
    assert config["folding"] is False
    assert config["n_max"] == 3000
    stale = api.patch("/v1/spaces/lab", json={"config": {"n_max": 50}}, headers={"If-Match": etag})
    assert stale.status_code == 412
    task = api.patch("/v1/spaces/lab", json={"task": {"name": "lab", "actions": ["push"]}})
    assert task.json()["task"]["actions"] == ["push"]


def test_delete_removes_the_space_and_its_memory(api: Api) -> None:
    api.space()
    api.post("/v1/spaces/lab/experiences", json=experience())
    assert api.delete("/v1/spaces/lab").status_code == 204
    assert api.get("/v1/spaces/lab").status_code == 404
    api.space()
    assert api.get("/v1/spaces/lab/experiences").json()["items"] == []


def test_list_pages_by_name(api: Api) -> None:
    for name in ("c", "a", "b"):
        api.space(name)
    first = api.get("/v1/spaces", params={"limit": 2}).json()
    assert [s["name"] for s in first["items"]] == ["a", "b"]
    rest = api.get("/v1/spaces", params={"cursor": first["next_cursor"]}).json()
    assert [s["name"] for s in rest["items"]] == ["c"]
    assert rest["next_cursor"] is None


def test_two_patches_with_one_etag_cannot_both_win(api: Api, app_settings: Settings) -> None:
    """The second PATCH waits for the first to commit, then sees its ETag is stale."""
    api.space()
    etag = api.get("/v1/spaces/lab").headers["etag"]
    database = Database(build_engine(app_settings))
    admin = Principal(key_id="test", role="admin", spaces=None)
    answers: list[str] = []

    def patch(n_max: int) -> None:
        body = SpaceUpdate(config=SpaceConfigPatch(n_max=n_max))
        try:
            with database.unit_of_work() as session:
                spaces.update(session, admin, "lab", body, etag, EndpointPolicy())
            answers.append("won")
        except PreconditionFailed:
            answers.append("412")

    try:
        with database.unit_of_work() as session:
            spaces.update(
                session,
                admin,
                "lab",
                SpaceUpdate(config=SpaceConfigPatch(n_max=111)),
                etag,
                EndpointPolicy(),
            )
            late = threading.Thread(target=patch, args=(222,))
            late.start()
            late.join(0.5)  # it is now waiting for this transaction
        late.join(30)
    finally:
        database.dispose()
    assert answers == ["412"]
    assert api.get("/v1/spaces/lab").json()["config"]["n_max"] == 111


def test_a_deleted_space_id_is_never_given_again(api: Api, app_settings: Settings) -> None:
    api.space("a")
    api.space("b")
    engine = create_engine(app_settings.resolved_database_url())

    def id_of(name: str) -> int:
        with engine.connect() as connection:
            return int(connection.execute(select(Space.id).where(Space.name == name)).scalar_one())

    try:
        gone = id_of("b")
        assert api.delete("/v1/spaces/b").status_code == 204
        api.space("c")
        assert id_of("c") > gone
    finally:
        engine.dispose()
