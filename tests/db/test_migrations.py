"""Alembic owns the schema: it upgrades, downgrades, and agrees with the models."""

from __future__ import annotations

import os
import subprocess
import sys
import uuid
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import create_engine, inspect, text
from sqlalchemy.engine import make_url

from service.db.base import Base
from service.db.engine import build_engine
from service.db.migrate import current_revision, downgrade, head_revision, upgrade
from service.settings import Settings
from tests.conftest import POSTGRES_URL


def test_upgrade_matches_models_and_downgrade_empties(settings: Settings) -> None:
    engine = build_engine(settings)
    try:
        upgrade(engine)
        assert current_revision(engine) == head_revision()
        with engine.connect() as connection:
            context = MigrationContext.configure(connection, opts={"compare_type": True})
            differences = compare_metadata(context, Base.metadata)
        assert differences == [], f"models and migrations disagree: {differences}"
        tables = set(inspect(engine).get_table_names())
        assert set(Base.metadata.tables) <= tables

        downgrade(engine, "base")
        assert set(inspect(engine).get_table_names()) <= {"alembic_version"}
        assert current_revision(engine) is None

        upgrade(engine)
        assert current_revision(engine) == head_revision()
    finally:
        engine.dispose()


def test_sqlite_runs_in_wal_with_foreign_keys(tmp_path: Path) -> None:
    settings = Settings(database_url=f"sqlite:///{tmp_path / 'w.db'}", _env_file=None)  # type: ignore[call-arg]
    engine = build_engine(settings)
    with engine.connect() as connection:
        assert connection.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
        assert connection.exec_driver_sql("PRAGMA foreign_keys").scalar() == 1
    engine.dispose()


# Each round starts fresh interpreters; unfixed, a race showed within the first two rounds.
ROUNDS = 4


def _race(url: str, starters: int) -> list[str]:
    """``starters`` processes running ``physmem migrate`` on one database at the same time."""
    env = {**os.environ, "PHYSMEM_DATABASE_URL": url}
    runs = [
        subprocess.Popen(
            [sys.executable, "-m", "service", "migrate"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        for _ in range(starters)
    ]
    failures: list[str] = []
    for run in runs:
        _, err = run.communicate(timeout=120)
        if run.returncode != 0:
            lines = err.decode(errors="replace").splitlines()
            failures.append(next((x for x in reversed(lines) if "Error" in x), lines[-1]))
    return failures


@pytest.mark.postgres
def test_migrations_started_together_on_a_new_postgres_database_all_succeed(
    postgres_server: str,
) -> None:
    admin = create_engine(POSTGRES_URL, isolation_level="AUTOCOMMIT")
    try:
        for round_ in range(ROUNDS):
            name = f"physmem_race_{uuid.uuid4().hex[:10]}"
            with admin.connect() as connection:
                connection.execute(text(f'CREATE DATABASE "{name}"'))
            url = make_url(POSTGRES_URL).set(database=name).render_as_string(hide_password=False)
            try:
                assert _race(url, 3) == [], f"round {round_}"
                engine = create_engine(url)
                assert current_revision(engine) == head_revision()
                engine.dispose()
            finally:
                with admin.connect() as connection:
                    connection.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
    finally:
        admin.dispose()


def test_migrations_started_together_on_a_new_sqlite_file_all_succeed(tmp_path: Path) -> None:
    for round_ in range(ROUNDS):
        url = f"sqlite:///{tmp_path / f'race{round_}.db'}"
        assert _race(url, 3) == [], f"round {round_}"
        engine = create_engine(url)
        assert current_revision(engine) == head_revision()
        engine.dispose()


def test_the_sqlite_rebuild_of_spaces_keeps_every_row_and_child(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'old.db'}"
    engine = build_engine(Settings(database_url=url, _env_file=None))  # type: ignore[call-arg]
    try:
        upgrade(engine, "20261213_initial")
        with engine.begin() as connection:
            connection.execute(
                text(
                    "INSERT INTO spaces (id, name, task, config, version, episodes_ended, "
                    "last_consolidated_episode, pending_surprises, rules_revision, "
                    "consolidated_through, created_at, updated_at) VALUES (7, 'lab', '{}', "
                    "'{}', 1, 0, 0, 0, 0, 0, '2026-01-01', '2026-01-01')"
                )
            )
            connection.execute(
                text(
                    "INSERT INTO episodes (space_id, label, number, success, experiences, "
                    "result, ended_at) VALUES (7, '1', 1, 1, 0, '{}', '2026-01-01')"
                )
            )
        upgrade(engine)
        with engine.connect() as connection:
            assert connection.execute(text("SELECT id FROM spaces")).scalars().all() == [7]
            assert connection.execute(text("SELECT count(*) FROM episodes")).scalar() == 1
            schema = connection.execute(
                text("SELECT sql FROM sqlite_master WHERE name = 'spaces'")
            ).scalar()
            assert "AUTOINCREMENT" in str(schema)
        with engine.begin() as connection:
            connection.execute(text("DELETE FROM spaces WHERE id = 7"))
            assert connection.execute(text("SELECT count(*) FROM episodes")).scalar() == 0
    finally:
        engine.dispose()
