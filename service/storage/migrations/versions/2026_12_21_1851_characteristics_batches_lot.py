"""characteristics (one row per judged characteristic), batches, batch_items, inspections.lot.

Backfills ``characteristics`` from the result JSON of every completed inspection, with the
method names of the definitions in force when this migration was written (the same names the
inspection CSV prints as defaults, service.reports.context.DEFAULT_METHODS). They are frozen
here on purpose: a later change of a definition gets a new name in the code, and the rows of
inspections measured before it keep the old one.

Revision ID: 20261221_characteristics
Revises: 20261221_webhooks
Create Date: 2026-12-21 18:51:00
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "20261221_characteristics"
down_revision: str | None = "20261221_webhooks"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

#: the methods of today's definitions (frozen: see the module docstring)
METHODS_2026_12 = {
    "lambda": "lambda/fit-1",
    "vertex_position": "vertex/fit-1",
    "profile": "profile/fit-1",
    "admissibility": "admissibility/problem1-1",
    "defect": "defect/fit-1",
}


def _number(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) and not isinstance(x, bool) else None


def characteristic_rows(inspection_id: str, result: Any) -> Iterator[dict[str, Any]]:
    """The characteristics rows of one stored result (nothing for a malformed one)."""
    chars = result.get("characteristics") if isinstance(result, dict) else None
    for i, c in enumerate(chars if isinstance(chars, list) else []):
        if not isinstance(c, dict) or not c.get("name"):
            continue
        kind = str(c.get("kind") or "")
        yield {
            "inspection_id": inspection_id,
            "position": i,
            "name": str(c["name"])[:100],
            "kind": kind[:32],
            "feature": str(c.get("feature") or "")[:100],
            "method": str(c.get("method") or METHODS_2026_12.get(kind, f"{kind}/fit-1"))[:64],
            "value": _number(c.get("value")),
            "lower": _number(c.get("lower")),
            "upper": _number(c.get("upper")),
            "u": _number(c.get("U")),
            "decision": str(c.get("decision") or "")[:16],
            "reason": str(c.get("reason") or ""),
        }


def upgrade() -> None:
    with op.batch_alter_table("inspections", schema=None) as batch_op:
        batch_op.add_column(sa.Column("lot", sa.String(length=200), nullable=True))
        batch_op.create_index("ix_inspections_lot", ["lot"], unique=False)
        batch_op.create_index(
            "ix_inspections_class_created", ["class_revision", "created_at"], unique=False
        )

    chars = op.create_table(
        "characteristics",
        sa.Column("inspection_id", sa.String(length=36), nullable=False),
        sa.Column("position", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=100), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("feature", sa.String(length=100), nullable=False),
        sa.Column("method", sa.String(length=64), nullable=False),
        sa.Column("value", sa.Float(), nullable=True),
        sa.Column("lower", sa.Float(), nullable=True),
        sa.Column("upper", sa.Float(), nullable=True),
        sa.Column("u", sa.Float(), nullable=True),
        sa.Column("decision", sa.String(length=16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.ForeignKeyConstraint(
            ["inspection_id"],
            ["inspections.id"],
            name=op.f("fk_characteristics_inspection_id_inspections"),
        ),
        sa.PrimaryKeyConstraint("inspection_id", "position", name=op.f("pk_characteristics")),
    )
    with op.batch_alter_table("characteristics", schema=None) as batch_op:
        batch_op.create_index("ix_characteristics_name_method", ["name", "method"], unique=False)

    op.create_table(
        "batches",
        sa.Column("id", sa.String(length=36), nullable=False),
        sa.Column("class_revision", sa.String(length=64), nullable=False),
        sa.Column("state", sa.String(length=16), nullable=False),
        sa.Column("n_items", sa.Integer(), nullable=False),
        sa.Column("source", sa.String(length=16), nullable=False),
        sa.Column("idempotency_key", sa.String(length=255), nullable=True),
        sa.Column("fingerprint", sa.String(length=64), nullable=False),
        sa.Column("api_key_id", sa.String(length=36), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("accepted_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(
            ["api_key_id"], ["api_keys.id"], name=op.f("fk_batches_api_key_id_api_keys")
        ),
        sa.ForeignKeyConstraint(
            ["class_revision"],
            ["tolerance_classes.revision"],
            name=op.f("fk_batches_class_revision_tolerance_classes"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_batches")),
        sa.UniqueConstraint("idempotency_key", name=op.f("uq_batches_idempotency_key")),
    )
    with op.batch_alter_table("batches", schema=None) as batch_op:
        batch_op.create_index("ix_batches_created", ["created_at", "id"], unique=False)
        batch_op.create_index(
            batch_op.f("ix_batches_class_revision"), ["class_revision"], unique=False
        )

    op.create_table(
        "batch_items",
        sa.Column("batch_id", sa.String(length=36), nullable=False),
        sa.Column("position", sa.Integer(), nullable=False),
        sa.Column("file", sa.String(length=255), nullable=False),
        sa.Column("side", sa.String(length=8), nullable=False),
        sa.Column("serial", sa.String(length=200), nullable=False),
        sa.Column("station", sa.String(length=200), nullable=True),
        sa.Column("operator", sa.String(length=200), nullable=True),
        sa.Column("lot", sa.String(length=200), nullable=True),
        sa.Column("inspection_id", sa.String(length=36), nullable=True),
        sa.Column("problem", sa.JSON(), nullable=True),
        sa.ForeignKeyConstraint(
            ["batch_id"], ["batches.id"], name=op.f("fk_batch_items_batch_id_batches")
        ),
        sa.ForeignKeyConstraint(
            ["inspection_id"],
            ["inspections.id"],
            name=op.f("fk_batch_items_inspection_id_inspections"),
        ),
        sa.PrimaryKeyConstraint("batch_id", "position", name=op.f("pk_batch_items")),
    )
    with op.batch_alter_table("batch_items", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_batch_items_inspection_id"), ["inspection_id"], unique=False
        )

    _backfill(chars)


def _backfill(chars: sa.Table) -> None:
    """Characteristic rows of the inspections completed before this migration."""
    bind = op.get_bind()
    insp = sa.table(
        "inspections", sa.column("id", sa.String()), sa.column("state", sa.String()),
        sa.column("result", sa.JSON()),
    )  # fmt: skip
    done = insp.c.state == "completed"
    ids = [r[0] for r in bind.execute(sa.select(insp.c.id).where(done).order_by(insp.c.id))]
    for start in range(0, len(ids), 500):  # a page of results at a time: bounded memory
        page = ids[start : start + 500]
        rows = bind.execute(sa.select(insp.c.id, insp.c.result).where(insp.c.id.in_(page)))
        batch = [r for ident, result in rows for r in characteristic_rows(ident, result)]
        if batch:
            bind.execute(chars.insert(), batch)


def downgrade() -> None:
    with op.batch_alter_table("batch_items", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_batch_items_inspection_id"))
    op.drop_table("batch_items")
    with op.batch_alter_table("batches", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_batches_class_revision"))
        batch_op.drop_index("ix_batches_created")
    op.drop_table("batches")
    with op.batch_alter_table("characteristics", schema=None) as batch_op:
        batch_op.drop_index("ix_characteristics_name_method")
    op.drop_table("characteristics")
    with op.batch_alter_table("inspections", schema=None) as batch_op:
        batch_op.drop_index("ix_inspections_class_created")
        batch_op.drop_index("ix_inspections_lot")
        batch_op.drop_column("lot")
