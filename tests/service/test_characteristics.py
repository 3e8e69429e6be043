"""The characteristic rows of an inspection: written with its result, read by SPC.

Runs on SQLite and, when it answers, on the real PostgreSQL (own schema per test).
"""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import select

from service.reports.context import method_of
from service.storage import repo
from service.storage.models import CharacteristicRow
from tests.service.conftest import Svc

Classed = tuple[Svc, str]


def test_completed_inspection_stores_one_row_per_characteristic(
    classed: Classed, seed_scan: bytes
) -> None:
    """The rows equal the result's characteristics (value, limits, U, decision, reason) and
    carry the method names the inspection CSV prints, so statistics never mix methods."""
    svc, rev = classed
    r = svc.client.post(
        "/v1/inspections",
        files={"scan": ("jaw.ply", seed_scan)},
        data={"class_revision": rev, "side": "right", "serial": "SN-1"},
        headers=svc.h("operator"),
    )
    assert r.status_code == 201, r.text
    body = r.json()
    chars = body["result"]["characteristics"]
    with svc.runtime.db.session() as s:
        rows = repo.characteristics_for(session=s, inspection_ids=[body["id"]])[body["id"]]
    assert len(rows) == len(chars) > 0
    for row, c in zip(rows, chars, strict=True):
        assert (row.name, row.kind, row.feature) == (c["name"], c["kind"], c["feature"])
        assert (row.value, row.lower, row.upper, row.u) == (
            c["value"],
            c["lower"],
            c["upper"],
            c["U"],
        )
        assert (row.decision, row.reason) == (c["decision"], c["reason"])
        assert row.method == method_of(c)
    assert {r.method for r in rows if r.kind == "lambda"} == {"lambda/fit-1"}


def test_rejected_inspection_has_no_characteristic_rows(classed: Classed, tmp_path: Path) -> None:
    """A scan that is read but cannot be inspected (too few points on the jaw) has none."""
    svc, rev = classed
    import numpy as np

    from core.scan.formats import write_scan

    pts = np.random.default_rng(1).uniform(0, 100, size=(5000, 3))
    path = tmp_path / "noise.ply"
    write_scan(pts, path)
    r = svc.client.post(
        "/v1/inspections",
        files={"scan": ("noise.ply", path.read_bytes())},
        data={"class_revision": rev, "side": "right"},
        headers=svc.h("operator"),
    )
    assert r.status_code == 201 and r.json()["state"] == "rejected", r.text
    with svc.runtime.db.session() as s:
        assert list(s.scalars(select(CharacteristicRow))) == []
