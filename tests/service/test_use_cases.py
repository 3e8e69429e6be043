"""Use cases without HTTP (service/catalog.py, service/inspections.py, service/keys.py) and the
session rule of service/deps.py: reads on the request session, writes in a use case's own
transaction. Real app on SQLite (and PostgreSQL when it answers)."""

from __future__ import annotations

import ast
import asyncio
from pathlib import Path

import pytest

from service import catalog, inspections, keys
from service.deps import get_session
from service.problems import ProblemError
from service.schemas.inspections import InspectionMetadata
from service.storage import repo
from service.storage.models import PartRow, utcnow
from tests.service.conftest import SEED, Svc

ROOT = Path(__file__).resolve().parents[2]


def test_part_names_are_unique_and_a_conflict_stores_nothing(svc: Svc) -> None:
    db = svc.runtime.db
    first = catalog.create_part(db=db, name="P-7", description="gripper jaw")
    with pytest.raises(ProblemError) as err:
        catalog.create_part(db=db, name="P-7")
    assert err.value.status == 409 and "P-7" in (err.value.detail or "")
    with db.session() as s:
        page = repo.list_parts(session=s)
    assert [p.id for p in page.items] == [first.id] and page.items[0].description == "gripper jaw"


def test_design_is_stored_once_per_part_and_needs_its_part(svc: Svc) -> None:
    import json

    db, doc = svc.runtime.db, json.loads(SEED.read_text())
    with pytest.raises(ProblemError) as err:
        catalog.create_design(db=db, part_id="no-such-part", name="J", doc=doc)
    assert err.value.status == 404
    part = catalog.create_part(db=db, name="P-8")
    row, created = catalog.create_design(db=db, part_id=part.id, name="J", doc=doc)
    again, created_again = catalog.create_design(db=db, part_id=part.id, name="J2", doc=doc)
    assert created and not created_again and again.id == row.id and row.admissible


def test_class_is_computed_once_and_needs_its_design(svc: Svc) -> None:
    import json

    db = svc.runtime.db
    with pytest.raises(ProblemError) as err:
        catalog.create_class(
            db=db, design_id="nope", t_vertex=0.1, t_profile=0.1, scanner_sigma=None
        )
    assert err.value.status == 404
    part = catalog.create_part(db=db, name="P-9")
    design, _ = catalog.create_design(
        db=db, part_id=part.id, name="J", doc=json.loads(SEED.read_text())
    )
    row, created = catalog.create_class(
        db=db, design_id=design.id, t_vertex=0.1, t_profile=0.1, scanner_sigma=None
    )
    again, created_again = catalog.create_class(
        db=db, design_id=design.id, t_vertex=0.1, t_profile=0.1, scanner_sigma=None
    )
    assert created and not created_again and again.revision == row.revision
    assert row.lambda_max is not None and row.lambda_max > 0


def test_a_revoked_key_is_refused_at_once(svc: Svc) -> None:
    db, cache = svc.runtime.db, svc.runtime.auth_cache
    row, key = keys.issue_key(db=db, name="station 3", role="operator")
    assert svc.client.get("/v1/parts", headers={"X-API-Key": key}).status_code == 200
    assert keys.revoke_key(db=db, auth_cache=cache, key_id=row.id) is not None
    assert svc.client.get("/v1/parts", headers={"X-API-Key": key}).status_code == 401
    assert keys.revoke_key(db=db, auth_cache=cache, key_id="no-such-key") is None


def test_accept_scan_inspects_and_replays_by_idempotency_key(
    classed: tuple[Svc, str], seed_scan: bytes
) -> None:
    svc, rev = classed
    rt = svc.runtime
    meta = InspectionMetadata(class_revision=rev, side="right", serial="J-1")

    def accept(data: bytes, key: str) -> inspections.Accepted:
        return inspections.accept_scan(
            rt=rt, scan=rt.blobs.write_temp(data), filename="jaw.ply", meta=meta, fmt="ply",
            idempotency_key=key, api_key_id=None,
        )  # fmt: skip

    first = accept(seed_scan, "k-1")
    assert not first.replayed and first.inspection.state == "completed"
    assert first.inspection.verdict == "pass" and first.inspection.result is not None
    assert first.inspection.result.verdict == "pass"
    again = accept(seed_scan, "k-1")
    assert again.replayed and again.inspection.id == first.inspection.id
    with pytest.raises(ProblemError) as err:
        accept(seed_scan + b"\n", "k-1")  # other bytes, same key
    assert err.value.status == 422 and err.value.slug == "idempotency-key-mismatch"
    with rt.db.session() as s:
        found = inspections.find_inspection(session=s, inspection_id=first.inspection.id)
    assert found == first.inspection


def test_accept_scan_refuses_an_unknown_class_and_keeps_nothing(svc: Svc, seed_scan: bytes) -> None:
    rt = svc.runtime
    meta = InspectionMetadata(class_revision="f" * 64, side="right")
    with pytest.raises(ProblemError) as err:
        inspections.accept_scan(
            rt=rt, scan=rt.blobs.write_temp(seed_scan), filename="jaw.ply", meta=meta,
            fmt="ply", idempotency_key=None, api_key_id=None,
        )  # fmt: skip
    assert err.value.status == 422
    assert err.value.extensions["errors"][0]["field"] == "class_revision"
    assert not [p for p in rt.blobs.scans.rglob("*") if p.is_file()]  # no scan was kept


def test_the_request_session_only_reads(svc: Svc) -> None:
    async def use_it() -> None:  # the dependency is an async generator (made on the loop)
        deps = get_session(svc.runtime)
        session = await anext(deps)
        assert repo.list_parts(session=session).count == 0  # reading is fine
        session.add(PartRow(id=repo.new_id(), name="sneaky", description="", created_at=utcnow()))
        with pytest.raises(RuntimeError, match="only reads"):
            session.flush()
        await deps.aclose()

    asyncio.run(use_it())
    with svc.runtime.db.session() as s:
        assert repo.get_part_by_name(session=s, name="sneaky") is None


def _opens_a_session(node: ast.AST) -> bool:
    """``x.y.session(...)``, e.g. ``rt.db.session()``."""
    return (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr == "session"
        and isinstance(node.func.value, ast.Attribute)
    )


def test_routers_only_translate_http() -> None:
    """No router imports SQLAlchemy, opens a session or transaction, or commits."""
    for path in sorted((ROOT / "service" / "api").glob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            where = f"{path.name}:{getattr(node, 'lineno', 0)}"
            if isinstance(node, ast.Import | ast.ImportFrom):
                mods = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                )
                assert not any(m.split(".")[0] == "sqlalchemy" for m in mods), where
            if isinstance(node, ast.Attribute) and node.attr in (
                "transaction",
                "commit",
                "rollback",
            ):
                raise AssertionError(f"{where} writes: move it into a use case")
            assert not _opens_a_session(node), f"{where} opens a session: use SessionDep"
