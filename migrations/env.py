"""Alembic environment: runs on the connection handed in by service.db.migrate, or on the URL
from the settings when invoked as ``alembic`` from the repository root."""

from __future__ import annotations

from alembic import context
from sqlalchemy import Connection

import service.models  # noqa: F401  (registers every table)
from service.db.base import Base


def _run(connection: Connection) -> None:
    context.configure(
        connection=connection,
        target_metadata=Base.metadata,
        render_as_batch=connection.dialect.name == "sqlite",
        compare_type=True,
    )
    with context.begin_transaction():
        context.run_migrations()


def main() -> None:
    connection = context.config.attributes.get("connection")
    if connection is not None:
        _run(connection)
        return
    from service.db.engine import build_engine
    from service.db.migrate import migrating
    from service.settings import Settings

    engine = build_engine(Settings())
    with migrating(engine) as fresh:
        _run(fresh)
    engine.dispose()


main()
