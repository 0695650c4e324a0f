"""Keys: hashed at rest, roles and spaces enforced, nothing answers without a key."""

from __future__ import annotations

import pytest
from sqlalchemy import create_engine, select

from service.auth import digest
from service.models import ApiKey
from service.settings import Settings
from tests.conftest import ADMIN, Api, experience

RULE = {
    "type": "AVOID",
    "statement": "Do not insert while blocked.",
    "actions": ["insert"],
    "when": {"key": "blocked", "op": "eq", "value": True},
}


def test_only_health_answers_without_a_key(api: Api) -> None:
    anonymous = api.as_key(None)
    assert anonymous.get("/healthz").status_code == 200
    assert anonymous.get("/readyz").status_code == 200
    for path in ("/v1/spaces", "/metrics", "/v1/keys", "/v1/spaces/lab/context"):
        response = anonymous.get(path)
        assert response.status_code == 401, path
        assert response.headers["www-authenticate"] == "Bearer"
        assert "detail" in response.json()
    assert api.as_key("pm_not_a_key").get("/v1/spaces").status_code == 401


def test_secrets_are_stored_hashed_and_shown_once(api: Api, app_settings: Settings) -> None:
    api.space()
    created = api.post("/v1/keys", json={"role": "robot", "spaces": ["lab"], "name": "r7"}).json()
    secret = created["key"]
    listed = api.get("/v1/keys").json()["items"]
    mine = next(k for k in listed if k["id"] == created["id"])
    assert "key" not in mine
    assert secret not in str(listed)
    engine = create_engine(app_settings.resolved_database_url())
    with engine.connect() as connection:
        stored = connection.execute(
            select(ApiKey.digest, ApiKey.prefix).where(ApiKey.id == created["id"])
        ).one()
    engine.dispose()
    assert stored.digest == digest(secret)
    assert secret not in stored.digest
    assert len(stored.prefix) < len(secret)


def test_revoked_key_stops_working(api: Api) -> None:
    api.space()
    created = api.post("/v1/keys", json={"role": "planner"}).json()
    planner = api.as_key(created["key"])
    assert planner.get("/v1/spaces/lab").status_code == 200
    assert api.delete(f"/v1/keys/{created['id']}").status_code == 204
    assert planner.get("/v1/spaces/lab").status_code == 401
    assert api.delete(f"/v1/keys/{created['id']}").status_code == 404


def test_keys_are_scoped_to_spaces(api: Api) -> None:
    api.space("a")
    api.space("b")
    robot = api.as_key(api.new_key("robot", ["a"]))
    assert robot.post("/v1/spaces/a/experiences", json=experience()).status_code == 201
    assert robot.post("/v1/spaces/b/experiences", json=experience()).status_code == 403
    # Scope is checked before existence, so a scoped key learns nothing of other spaces.
    assert robot.get("/v1/spaces/nowhere/context").status_code == 403
    operator = api.as_key(api.new_key("operator", ["a"]))
    listed = operator.get("/v1/spaces").json()["items"]
    assert [s["name"] for s in listed] == ["a"]
    scoped_admin = api.as_key(api.new_key("admin", ["a"]))
    assert scoped_admin.post("/v1/keys", json={"role": "robot"}).status_code == 403
    assert scoped_admin.post("/v1/keys", json={"role": "robot", "spaces": ["a"]}).status_code == 201
    refused = operator.post("/v1/keys", json={"role": "robot", "spaces": ["a"]})
    assert refused.status_code == 403
    assert refused.json()["detail"].startswith("an operator key may not")


def test_a_key_for_a_space_that_does_not_exist_is_refused(api: Api) -> None:
    api.space("a")
    response = api.post("/v1/keys", json={"role": "robot", "spaces": ["a", "nowhere", "b"]})
    assert response.status_code == 422
    assert response.json()["detail"] == "spaces: no space 'b', 'nowhere'; create it first"
    assert [k["role"] for k in api.get("/v1/keys").json()["items"]] == ["admin"]
    assert api.post("/v1/keys", json={"role": "robot", "spaces": ["a"]}).status_code == 201


def test_first_start_without_admin_key_prints_one(
    migrated: Settings, capfd: pytest.CaptureFixture[str]
) -> None:
    from fastapi.testclient import TestClient

    from service.app import create_app

    settings = migrated.model_copy(update={"admin_key": None})
    with TestClient(create_app(settings)):
        pass
    printed = capfd.readouterr().err
    assert "created the first admin key" in printed
    secret = printed.strip().split()[-1]
    with TestClient(create_app(settings)) as client:
        response = client.get("/v1/spaces", headers={"Authorization": f"Bearer {secret}"})
        assert response.status_code == 200
    assert "created the first admin key" not in capfd.readouterr().err
    assert secret != ADMIN
