"""Alembic from code: upgrade, downgrade and the head revision, without an ini file.

Replicas started at the same moment all migrate: on PostgreSQL each takes one advisory lock
for the length of its migration transaction, so the first creates the schema and the others
then find it at head (without the lock two of them raced to create ``alembic_version`` and
one died on a duplicate key in ``pg_type``). On SQLite the migration's transaction begins
IMMEDIATE, which makes the others wait for the file's write lock in the same way.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from importlib.resources import files
from typing import Any

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Connection, Engine, text

from service.db.engine import WRITE_OPTION

# One 64-bit key; PostgreSQL keeps it apart from the (namespace, space) pairs of the
# consolidation locks.
MIGRATION_LOCK = 0x504D_4D49_4752  # "PMMIGR"


def alembic_config(engine: Engine | None = None) -> Config:
    config = Config()
    config.set_main_option("script_location", str(files("service.migrations")))
    if engine is not None:
        config.attributes["engine"] = engine
    return config


def head_revision() -> str | None:
    return ScriptDirectory.from_config(alembic_config()).get_current_head()


def current_revision(engine: Engine) -> str | None:
    with engine.connect() as connection:
        return MigrationContext.configure(connection).get_current_revision()


@contextmanager
def migrating(engine: Engine) -> Iterator[Connection]:
    """A connection in one transaction that only one migration at a time may hold."""
    with engine.connect() as connection:
        sqlite = connection.dialect.name == "sqlite"
        raw: Any = connection.connection.driver_connection
        if sqlite:
            # Batch migrations rebuild tables; with foreign keys on, dropping the old copy of
            # a parent table would cascade into its children. The pragma only takes effect
            # outside a transaction, so it goes to the driver before ours begins.
            raw.execute("PRAGMA foreign_keys=OFF")
        try:
            connection.execution_options(**{WRITE_OPTION: True})
            with connection.begin():
                if connection.dialect.name == "postgresql":
                    connection.execute(
                        text("SELECT pg_advisory_xact_lock(:key)"), {"key": MIGRATION_LOCK}
                    )
                yield connection
                if sqlite:
                    broken = connection.exec_driver_sql("PRAGMA foreign_key_check").first()
                    if broken is not None:
                        raise RuntimeError(f"the migration broke a foreign key: {tuple(broken)}")
        finally:
            if sqlite:
                raw.execute("PRAGMA foreign_keys=ON")


def upgrade(engine: Engine, revision: str = "head") -> None:
    config = alembic_config()
    with migrating(engine) as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, revision)


def downgrade(engine: Engine, revision: str = "base") -> None:
    config = alembic_config()
    with migrating(engine) as connection:
        config.attributes["connection"] = connection
        command.downgrade(config, revision)
