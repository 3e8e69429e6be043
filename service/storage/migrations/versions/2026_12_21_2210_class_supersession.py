"""tolerance_classes: supersession and mechanics verification (issue 10 item 2, stored classes).

A revision is immutable; when a later mechanics version computes a different class for the
same design and parameters, the stored revision is marked ``superseded_by`` the new one (both
kept). Hence the unique (design, t_vertex, t_profile, scanner_sigma) constraint becomes a
unique index over the current (not superseded) revisions only. ``verified_mechanics`` records
the mechanics version that last re-checked a revision (so the start-up check is not repeated).

Revision ID: 20261221_class_supersession
Revises: 20261221_design_syntheses
Create Date: 2026-12-21 22:10:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_class_supersession"
down_revision: str | None = "20261221_design_syntheses"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

_PARAMS = ["design_id", "t_vertex", "t_profile", "scanner_sigma"]
_CURRENT = sa.text("superseded_by IS NULL")


def upgrade() -> None:
    with op.batch_alter_table("tolerance_classes", schema=None) as batch_op:
        batch_op.add_column(sa.Column("superseded_by", sa.String(length=64), nullable=True))
        batch_op.add_column(sa.Column("superseded_at", sa.DateTime(timezone=True), nullable=True))
        batch_op.add_column(sa.Column("verified_mechanics", sa.String(length=64), nullable=True))
        batch_op.add_column(sa.Column("verified_at", sa.DateTime(timezone=True), nullable=True))
        batch_op.drop_constraint("uq_tolerance_classes_params", type_="unique")
        batch_op.create_index(
            batch_op.f("ix_tolerance_classes_superseded_by"), ["superseded_by"], unique=False
        )
        batch_op.create_index(
            "uq_tolerance_classes_current_params",
            _PARAMS,
            unique=True,
            sqlite_where=_CURRENT,
            postgresql_where=_CURRENT,
        )


def downgrade() -> None:
    with op.batch_alter_table("tolerance_classes", schema=None) as batch_op:
        batch_op.drop_index("uq_tolerance_classes_current_params")
        batch_op.drop_index(batch_op.f("ix_tolerance_classes_superseded_by"))
        batch_op.create_unique_constraint("uq_tolerance_classes_params", _PARAMS)
        batch_op.drop_column("verified_at")
        batch_op.drop_column("verified_mechanics")
        batch_op.drop_column("superseded_at")
        batch_op.drop_column("superseded_by")
