"""The Alembic history: one linear chain with one head, and the characteristics backfill.

Runs on SQLite and, when it answers, on the real PostgreSQL (own schema per test).
"""

from __future__ import annotations

import datetime as dt
from typing import Any

import pytest
import sqlalchemy as sa
from alembic.script import ScriptDirectory

from service.reports.context import method_of
from service.storage.db import Database
from service.storage.migrate import MIGRATIONS, alembic_config, upgrade

CHARACTERISTICS_REVISION = "20261221_characteristics"


def _script() -> ScriptDirectory:
    return ScriptDirectory.from_config(alembic_config())


def test_history_is_one_linear_chain_with_one_head() -> None:
    """Two engineers who add a migration at once must chain one onto the other (never two
    heads, never a merge point): every revision has at most one parent and one child."""
    script = _script()
    heads = script.get_heads()
    assert len(heads) == 1, f"several migration heads {heads}: chain the newer onto the other"
    revs = list(script.walk_revisions())
    roots = [r for r in revs if r.down_revision is None]
    assert len(roots) == 1
    children: dict[str, int] = {}
    for r in revs:
        assert not isinstance(r.down_revision, tuple | list), f"{r.revision} is a merge"
        if r.down_revision is not None:
            children[r.down_revision] = children.get(r.down_revision, 0) + 1
    assert all(n == 1 for n in children.values()), children
    # the dated file names sort in the order of the chain
    files = sorted(p.name for p in (MIGRATIONS / "versions").glob("2*.py"))
    chain = [r.module.__file__ for r in reversed(revs)]
    assert [str(f).rsplit("/", 1)[-1] for f in chain] == files


RESULT: dict[str, Any] = {
    "verdict": "fail",
    "characteristics": [
        {"name": "lambda:R1.p", "kind": "lambda", "feature": "R1.p", "value": 14.2,
         "lower": 0.0, "upper": 29.3, "U": 0.03, "decision": "conform", "reason": ""},
        {"name": "profile:R1", "kind": "profile", "feature": "R1", "value": 0.08,
         "lower": None, "upper": 0.05, "U": 0.01, "decision": "nonconform", "reason": "proud"},
        {"name": "vertex:R2.q", "kind": "vertex_position", "feature": "R2.q", "value": None,
         "lower": None, "upper": 0.1, "U": 0.0, "decision": "inconclusive", "reason": "unseen"},
        {"name": "admissibility", "kind": "admissibility", "feature": "jaw", "value": 1.0,
         "lower": 1.0, "upper": None, "U": 0.0, "decision": "conform", "reason": ""},
    ],
}  # fmt: skip


@pytest.fixture
def db(settings_factory: Any) -> Any:
    s = settings_factory()
    database = Database(s.effective_database_url, schema=s.database_schema)
    yield database
    database.dispose()


def test_upgrade_backfills_characteristics_of_existing_inspections(db: Database) -> None:
    before = _script().get_revision(CHARACTERISTICS_REVISION).down_revision
    assert isinstance(before, str)
    upgrade(db, before)
    now = dt.datetime(2026, 12, 1, tzinfo=dt.UTC)
    js = sa.JSON()

    def put(c: sa.Connection, table: str, *rows: dict[str, Any]) -> None:
        cols = [sa.column(k, js if isinstance(v, dict | list) or k == "result" else None)
                for k, v in rows[0].items()]  # fmt: skip
        c.execute(sa.table(table, *cols).insert(), list(rows))

    with db.engine.begin() as c:
        put(c, "parts", {"id": "p", "name": "p", "description": "", "created_at": now})
        put(c, "designs", {"id": "d", "part_id": "p", "name": "d", "digest": "x", "document": {},
                           "admissible": True, "failures": [], "created_at": now})  # fmt: skip
        put(c, "tolerance_classes", {"revision": "r" * 64, "design_id": "d", "t_vertex": 0.1,
                                     "t_profile": 0.1, "scanner_sigma": 0.02, "document": {},
                                     "created_at": now})  # fmt: skip
        put(c, "scans", {"sha256": "s" * 64, "size": 1, "format": "ply", "n_points": 1,
                         "created_at": now})  # fmt: skip
        base = {"class_revision": "r" * 64, "side": "right", "scan_sha256": "s" * 64,
                "fingerprint": "f", "synchronous": True, "created_at": now, "updated_at": now}  # fmt: skip
        put(c, "inspections", base | {"id": "done", "state": "completed", "result": RESULT},
            base | {"id": "queued", "state": "queued", "result": None})  # fmt: skip
    upgrade(db)
    with db.engine.connect() as c:
        rows = c.execute(
            sa.text("SELECT inspection_id, position, name, kind, method, value, lower, upper, u, "
                    "decision, reason FROM characteristics ORDER BY position")
        ).all()  # fmt: skip
        lots = c.execute(sa.text("SELECT lot FROM inspections")).all()
    assert [r.inspection_id for r in rows] == ["done"] * 4
    assert [r.method for r in rows] == [method_of(ch) for ch in RESULT["characteristics"]]
    assert [r.method for r in rows] == ["lambda/fit-1", "profile/fit-1", "vertex/fit-1",
                                        "admissibility/problem1-1"]  # fmt: skip
    assert (rows[1].value, rows[1].lower, rows[1].upper, rows[1].u) == (0.08, None, 0.05, 0.01)
    assert rows[1].decision == "nonconform" and rows[1].reason == "proud"
    assert rows[2].value is None
    assert lots == [(None,), (None,)]


