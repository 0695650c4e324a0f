"""The console: keys, export and import, consolidate, openapi."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
import yaml

from service.settings import Settings
from tests.conftest import ADMIN, Api
from tests.e2e.server import free_port


def physmem(
    settings: Settings | None, *args: str, cwd: Path | None = None
) -> subprocess.CompletedProcess[str]:
    env = {"PATH": "/usr/bin:/bin", "PHYSMEM_ADMIN_KEY": ADMIN}
    if "PYTHONPATH" in os.environ:
        env["PYTHONPATH"] = os.environ["PYTHONPATH"]
    if settings is not None:
        env["PHYSMEM_DATABASE_URL"] = settings.resolved_database_url()
    return subprocess.run(
        [sys.executable, "-m", "service", *args],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
        cwd=cwd,
        check=False,
    )


def test_keys_create_list_revoke(api: Api, app_settings: Settings) -> None:
    api.space()
    made = physmem(app_settings, "keys", "create", "--role", "robot", "--space", "lab")
    assert made.returncode == 0, made.stderr
    key = json.loads(made.stdout)
    assert key["role"] == "robot"
    assert key["spaces"] == ["lab"]
    robot = api.as_key(key["key"])
    assert robot.get("/v1/spaces/lab/context").status_code == 200
    listed = physmem(app_settings, "keys", "list").stdout
    assert key["id"] in listed
    assert key["key"] not in listed
    assert physmem(app_settings, "keys", "revoke", key["id"]).returncode == 0
    assert physmem(app_settings, "keys", "revoke", key["id"]).returncode == 1


def test_export_then_import(api: Api, app_settings: Settings, tmp_path: Path) -> None:
    api.space("a")
    api.space("b")
    api.post("/v1/spaces/a/principles", json={"type": "AVOID", "statement": "Avoid it."})
    exported = physmem(app_settings, "export", "a")
    assert exported.returncode == 0, exported.stderr
    prior = tmp_path / "prior.json"
    prior.write_text(exported.stdout)
    imported = physmem(app_settings, "import", "b", str(prior))
    assert imported.returncode == 0, imported.stderr
    assert json.loads(imported.stdout)["principles"] == 1
    assert api.get("/v1/spaces/b/principles").json()["items"][0]["statement"] == "Avoid it."
    missing = physmem(app_settings, "export", "nowhere")
    assert missing.returncode == 1
    assert "no space" in missing.stderr


def test_consolidate_and_openapi(api: Api, app_settings: Settings) -> None:
    api.space()
    report = physmem(app_settings, "consolidate", "lab")
    assert report.returncode == 0
    assert json.loads(report.stdout)["trigger"] == "manual"
    spec = physmem(app_settings, "openapi")
    assert yaml.safe_load(spec.stdout)["info"]["title"] == "PhysMem"


@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_migrate_creates_the_schema(settings: Settings) -> None:
    done = physmem(settings, "migrate")
    assert done.returncode == 0
    assert f"migrated {settings.resolved_database_url()} to head" in done.stderr
    assert physmem(settings, "keys", "list").returncode == 0


def test_commands_name_their_database(api: Api, app_settings: Settings) -> None:
    listed = physmem(app_settings, "keys", "list")
    assert listed.returncode == 0, listed.stderr
    assert f"database {app_settings.resolved_database_url()}" in listed.stderr


@pytest.mark.parametrize(
    "command",
    [
        ("keys", "list"),
        ("keys", "create", "--role", "robot"),
        ("export", "lab"),
        ("consolidate", "lab"),
        ("sweep",),
    ],
)
def test_commands_refuse_a_missing_database(tmp_path: Path, command: tuple[str, ...]) -> None:
    done = physmem(None, *command, cwd=tmp_path)
    assert done.returncode == 1
    expected = tmp_path / "var" / "physmem.db"
    assert f"no database at {expected}" in done.stderr
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "var").exists()


def test_commands_report_an_unreachable_database(tmp_path: Path) -> None:
    missing = Settings(
        _env_file=None,  # type: ignore[call-arg]
        database_url="postgresql+psycopg://nobody:secret@127.0.0.1:1/none",
    )
    done = physmem(missing, "keys", "list", cwd=tmp_path)
    assert done.returncode == 1
    assert "cannot use database postgresql+psycopg://nobody:***@127.0.0.1:1/none" in done.stderr
    assert "secret" not in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("database_url", ["sqlite"], indirect=True)
def test_serve_binds_where_the_environment_says(settings: Settings, tmp_path: Path) -> None:
    port = free_port()
    env = {
        "PATH": "/usr/bin:/bin",
        **{k: v for k, v in os.environ.items() if k == "PYTHONPATH"},
        "PHYSMEM_DATABASE_URL": settings.resolved_database_url(),
        "PHYSMEM_ADMIN_KEY": ADMIN,
        "PHYSMEM_HOST": "127.0.0.1",
        "PHYSMEM_PORT": str(port),
    }
    server = subprocess.Popen(
        [sys.executable, "-m", "service", "serve"],
        env=env,
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        answer: httpx.Response | None = None
        deadline = time.monotonic() + 60
        while answer is None and time.monotonic() < deadline:
            try:
                answer = httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=1)
            except httpx.HTTPError:
                assert server.poll() is None, "the server exited"
                time.sleep(0.2)
        assert answer is not None, "the server never answered"
        assert answer.json() == {"status": "ok"}
    finally:
        server.terminate()
        server.wait(30)
