"""design_syntheses: J_max synthesis requests (issue 15), synchronous or as a job.

Revision ID: 20261221_design_syntheses
Revises: 20261221_batches_completed
Create Date: 2026-12-21 22:00:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_design_syntheses"
down_revision: str | None = "20261221_batches_completed"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "design_syntheses",
        sa.Column("id", sa.String(length=36), nullable=False),
        sa.Column("part_id", sa.String(length=36), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("part_document", sa.JSON(), nullable=False),
        sa.Column("store", sa.Boolean(), nullable=False),
        sa.Column("state", sa.String(length=16), nullable=False),
        sa.Column("job_id", sa.String(length=36), nullable=True),
        sa.Column("result", sa.JSON(), nullable=True),
        sa.Column("problem", sa.JSON(), nullable=True),
        sa.Column("design_id", sa.String(length=36), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("completed_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(["part_id"], ["parts.id"]),
        sa.ForeignKeyConstraint(["job_id"], ["jobs.id"]),
        sa.ForeignKeyConstraint(["design_id"], ["designs.id"]),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("job_id"),
    )
    with op.batch_alter_table("design_syntheses", schema=None) as batch_op:
        batch_op.create_index("ix_design_syntheses_part_id", ["part_id"], unique=False)
        batch_op.create_index("ix_design_syntheses_created_at", ["created_at"], unique=False)


def downgrade() -> None:
    with op.batch_alter_table("design_syntheses", schema=None) as batch_op:
        batch_op.drop_index("ix_design_syntheses_created_at")
        batch_op.drop_index("ix_design_syntheses_part_id")
    op.drop_table("design_syntheses")
