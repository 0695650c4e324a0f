"""Alembic owns the schema; this package holds its environment and revisions."""