def test_class_supersession_keeps_revisions_and_one_current_per_parameter_set(
    db: Database,
) -> None:
    """20261221_class_supersession: a stored class referenced by an inspection survives the
    table rebuild unverified (so the service re-checks it); only one *current* revision per
    design and parameter set, any number of superseded ones."""
    before = _script().get_revision("20261221_class_supersession").down_revision
    assert isinstance(before, str)
    upgrade(db, before)
    now = dt.datetime(2026, 12, 1, tzinfo=dt.UTC)
    cls = {"design_id": "d", "t_vertex": 0.1, "t_profile": 0.1, "scanner_sigma": 0.02,
           "created_at": now}  # fmt: skip
    with db.engine.begin() as c:
        c.execute(sa.text("INSERT INTO parts (id, name, description, created_at) "
                          "VALUES ('p', 'p', '', :t)"), {"t": now})  # fmt: skip
        c.execute(sa.text("INSERT INTO designs (id, part_id, name, digest, document, admissible, "
                          "failures, created_at) VALUES ('d', 'p', 'd', 'x', '{}', true, '[]', :t)"),
                  {"t": now})  # fmt: skip
        c.execute(sa.text("INSERT INTO tolerance_classes (revision, design_id, t_vertex, t_profile, "
                          "scanner_sigma, document, created_at) VALUES (:r, :design_id, :t_vertex, "
                          ":t_profile, :scanner_sigma, '{}', :created_at)"), cls | {"r": "a" * 64})  # fmt: skip
        c.execute(sa.text("INSERT INTO scans (sha256, size, format, n_points, created_at) "
                          "VALUES (:s, 1, 'ply', 1, :t)"), {"s": "s" * 64, "t": now})  # fmt: skip
        c.execute(sa.text("INSERT INTO inspections (id, class_revision, side, scan_sha256, state, "
                          "fingerprint, synchronous, created_at, updated_at) VALUES ('i', :r, "
                          "'right', :s, 'completed', 'f', true, :t, :t)"),
                  {"r": "a" * 64, "s": "s" * 64, "t": now})  # fmt: skip
    upgrade(db)
    insert = sa.text("INSERT INTO tolerance_classes (revision, design_id, t_vertex, t_profile, "
                     "scanner_sigma, document, created_at) VALUES (:r, :design_id, :t_vertex, "
                     ":t_profile, :scanner_sigma, '{}', :created_at)")  # fmt: skip
    with db.engine.connect() as c:
        row = c.execute(
            sa.text("SELECT superseded_by, verified_mechanics FROM tolerance_classes")
        ).one()
        assert tuple(row) == (None, None)
        assert c.execute(sa.text("SELECT class_revision FROM inspections")).scalar() == "a" * 64
    with pytest.raises(sa.exc.IntegrityError), db.engine.begin() as c:
        c.execute(insert, cls | {"r": "b" * 64})  # a second current revision
    with db.engine.begin() as c:
        c.execute(sa.text("UPDATE tolerance_classes SET superseded_by = :b"), {"b": "b" * 64})
        c.execute(insert, cls | {"r": "b" * 64})
    with db.engine.connect() as c:
        n = c.execute(sa.text("SELECT count(*) FROM tolerance_classes")).scalar()
    assert n == 2
