"""inspections.scan_index: the one scan of a multi-scan file (E57) inspected (issue 12).

Null (every existing row): all scans of the file, merged with their stored poses.

Revision ID: 20261221_scan_index
Revises: 20261221_class_supersession
Create Date: 2026-12-21 22:30:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_scan_index"
down_revision: str | None = "20261221_class_supersession"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("inspections") as batch:
        batch.add_column(sa.Column("scan_index", sa.Integer(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("inspections") as batch:
        batch.drop_column("scan_index")
