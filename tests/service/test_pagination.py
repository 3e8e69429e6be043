"""Listing inspections: filters and cursor pagination (stable while new rows arrive)."""

from __future__ import annotations

import datetime as dt

from service.storage import repo
from service.storage.models import InspectionRow
from tests.service.conftest import Svc

T0 = dt.datetime(2026, 1, 1, 8, 0, tzinfo=dt.UTC)


def _rows(svc: Svc, rev: str, n: int, start: int = 0) -> list[str]:
    ids = []
    with svc.runtime.db.transaction() as s:
        repo.add_scan(session=s, sha256="a" * 64, size=1, fmt="ply", n_points=1)
        for i in range(start, start + n):
            t = T0 + dt.timedelta(minutes=i)
            row = InspectionRow(
                id=repo.new_id(), class_revision=rev, side="right", serial=f"SN-{i % 3}",
                station="QC-1" if i % 2 else "QC-2", operator=None, scan_sha256="a" * 64,
                filename=None, state="completed", verdict=("pass", "fail", "inconclusive")[i % 3],
                fingerprint=str(i), synchronous=True, created_at=t, updated_at=t, completed_at=t,
            )  # fmt: skip
            s.add(row)
            ids.append(row.id)
    return ids


def _all_pages(svc: Svc, **params: object) -> tuple[list[str], int]:
    seen: list[str] = []
    cursor = None
    total = -1
    while True:
        q = dict(params) | ({"cursor": cursor} if cursor else {})
        body = svc.client.get("/v1/inspections", params=q, headers=svc.h("operator")).json()
        total = body["count"]
        seen += [d["id"] for d in body["data"]]
        cursor = body["next_cursor"]
        if not cursor:
            return seen, total


def test_pages_cover_everything_once_newest_first(classed: tuple[Svc, str]) -> None:
    svc, rev = classed
    ids = _rows(svc, rev, 17)
    seen, total = _all_pages(svc, limit=4)
    assert total == 17 and seen == ids[::-1]


def test_new_rows_do_not_shift_pages(classed: tuple[Svc, str]) -> None:
    svc, rev = classed
    ids = _rows(svc, rev, 10)
    h = svc.h("operator")
    first = svc.client.get("/v1/inspections", params={"limit": 4}, headers=h).json()
    _rows(svc, rev, 5, start=100)  # newer inspections arrive meanwhile
    rest, _ = _all_pages(svc, limit=4, cursor=first["next_cursor"])
    assert [d["id"] for d in first["data"]] + rest[: 10 - 4] == ids[::-1]


def test_filters_combine(classed: tuple[Svc, str]) -> None:
    svc, rev = classed
    _rows(svc, rev, 12)
    seen, total = _all_pages(svc, serial="SN-1", limit=2)
    assert total == 4 and len(seen) == 4
    body = svc.client.get(
        "/v1/inspections",
        params={"verdict": "fail", "station": "QC-1", "class_revision": rev},
        headers=svc.h("operator"),
    ).json()
    assert body["count"] == 2 and all(
        d["verdict"] == "fail" and d["station"] == "QC-1" for d in body["data"]
    )
    after = (T0 + dt.timedelta(minutes=3)).isoformat()
    before = (T0 + dt.timedelta(minutes=6)).isoformat()
    body = svc.client.get("/v1/inspections", params={"created_after": after, "created_before": before},
                          headers=svc.h()).json()  # fmt: skip
    assert body["count"] == 3
    naive = svc.client.get(
        "/v1/inspections", params={"created_after": "2026-01-01T08:10:00"}, headers=svc.h()
    )
    assert naive.json()["count"] == 2
    none = svc.client.get(
        "/v1/inspections", params={"class_revision": "0" * 64}, headers=svc.h()
    ).json()
    assert none == {"data": [], "count": 0, "next_cursor": None}
