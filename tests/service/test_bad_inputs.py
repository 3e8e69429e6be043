"""Every kind of bad upload gets its documented 4xx problem and leaves no row and no file."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sqlalchemy import func, select

from service.storage.models import InspectionRow, JobRow, ScanRow
from tests.service.conftest import Svc, install_class, start

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

NAN_XYZ = b"".join(b"%f %f %f\n" % (i, i % 7, i % 3) for i in range(200)) + b"nan 1 2\n"
FEW_XYZ = b"1 2 3\n4 5 6\n7 8 9\n"


def _assert_nothing_kept(svc: Svc) -> None:
    with svc.runtime.db.session() as s:
        for model in (InspectionRow, JobRow, ScanRow):
            assert s.scalar(select(func.count()).select_from(model)) == 0, model.__tablename__
    assert svc.runtime.blobs.files() == []
    assert svc.runtime.blobs.temp_files() == []


CASES: list[tuple[str, dict[str, Any], int, str, str | None]] = [
    # (name, request kwargs, status, problem slug, field named)
    ("no side", {"data": {"side": None}}, 422, "validation", "side"),
    ("bad side", {"data": {"side": "up"}}, 422, "validation", "side"),
    ("unknown field", {"data": {"colour": "red"}}, 422, "validation", "colour"),
    ("unknown class", {"data": {"class_revision": "f" * 64}}, 422, "validation", "class_revision"),
    ("serial too long", {"data": {"serial": "x" * 300}}, 422, "validation", "serial"),
    ("bad format", {"data": {"format": "docx"}}, 422, "validation", "format"),
    ("no format", {"name": "jaw.bin"}, 415, "unsupported-media-type", None),
    ("garbage ply", {"scan": b"ply\nthis is not a ply file\n"}, 422, "scan-format", None),
    ("empty file", {"scan": b""}, 422, "scan-format", None),
    ("nan points", {"scan": NAN_XYZ, "name": "jaw.xyz"}, 422, "scan-non-finite", None),
    ("too few points", {"scan": FEW_XYZ, "name": "jaw.xyz"}, 422, "scan-insufficient-points", None),
    ("no scan part", {"scan": None}, 422, "validation", "scan"),
]


def test_refused_multipart_uploads(classed: tuple[Svc, str], seed_scan: bytes) -> None:
    """One app, every case in turn (each must leave nothing behind before the next)."""
    svc, rev = classed
    for name, kw, code, slug, field in CASES:
        form: dict[str, Any] = {"class_revision": rev, "side": "right"} | kw.get("data", {})
        form = {k: v for k, v in form.items() if v is not None}
        scan = kw.get("scan", seed_scan)
        files = (
            {"scan": (kw.get("name", "jaw.ply"), scan)}
            if scan is not None
            else {"other": ("x.txt", b"x")}
        )
        r = svc.client.post("/v1/inspections", files=files, data=form, headers=svc.h("operator"))
        assert r.status_code == code, (name, r.text)
        assert r.headers["content-type"].startswith("application/problem+json"), name
        doc = r.json()
        assert doc["type"] == f"urn:jawqc:problem:{slug}" and doc["status"] == code, name
        if field is not None:
            assert field in [e["field"] for e in doc["errors"]], name
        assert "upload-" not in doc.get("detail", ""), name  # the temp name never leaks
        _assert_nothing_kept(svc)


def test_refused_raw_uploads(classed: tuple[Svc, str], seed_scan: bytes) -> None:
    svc, rev = classed
    q = {"class_revision": rev, "side": "right", "format": "ply"}
    h = svc.h("operator")
    r = svc.client.post(
        "/v1/inspections", params=q, content=seed_scan, headers=h | {"Content-Type": "image/png"}
    )
    assert r.status_code == 415 and r.json()["type"] == "urn:jawqc:problem:unsupported-media-type"
    r = svc.client.post(
        "/v1/inspections", params=q, content=seed_scan, headers=h
    )  # no content type
    assert r.status_code == 415
    r = svc.client.post(
        "/v1/inspections", params=q | {"side": "front"}, content=seed_scan,
        headers=h | {"Content-Type": "application/octet-stream"},
    )  # fmt: skip
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "side"
    bad = b'--xyz\r\nContent-Disposition: form-data; name="scan"\r\n\r\nunterminated'
    r = svc.client.post(
        "/v1/inspections",
        content=bad,
        headers=h | {"Content-Type": "multipart/form-data; boundary=xyz"},
    )
    assert r.status_code in (400, 422)
    r = svc.client.post("/v1/inspections", params=q, content=seed_scan,
                        headers={"Content-Type": "application/octet-stream"})  # fmt: skip
    assert r.status_code == 401
    _assert_nothing_kept(svc)


def test_upload_cap_is_413(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    for svc in start(settings_factory(max_upload_bytes=10_000)):
        rev = install_class(svc.runtime, seed_tclass)
        q = {"class_revision": rev, "side": "right", "format": "ply"}
        h = svc.h("operator") | {"Content-Type": "application/octet-stream"}
        r = svc.client.post("/v1/inspections", params=q, content=seed_scan, headers=h)
        assert r.status_code == 413 and r.json()["type"] == "urn:jawqc:problem:payload-too-large"

        def chunks() -> Any:  # no Content-Length: the streamed count must stop it
            for i in range(0, len(seed_scan), 4096):
                yield seed_scan[i : i + 4096]

        r = svc.client.post("/v1/inspections", params=q, content=chunks(), headers=h)
        assert r.status_code == 413
        r = svc.client.post("/v1/inspections", files={"scan": ("jaw.ply", seed_scan)},
                            data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"))  # fmt: skip
        assert r.status_code == 413
        _assert_nothing_kept(svc)


def test_json_errors_name_the_field(svc: Svc) -> None:
    c = svc.client
    r = c.post("/v1/designs", json={"part_id": "x", "name": "n"}, headers=svc.h("engineer"))
    assert r.status_code == 422 and [e["field"] for e in r.json()["errors"]] == ["design"]
    r = c.get("/v1/inspections", params={"limit": 0}, headers=svc.h())
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "limit"
    r = c.get("/v1/inspections", params={"cursor": "nope"}, headers=svc.h())
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "cursor"
    r = c.get("/v1/inspections/does-not-exist", headers=svc.h())
    assert r.status_code == 404 and r.json()["type"] == "urn:jawqc:problem:not-found"
    r = c.put("/v1/parts", headers=svc.h())
    assert r.status_code == 405 and r.headers["content-type"].startswith("application/problem+json")


def test_json_body_cap_is_413(settings_factory: Any) -> None:
    for svc in start(settings_factory(max_json_bytes=1000)):
        r = svc.client.post("/v1/parts", json={"name": "x" * 5000}, headers=svc.h("engineer"))
        assert r.status_code == 413 and r.json()["type"] == "urn:jawqc:problem:payload-too-large"
        assert svc.client.get("/v1/parts", headers=svc.h()).json()["count"] == 0


def test_json_endpoints_refuse_other_media_and_broken_json(svc: Svc) -> None:
    h = svc.h("engineer")
    r = svc.client.post(
        "/v1/parts", content=b'{"name": "x"}', headers=h | {"Content-Type": "text/plain"}
    )
    assert r.status_code == 415 and r.json()["type"] == "urn:jawqc:problem:unsupported-media-type"
    r = svc.client.post(
        "/v1/parts", content=b'{"name": ', headers=h | {"Content-Type": "application/json"}
    )
    assert r.status_code == 400 and r.json()["type"] == "urn:jawqc:problem:malformed-json"
    assert svc.client.get("/v1/parts", headers=h).json()["count"] == 0
