"""Stations (issue 12) and station-bound keys (issue 14) through the real app."""

from __future__ import annotations

import math
from typing import Any

import pytest

from tests.service.conftest import Svc
from tests.service.test_inspections import upload

Classed = tuple[Svc, str]

IDENTITY = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]


def _rot_z(deg: float, t: tuple[float, float, float]) -> list[list[float]]:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [[c, -s, 0.0, t[0]], [s, c, 0.0, t[1]], [0.0, 0.0, 1.0, t[2]], [0.0, 0.0, 0.0, 1.0]]


def station(svc: Svc, role: str = "engineer", **body: Any) -> Any:
    return svc.client.post("/v1/stations", json={"name": "QC-1"} | body, headers=svc.h(role))


def test_engineer_registers_operator_reads_names_are_unique(svc: Svc) -> None:
    fixture = {"scan_from_jaw": _rot_z(30.0, (120.0, -4.5, 310.0)), "u_translation_mm": 0.05,
               "u_rotation_deg": 0.02}  # fmt: skip
    r = station(svc, description="bay 3, blue light", sigma=0.01, registration_error=0.004,
                fixture=fixture)  # fmt: skip
    assert r.status_code == 201, r.text
    body = r.json()
    assert r.headers["Location"] == f"/v1/stations/{body['id']}" == body["links"]["self"]
    assert (body["sigma"], body["registration_error"]) == (0.01, 0.004)
    assert body["fixture"]["scan_from_jaw"] == fixture["scan_from_jaw"]
    assert station(svc, role="operator", name="QC-9").status_code == 403
    assert station(svc).status_code == 409  # the name is taken
    listed = svc.client.get("/v1/stations", headers=svc.h("operator")).json()
    assert [s["name"] for s in listed["data"]] == ["QC-1"] and listed["count"] == 1
    got = svc.client.get(body["links"]["self"], headers=svc.h("operator"))
    assert got.json()["description"] == "bay 3, blue light"


def test_patch_changes_only_the_fields_given_and_null_clears(svc: Svc) -> None:
    sid = station(svc, sigma=0.01, registration_error=0.004).json()["id"]
    url = f"/v1/stations/{sid}"
    r = svc.client.patch(url, json={"sigma": 0.03}, headers=svc.h("engineer"))
    assert r.status_code == 200, r.text
    assert (r.json()["sigma"], r.json()["registration_error"]) == (0.03, 0.004)
    r = svc.client.patch(url, json={"registration_error": None}, headers=svc.h("engineer"))
    assert (r.json()["sigma"], r.json()["registration_error"]) == (0.03, None)
    assert svc.client.patch(url, json={"sigma": 0.5}, headers=svc.h("operator")).status_code == 403
    assert svc.client.patch(url, json={"name": None}, headers=svc.h("engineer")).status_code == 422
    other = station(svc, name="QC-2").json()["id"]
    taken = svc.client.patch(
        f"/v1/stations/{other}", json={"name": "QC-1"}, headers=svc.h("engineer")
    )
    assert taken.status_code == 409
    missing = svc.client.patch("/v1/stations/nope", json={"sigma": 0.1}, headers=svc.h("engineer"))
    assert missing.status_code == 404


