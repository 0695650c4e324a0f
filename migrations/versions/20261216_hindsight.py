"""Outcomes in hindsight and measured reliability: consequence links between experiences,
eventual outcomes, probes, and the discounted evidence tallies of rules.

Revision ID: 20261216_hindsight
Revises: 20261216_security
Create Date: 2026-12-16 19:30:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261216_hindsight"
down_revision: str | None = "20261216_security"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

_TALLIES = (
    ("hits", "0"),
    ("misses", "0"),
    ("prior_hits", "0.5"),
    ("prior_misses", "0.5"),
    ("base_hits", "0"),
    ("base_misses", "0"),
    ("alone_hits", "0"),
    ("alone_misses", "0"),
)


def upgrade() -> None:
    with op.batch_alter_table("experiences") as batch:
        batch.add_column(
            sa.Column("eventual_success", sa.Boolean(), nullable=False, server_default=sa.true())
        )
        batch.add_column(
            sa.Column("rejudge", sa.Boolean(), nullable=False, server_default=sa.false())
        )
        batch.add_column(sa.Column("probe_of", sa.String(length=32), nullable=True))
        batch.create_index("ix_experiences_space_rejudge", ["space_id", "rejudge"])
    op.execute("UPDATE experiences SET eventual_success = success")

    with op.batch_alter_table("rules") as batch:
        for name, default in _TALLIES:
            batch.add_column(
                sa.Column(name, sa.Float(), nullable=False, server_default=sa.text(default))
            )
        batch.add_column(
            sa.Column("attributed_from", sa.Integer(), nullable=False, server_default="0")
        )
        batch.add_column(
            sa.Column("tried_episode", sa.Integer(), nullable=False, server_default="0")
        )
    # What rules knew before: their counts become their tallies, their past is not re-judged.
    op.execute(
        "UPDATE rules SET hits = support, misses = contradict, "
        "alone_hits = support, alone_misses = contradict, "
        "attributed_from = attributed_through, tried_episode = reinforced_episode"
    )

    op.create_table(
        "consequences",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("space_id", sa.Integer(), nullable=False),
        sa.Column("cause_id", sa.Integer(), nullable=False),
        sa.Column("effect_id", sa.Integer(), nullable=False),
        sa.Column("inferred", sa.Boolean(), nullable=False),
        sa.Column("undoes", sa.Boolean(), nullable=False),
        sa.ForeignKeyConstraint(
            ["space_id"],
            ["spaces.id"],
            name=op.f("fk_consequences_space_id_spaces"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["cause_id"],
            ["experiences.id"],
            name=op.f("fk_consequences_cause_id_experiences"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["effect_id"],
            ["experiences.id"],
            name=op.f("fk_consequences_effect_id_experiences"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_consequences")),
    )
    op.create_index(
        "uq_consequences_cause_effect", "consequences", ["cause_id", "effect_id"], unique=True
    )
    op.create_index("ix_consequences_effect", "consequences", ["effect_id"])
    op.create_index(op.f("ix_consequences_space_id"), "consequences", ["space_id"])


def downgrade() -> None:
    op.drop_index(op.f("ix_consequences_space_id"), table_name="consequences")
    op.drop_index("ix_consequences_effect", table_name="consequences")
    op.drop_index("uq_consequences_cause_effect", table_name="consequences")
    op.drop_table("consequences")
    with op.batch_alter_table("rules") as batch:
        batch.drop_column("tried_episode")
        batch.drop_column("attributed_from")
        for name, _ in reversed(_TALLIES):
            batch.drop_column(name)
    with op.batch_alter_table("experiences") as batch:
        batch.drop_index("ix_experiences_space_rejudge")
        batch.drop_column("probe_of")
        batch.drop_column("rejudge")
        batch.drop_column("eventual_success")
