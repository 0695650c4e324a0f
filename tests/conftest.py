"""Fixtures: a migrated database on SQLite and on PostgreSQL, and the app on top of it."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url
from sqlalchemy.exc import OperationalError

from service.app import create_app
from service.settings import Settings

ADMIN = "pm_test_admin_" + "x" * 24
POSTGRES_URL = os.environ.get(
    "PHYSMEM_TEST_POSTGRES_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/test"
)


def _postgres_reachable() -> str | None:
    try:
        engine = create_engine(POSTGRES_URL, connect_args={"connect_timeout": 3})
        with engine.connect() as connection:
            connection.execute(text("SELECT 1"))
        engine.dispose()
    except (OperationalError, ImportError) as error:
        return f"{type(error).__name__}: {error}".splitlines()[0]
    return None


_PG_PROBLEM = _postgres_reachable()


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[str]:
    """A throwaway database on the local server, dropped at the end of the session."""
    if _PG_PROBLEM is not None:
        if os.environ.get("PHYSMEM_REQUIRE_POSTGRES") == "1":
            pytest.fail(f"PostgreSQL is required but unreachable: {_PG_PROBLEM}")
        pytest.skip(f"PostgreSQL unreachable at {POSTGRES_URL}: {_PG_PROBLEM}")
    name = f"physmem_test_{uuid.uuid4().hex[:10]}"
    admin = create_engine(POSTGRES_URL, isolation_level="AUTOCOMMIT")
    with admin.connect() as connection:
        connection.execute(text(f'CREATE DATABASE "{name}"'))
    yield make_url(POSTGRES_URL).set(database=name).render_as_string(hide_password=False)
    with admin.connect() as connection:
        connection.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
    admin.dispose()


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def database_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """An empty database, one per test: a fresh SQLite file, or a wiped PostgreSQL schema."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'physmem.db'}"
        return
    url: str = request.getfixturevalue("postgres_server")
    engine = create_engine(url, isolation_level="AUTOCOMMIT")
    with engine.connect() as connection:
        connection.execute(text("DROP SCHEMA public CASCADE"))
        connection.execute(text("CREATE SCHEMA public"))
    engine.dispose()
    yield url


def make_settings(database_url: str, tmp_path: Path, **overrides: Any) -> Settings:
    values: dict[str, Any] = {
        "database_url": database_url,
        "admin_key": ADMIN,
        "data_dir": tmp_path / "var",
        "scheduler": False,
        **overrides,
    }
    return Settings(_env_file=None, **values)  # type: ignore[call-arg]


@pytest.fixture
def settings(database_url: str, tmp_path: Path) -> Settings:
    return make_settings(database_url, tmp_path)


@pytest.fixture
def migrated(settings: Settings) -> Settings:
    from service.db.engine import build_engine
    from service.db.migrate import upgrade

    engine = build_engine(settings)
    upgrade(engine)
    engine.dispose()
    return settings


class Api:
    """A TestClient that speaks as one key, with helpers for the common setup."""

    def __init__(self, client: TestClient, key: str) -> None:
        self.client = client
        self.key = key

    def as_key(self, key: str | None) -> Api:
        return Api(self.client, key or "")

    def request(self, method: str, url: str, **kwargs: Any) -> Any:
        headers = dict(kwargs.pop("headers", {}) or {})
        if self.key:
            headers.setdefault("Authorization", f"Bearer {self.key}")
        return self.client.request(method, url, headers=headers, **kwargs)

    def get(self, url: str, **kwargs: Any) -> Any:
        return self.request("GET", url, **kwargs)

    def post(self, url: str, **kwargs: Any) -> Any:
        return self.request("POST", url, **kwargs)

    def patch(self, url: str, **kwargs: Any) -> Any:
        return self.request("PATCH", url, **kwargs)

    def delete(self, url: str, **kwargs: Any) -> Any:
        return self.request("DELETE", url, **kwargs)

    def space(self, name: str = "lab", **config: Any) -> dict[str, Any]:
        body = {
            "name": name,
            "task": {
                "name": name,
                "description": "test task",
                "actions": ["pick", "insert", "reorient"],
            },
            "config": config,
        }
        response = self.post("/v1/spaces", json=body)
        assert response.status_code == 201, response.text
        return dict(response.json())

    def new_key(self, role: str, spaces: list[str] | None = None) -> str:
        response = self.post("/v1/keys", json={"role": role, "spaces": spaces})
        assert response.status_code == 201, response.text
        return str(response.json()["key"])


@pytest.fixture
def app_settings(migrated: Settings) -> Settings:
    return migrated


@pytest.fixture
def api(app_settings: Settings) -> Iterator[Api]:
    with TestClient(create_app(app_settings)) as client:
        yield Api(client, ADMIN)


def experience(
    n: int = 0,
    *,
    action: str = "insert",
    success: bool = False,
    episode: str = "1",
    state: dict[str, Any] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    body: dict[str, Any] = {
        "client_id": f"r1-e{episode}-s{n}",
        "episode": episode,
        "step": n,
        "action": {"type": action, "args": {}, "text": f"{action} {n}"},
        "outcome": {"success": success},
        "symbolic_state": state if state is not None else {"action_type": action},
    }
    body.update(extra)
    return body
