"""The ``alignment`` field of POST /v1/inspections (issue 12): datum (default), best-fit or
fixture forced, read in the request (synchronous) and by the job (queued) alike and kept with
the inspection; an unknown mode is a 422 naming the allowed ones; fixture without the
station's fixture frame is a rejected inspection naming what is missing."""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path
from typing import Any

from core.mechanics.tolerance_class import ToleranceClass
from service.inspections import _fingerprint
from service.schemas.inspections import InspectionMetadata
from tests.service.conftest import Svc, install_class, start

SCANS = Path(__file__).resolve().parents[2] / "samples" / "scans"
CLASS = SCANS / "seed-class.json"
GOOD = SCANS / "seed-right-good.ply"


def _install(svc: Svc) -> str:
    return install_class(svc.runtime, ToleranceClass.from_dict(CLASS.read_bytes()))


def _post(svc: Svc, rev: str, path: Path = GOOD, params: Any = None, **data: Any) -> Any:
    return svc.client.post(
        "/v1/inspections",
        files={"scan": (path.name, path.read_bytes())},
        data={"class_revision": rev, "side": "right", **data},
        params=params,
        headers=svc.h("operator"),
    )


def _finished(svc: Svc, r: Any) -> dict[str, Any]:
    body: dict[str, Any] = r.json()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and body["state"] in ("queued", "running"):
        time.sleep(0.2)
        body = svc.client.get(f"/v1/inspections/{body['id']}", headers=svc.h()).json()
    return body


def test_best_fit_is_used_in_the_request(svc: Svc) -> None:
    rev = _install(svc)
    r = _post(svc, rev, alignment="best-fit")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["state"] == "completed", body.get("problem")
    assert body["alignment"] == "best-fit"
    assert body["result"]["alignment"] == "best-fit"
    got = svc.client.get(f"/v1/inspections/{body['id']}", headers=svc.h()).json()
    assert got["alignment"] == "best-fit"


def test_best_fit_as_a_query_parameter_is_used_by_the_job(settings_factory: Any) -> None:
    for svc in start(settings_factory(sync_max_points=1000)):
        rev = _install(svc)
        r = _post(svc, rev, params={"alignment": "best-fit"})
        assert r.status_code == 202, r.text
        body = _finished(svc, r)
        assert body["state"] == "completed", body.get("problem")
        assert body["alignment"] == "best-fit"
        assert body["result"]["alignment"] == "best-fit"


def test_default_is_datum(svc: Svc) -> None:
    rev = _install(svc)
    r = _post(svc, rev)
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["alignment"] == "datum"
    assert body["result"]["alignment"] == "datum"


def test_unknown_alignment_is_422_naming_the_modes(svc: Svc) -> None:
    rev = _install(svc)
    for r in (_post(svc, rev, alignment="icp"), _post(svc, rev, params={"alignment": "icp"})):
        assert r.status_code == 422, r.text
        assert r.headers["content-type"].startswith("application/problem+json")
        text = r.text
        assert "alignment" in text
        assert all(m in text for m in ("datum", "best-fit", "fixture")), text


def test_fixture_without_a_station_fixture_is_422_naming_alignment(svc: Svc) -> None:
    rev = _install(svc)
    made = svc.client.post("/v1/stations", json={"name": "QC-1"}, headers=svc.h("engineer"))
    assert made.status_code == 201, made.text
    for station in ({}, {"station": "QC-1"}, {"station": "unregistered"}):
        r = _post(svc, rev, alignment="fixture", **station)
        assert r.status_code == 422, r.text
        body = r.json()
        assert body["type"] == "urn:jawqc:problem:validation"
        assert body["errors"][0]["field"] == "alignment"
        assert "fixture frame" in body["errors"][0]["message"]
    listed = svc.client.get("/v1/inspections", headers=svc.h()).json()
    assert listed["count"] == 0  # nothing was stored