@pytest.mark.parametrize(
    ("matrix", "says"),
    [
        ([[2.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "orthonormal"),  # scaled
        ([[1.0, 0.3, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "orthonormal"),  # shear
        ([[-1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "reflection"),
        ([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.1, 1]], "0 0 0 1"),
        ([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]], "4x4"),
    ],
)
def test_a_fixture_that_is_not_a_rigid_transform_is_refused(
    svc: Svc, matrix: list[list[float]], says: str
) -> None:
    fixture = {"scan_from_jaw": matrix, "u_translation_mm": 0.05, "u_rotation_deg": 0.02}
    r = station(svc, fixture=fixture)
    assert r.status_code == 422, r.text
    assert says in r.text
    assert svc.client.get("/v1/stations", headers=svc.h()).json()["count"] == 0


def _u_by_name(body: dict[str, Any]) -> dict[str, float]:
    return {c["name"]: c["U"] for c in body["result"]["characteristics"] if c["kind"] == "lambda"}


def test_a_registered_station_s_sigma_enters_the_inspection_and_the_result(
    classed: Classed, seed_scan: bytes
) -> None:
    svc, rev = classed
    free = upload(svc, rev, seed_scan, station="QC-1", serial="A")  # nobody registered QC-1 yet
    assert free.status_code == 201, free.text
    assert free.json()["station"] == "QC-1" and "scanner" not in free.json()["result"]
    assert station(svc, sigma=0.2, registration_error=0.1).status_code == 201
    noisy = upload(svc, rev, seed_scan, station="QC-1", serial="B")
    assert noisy.status_code == 201, noisy.text
    scanner = noisy.json()["result"]["scanner"]
    assert scanner["station"] == "QC-1" and (scanner["sigma"], scanner["registration_error"]) == (
        0.2,
        0.1,
    )
    assert scanner["sigma_used"] == pytest.approx(0.2)  # the registration error: its own term
    reg = [b for c in noisy.json()["result"]["characteristics"] for b in c["budget"]
           if b["component"] == "registration"]  # fmt: skip
    assert reg and all(b["u"] >= 0.1 * math.sqrt(2) - 1e-9 for b in reg)
    before, after = _u_by_name(free.json()), _u_by_name(noisy.json())
    assert before and before.keys() == after.keys()
    assert all(after[k] > before[k] for k in before), (before, after)


def test_a_station_bound_key_attributes_its_uploads_and_refuses_another_station(
    classed: Classed, seed_scan: bytes
) -> None:
    svc, rev = classed
    assert station(svc).status_code == 201
    unknown = svc.client.post("/v1/api-keys", json={"name": "x", "role": "operator",
                              "station": "QC-7"}, headers=svc.h())  # fmt: skip
    assert unknown.status_code == 422 and "QC-7" in unknown.text
    r = svc.client.post("/v1/api-keys", json={"name": "bay 1", "role": "operator",
                        "station": "QC-1"}, headers=svc.h())  # fmt: skip
    assert r.status_code == 201, r.text
    assert r.json()["station"] == "QC-1"
    listed = svc.client.get("/v1/api-keys", headers=svc.h()).json()["data"]
    assert {k["name"]: k["station"] for k in listed}["bay 1"] == "QC-1"
    svc.keys["bay"] = r.json()["key"]

    unnamed = upload(svc, rev, seed_scan, role="bay", serial="S-1")
    assert unnamed.status_code == 201, unnamed.text
    assert unnamed.json()["station"] == "QC-1"
    same = upload(svc, rev, seed_scan, role="bay", serial="S-2", station="QC-1")
    assert same.status_code == 201 and same.json()["station"] == "QC-1"
    other = upload(svc, rev, seed_scan, role="bay", serial="S-3", station="QC-2")
    assert other.status_code == 422
    assert other.json()["errors"][0]["field"] == "station" and "QC-2" in other.text
    free = upload(svc, rev, seed_scan, serial="S-4", station="QC-2")  # an unbound key names any
    assert free.status_code == 201 and free.json()["station"] == "QC-2"

    hist = svc.client.get("/v1/inspections", params={"station": "QC-1"}, headers=svc.h("operator"))
    assert sorted(i["serial"] for i in hist.json()["data"]) == ["S-1", "S-2"]


def test_a_station_s_fixture_frame_aligns_a_scan_its_datums_cannot(
    classed: Classed, seed_tclass: Any, tmp_path: Any
) -> None:
    """A single front view sees neither D1 nor D2: refused without the station's fixture
    frame (rejected, the problem naming what to rescan), aligned by it once the station has one (issue 12)."""
    import numpy as np

    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.scanner import SceneOptions, scan_scene
    from core.scan.synth import synth_jaw

    svc, rev = classed
    jaw = synth_jaw(nominal_from_class(seed_tclass, "right"), seed_tclass.lambda_max / 2)
    sc = scan_scene(jaw, SceneOptions(setup="end", views=("front",), pixels=200), rng=5)
    path = write_scan(np.array(sc.points), tmp_path / "front.ply")
    data = path.read_bytes()
    assert station(svc).status_code == 201
    refused = upload(svc, rev, data, station="QC-1", serial="F1")
    assert refused.status_code == 201, refused.text  # kept, and rejected with the reason
    problem = refused.json()["problem"]
    assert refused.json()["state"] == "rejected" and problem["status"] == 422
    assert "Rescan with the plate back face D1" in problem["detail"]
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = np.asarray(sc.truth["pose"]["R"]), np.asarray(sc.truth["pose"]["t"])
    ident = svc.client.get("/v1/stations", headers=svc.h("operator")).json()["data"][0]["id"]
    fixture = {"scan_from_jaw": m.tolist(), "u_translation_mm": 0.004, "u_rotation_deg": 0.001}
    r = svc.client.patch(
        f"/v1/stations/{ident}", json={"fixture": fixture}, headers=svc.h("engineer")
    )
    assert r.status_code == 200, r.text
    ok = upload(svc, rev, data, station="QC-1", serial="F2")
    assert ok.status_code == 201, ok.text
    res = ok.json()["result"]
    assert res["alignment"] == "fixture" and res["datum"]["u_x"] == pytest.approx(0.004)
    assert {c["name"]: c["decision"] for c in res["characteristics"]}["profile:R1"] == "conform"
