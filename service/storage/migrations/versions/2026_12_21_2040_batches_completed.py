"""batches.completed_at: when a batch's last item finished (batch.completed was enqueued).

Batches that were already complete keep null: their event time has passed.

Revision ID: 20261221_batches_completed
Revises: 20261221_stations
Create Date: 2026-12-21 20:40:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_batches_completed"
down_revision: str | None = "20261221_stations"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("batches", schema=None) as batch_op:
        batch_op.add_column(sa.Column("completed_at", sa.DateTime(timezone=True), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("batches", schema=None) as batch_op:
        batch_op.drop_column("completed_at")
