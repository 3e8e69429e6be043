"""The production lot of an inspection: given with the upload (form field or query parameter),
stored on the inspection, shown by it, filtered on by the list, printed on its reports."""

from __future__ import annotations

from tests.service.conftest import Svc

Classed = tuple[Svc, str]


def test_lot_from_form_or_query_is_stored_listed_and_reported(
    classed: Classed, seed_scan: bytes
) -> None:
    svc, rev = classed
    form = svc.client.post(
        "/v1/inspections",
        files={"scan": ("jaw.ply", seed_scan)},
        data={"class_revision": rev, "side": "right", "serial": "SN-1", "lot": "L-2026-51"},
        headers=svc.h("operator"),
    )
    assert form.status_code == 201, form.text
    assert form.json()["lot"] == "L-2026-51"
    raw = svc.client.post(
        "/v1/inspections",
        params={"class_revision": rev, "side": "right", "format": "ply", "lot": "L-other"},
        content=seed_scan,
        headers=svc.h("operator") | {"Content-Type": "application/octet-stream"},
    )
    assert raw.status_code == 201 and raw.json()["lot"] == "L-other", raw.text
    listed = svc.client.get("/v1/inspections", params={"lot": "L-2026-51"}, headers=svc.h())
    assert [i["id"] for i in listed.json()["data"]] == [form.json()["id"]]
    assert svc.client.get("/v1/inspections", headers=svc.h()).json()["count"] == 2
    rep = svc.client.get(f"/v1/inspections/{form.json()['id']}/report.qif", headers=svc.h())
    assert rep.status_code == 200 and b"L-2026-51" in rep.content
    bad = svc.client.post(
        "/v1/inspections",
        files={"scan": ("jaw.ply", seed_scan)},
        data={"class_revision": rev, "side": "right", "lot": "x" * 201},
        headers=svc.h("operator"),
    )
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "lot"