def test_fixture_with_the_station_fixture_is_used(svc: Svc) -> None:
    """The sample's true pose (its truth file) as the station's calibrated fixture frame."""
    rev = _install(svc)
    pose = json.loads(GOOD.with_suffix(".truth.json").read_text())["pose"]
    m = [[*row, t] for row, t in zip(pose["R"], pose["t"], strict=True)] + [[0.0, 0.0, 0.0, 1.0]]
    fixture = {"scan_from_jaw": m, "u_translation_mm": 0.005, "u_rotation_deg": 0.002}
    made = svc.client.post(
        "/v1/stations", json={"name": "QC-1", "fixture": fixture}, headers=svc.h("engineer")
    )
    assert made.status_code == 201, made.text
    r = _post(svc, rev, alignment="fixture", station="QC-1")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["alignment"] == "fixture"
    assert body["state"] == "completed", body.get("problem")
    assert body["result"]["alignment"] == "fixture"


def test_fingerprint_changes_only_when_alignment_is_given() -> None:
    base = {"class_revision": "r1", "side": "right"}
    plain = _fingerprint("ab" * 32, InspectionMetadata(**base), "ply")
    # the print of an upload without alignment is the one it had before the field existed
    before = {**InspectionMetadata(**base).model_dump(exclude={"lot", "scan_index", "alignment"})}
    before |= {"format": "ply", "sha256": "ab" * 32}
    assert plain == hashlib.sha256(json.dumps(before, sort_keys=True).encode()).hexdigest()
    forced = _fingerprint("ab" * 32, InspectionMetadata(**base, alignment="best-fit"), "ply")
    datum = _fingerprint("ab" * 32, InspectionMetadata(**base, alignment="datum"), "ply")
    assert len({plain, forced, datum}) == 3


def test_idempotent_replay_with_another_alignment_is_a_mismatch(svc: Svc) -> None:
    rev = _install(svc)
    key = {**svc.h("operator"), "Idempotency-Key": "align-1"}

    def post(**data: Any) -> Any:
        return svc.client.post(
            "/v1/inspections",
            files={"scan": (GOOD.name, GOOD.read_bytes())},
            data={"class_revision": rev, "side": "right", **data},
            headers=key,
        )

    assert post(alignment="best-fit").status_code == 201
    again = post(alignment="best-fit")
    assert again.status_code in (200, 201) and again.headers.get("Idempotency-Replayed")
    other = post()
    assert other.status_code == 422, other.text
    assert "idempotency-key-mismatch" in other.json()["type"]


def test_a_fixture_removed_before_the_job_rejects_the_inspection(settings_factory: Any) -> None:
    """The station's fixture is cleared between the upload and its job: the job ends
    'rejected' with the 422 naming alignment, not an internal error."""
    from service.jobs import queue
    from service.jobs.tasks import run_inspection

    pose = json.loads(GOOD.with_suffix(".truth.json").read_text())["pose"]
    m = [[*row, t] for row, t in zip(pose["R"], pose["t"], strict=True)] + [[0.0, 0.0, 0.0, 1.0]]
    fixture = {"scan_from_jaw": m, "u_translation_mm": 0.005, "u_rotation_deg": 0.002}
    for svc in start(settings_factory(sync_max_points=1000, job_workers=0)):
        rev = _install(svc)
        made = svc.client.post(
            "/v1/stations", json={"name": "QC-1", "fixture": fixture}, headers=svc.h("engineer")
        )
        assert made.status_code == 201, made.text
        r = _post(svc, rev, alignment="fixture", station="QC-1")
        assert r.status_code == 202, r.text
        cleared = svc.client.patch(
            f"/v1/stations/{made.json()['id']}", json={"fixture": None}, headers=svc.h("engineer")
        )
        assert cleared.status_code == 200, cleared.text
        claim = queue.claim_next(db=svc.runtime.db, lease_seconds=60, max_attempts=3)
        assert claim is not None
        run_inspection(db=svc.runtime.db, blobs=svc.runtime.blobs, claim=claim)
        body = svc.client.get(f"/v1/inspections/{r.json()['id']}", headers=svc.h()).json()
        assert body["state"] == "rejected" and body["alignment"] == "fixture"
        assert body["problem"]["status"] == 422
        assert body["problem"]["errors"][0]["field"] == "alignment"
