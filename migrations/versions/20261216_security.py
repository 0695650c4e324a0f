"""Space ids never reused on SQLite; keyframe reference counts; imported history marked.

Revision ID: 20261216_security
Revises: 20261213_initial
Create Date: 2026-12-16 20:00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261216_security"
down_revision: str | None = "20261213_initial"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def _spaces_autoincrement(on: bool) -> None:
    # Only SQLite reuses the largest rowid after a delete; it needs the table rebuilt.
    if op.get_bind().dialect.name != "sqlite":
        return
    with op.batch_alter_table(
        "spaces", recreate="always", table_kwargs={"sqlite_autoincrement": on}
    ):
        pass


def upgrade() -> None:
    _spaces_autoincrement(True)
    op.create_table(
        "keyframes",
        sa.Column("space_id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=80), nullable=False),
        sa.Column("refs", sa.Integer(), nullable=False),
        sa.ForeignKeyConstraint(
            ["space_id"],
            ["spaces.id"],
            name=op.f("fk_keyframes_space_id_spaces"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("space_id", "name", name=op.f("pk_keyframes")),
    )
    with op.batch_alter_table("keyframes", schema=None) as batch_op:
        batch_op.create_index("ix_keyframes_refs", ["refs"], unique=False)
    op.create_table(
        "rule_history_imports",
        sa.Column("history_id", sa.Integer(), nullable=False),
        sa.Column("imported_by", sa.String(length=32), nullable=True),
        sa.Column("imported_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["history_id"],
            ["rule_history.id"],
            name=op.f("fk_rule_history_imports_history_id_rule_history"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("history_id", name=op.f("pk_rule_history_imports")),
    )


def downgrade() -> None:
    op.drop_table("rule_history_imports")
    with op.batch_alter_table("keyframes", schema=None) as batch_op:
        batch_op.drop_index("ix_keyframes_refs")
    op.drop_table("keyframes")
    _spaces_autoincrement(False)
