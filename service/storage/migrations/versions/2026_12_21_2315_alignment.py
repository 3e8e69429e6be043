"""inspections.alignment: the alignment requested on upload (issue 12).

datum | best-fit | fixture; null (every existing row): datum, the default.

Revision ID: 20261221_alignment
Revises: 20261221_scan_index
Create Date: 2026-12-21 23:15:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_alignment"
down_revision: str | None = "20261221_scan_index"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("inspections") as batch:
        batch.add_column(sa.Column("alignment", sa.String(16), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("inspections") as batch:
        batch.drop_column("alignment")
