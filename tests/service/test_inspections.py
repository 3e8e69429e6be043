"""Inspections through the real app: sync/async, idempotency, download, overlay, rejection."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from sqlalchemy import func, select

from service.storage.models import InspectionRow, JobRow
from tests.service.conftest import Svc, start

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

Classed = tuple[Svc, str]


def upload(svc: Svc, rev: str, data: bytes, *, role: str = "operator", key: str | None = None,
           name: str = "jaw.ply", **fields: str) -> Any:  # fmt: skip
    headers = svc.h(role) | ({"Idempotency-Key": key} if key else {})
    form = {"class_revision": rev, "side": "right"} | fields
    return svc.client.post(
        "/v1/inspections", files={"scan": (name, data)}, data=form, headers=headers
    )


def count(svc: Svc, model: Any) -> int:
    with svc.runtime.db.session() as s:
        return int(s.scalar(select(func.count()).select_from(model)) or 0)


def test_sync_upload_gives_verdict_and_keeps_scan(classed: Classed, seed_scan: bytes) -> None:
    svc, rev = classed
    r = upload(svc, rev, seed_scan, serial="SN-1", station="QC-2", operator="ana")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["state"] == "completed" and body["verdict"] in ("pass", "fail", "inconclusive")
    assert body["result"]["verdict"] == body["verdict"] and body["synchronous"] is True
    assert (body["serial"], body["station"], body["operator"]) == ("SN-1", "QC-2", "ana")
    assert r.headers["Location"] == f"/v1/inspections/{body['id']}"
    got = svc.client.get(r.headers["Location"], headers=svc.h())
    assert got.json()["verdict"] == body["verdict"]
    scan = svc.client.get(body["links"]["scan"], headers=svc.h())
    assert scan.status_code == 200 and scan.content == seed_scan
    job = svc.client.get(body["links"]["job"], headers=svc.h()).json()
    assert job["state"] == "succeeded" and job["progress"] == 1.0
    overlay = svc.client.get(body["links"]["overlay"], headers=svc.h())
    assert overlay.status_code == 200 and overlay.headers["content-type"] == "image/svg+xml"
    assert b"<svg" in overlay.content[:2000]
    metrics = svc.client.get("/metrics").text
    assert f'jawqc_inspections_total{{verdict="{body["verdict"]}"}} 1.0' in metrics
    assert "jawqc_fit_duration_seconds_count 1.0" in metrics


def test_raw_body_with_query_metadata(classed: Classed, seed_scan: bytes) -> None:
    svc, rev = classed
    r = svc.client.post(
        "/v1/inspections",
        params={"class_revision": rev, "side": "right", "format": "ply", "serial": "SN-raw"},
        content=seed_scan,
        headers=svc.h("operator") | {"Content-Type": "application/octet-stream"},
    )
    assert r.status_code == 201, r.text
    assert r.json()["serial"] == "SN-raw" and r.json()["scan"]["format"] == "ply"


def test_idempotency_key_never_duplicates(classed: Classed, seed_scan: bytes) -> None:
    svc, rev = classed
    first = upload(svc, rev, seed_scan, key="mes-42", serial="SN-9")
    again = upload(svc, rev, seed_scan, key="mes-42", serial="SN-9")
    assert first.status_code == again.status_code == 201
    assert (
        again.json()["id"] == first.json()["id"] and again.headers["Idempotency-Replayed"] == "true"
    )
    other = upload(svc, rev, seed_scan, key="mes-42", serial="SN-10")
    assert other.status_code == 422
    assert other.json()["type"] == "urn:jawqc:problem:idempotency-key-mismatch"
    assert count(svc, InspectionRow) == 1 and count(svc, JobRow) == 1
    assert len(svc.runtime.blobs.files()) == 1


def test_large_scan_is_a_job_with_progress(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    from tests.service.conftest import install_class

    for svc in start(settings_factory(sync_max_points=1000, job_executor="process")):
        rev = install_class(svc.runtime, seed_tclass)
        r = upload(svc, rev, seed_scan)
        assert r.status_code == 202, r.text
        assert r.headers["Location"].startswith("/v1/jobs/")
        assert r.json()["state"] in ("queued", "running") and r.json()["synchronous"] is False
        deadline = time.monotonic() + 60
        job: dict[str, Any] = {}
        while time.monotonic() < deadline:
            job = svc.client.get(r.headers["Location"], headers=svc.h()).json()
            if job["state"] in ("succeeded", "failed"):
                break
            time.sleep(0.1)
        assert job["state"] == "succeeded" and job["progress"] == 1.0
        insp = svc.client.get(job["links"]["inspection"], headers=svc.h()).json()
        assert insp["state"] == "completed" and insp["verdict"] in ("pass", "fail", "inconclusive")
        replay = upload(svc, rev, seed_scan)  # no key: a second, independent inspection
        assert replay.status_code == 202 and replay.json()["id"] != insp["id"]


def test_unfinished_job_resumes_after_restart(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    from tests.service.conftest import install_class

    settings = settings_factory(sync_max_points=1000, job_workers=0)
    for svc in start(settings):  # a server that accepts but never gets to run the job
        rev = install_class(svc.runtime, seed_tclass)
        r = upload(svc, rev, seed_scan, key="k-restart")
        assert r.status_code == 202
        job_url = r.headers["Location"]
    restarted = settings.model_copy(update={"job_workers": 1, "bootstrap_admin": False})
    for svc in start(restarted):
        svc.keys["admin"] = svc.keys["engineer"]
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            job = svc.client.get(job_url, headers=svc.h("operator")).json()
            if job["state"] == "succeeded":
                break
            time.sleep(0.1)
        assert job["state"] == "succeeded"
        assert count(svc, InspectionRow) == 1


def test_accepted_scan_that_fails_is_rejected_and_kept(
    classed: Classed, seed_tclass: ToleranceClass, tmp_path: Any
) -> None:
    from tests.service.conftest import synth_scan_bytes

    svc, rev = classed
    metres = synth_scan_bytes(seed_tclass, scale=0.001, tmp=tmp_path)  # readable, but in metres
    r = upload(svc, rev, metres)
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["state"] == "rejected" and body["verdict"] is None
    assert body["problem"]["type"] == "urn:jawqc:problem:scan-units"
    assert svc.runtime.blobs.exists(body["scan"]["sha256"])
    assert svc.client.get(body["links"]["overlay"], headers=svc.h()).status_code == 409
    listed = svc.client.get("/v1/inspections", params={"state": "rejected"}, headers=svc.h()).json()
    assert [i["id"] for i in listed["data"]] == [body["id"]]


def test_sync_inspection_of_a_dead_process_is_finished_by_the_pool(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    """A request that died mid-fit leaves a running job with a lease; once the lease expires
    a job worker (here: of a restarted server) completes the inspection from the stored scan."""
    from service.jobs import queue
    from service.storage import repo
    from service.storage.models import utcnow
    from tests.service.conftest import install_class

    settings = settings_factory(job_workers=0)
    for svc in start(settings):
        rt = svc.runtime
        rev = install_class(rt, seed_tclass)
        temp = rt.blobs.write_temp(seed_scan)
        rt.blobs.commit(temp)
        now = utcnow()
        with rt.db.transaction() as s:  # exactly what the sync path writes before fitting
            repo.add_scan(session=s, sha256=temp.sha256, size=temp.size, fmt="ply", n_points=20_000)
            s.add(
                InspectionRow(
                    id="dead-request", class_revision=rev, side="right", serial="SN-crash",
                    station=None, operator=None, scan_sha256=temp.sha256, filename="a.ply",
                    state="running", fingerprint="x", synchronous=True, created_at=now, updated_at=now,
                )
            )  # fmt: skip
            s.flush()
            queue.create_job(
                session=s, kind="inspection", inspection_id="dead-request",
                running_token="token-of-the-dead", lease_seconds=-1.0,
            )  # fmt: skip
    for svc in start(settings.model_copy(update={"job_workers": 1, "bootstrap_admin": False})):
        deadline = time.monotonic() + 60
        body: dict[str, Any] = {}
        while time.monotonic() < deadline:
            body = svc.client.get("/v1/inspections/dead-request", headers=svc.h("operator")).json()
            if body["state"] in ("completed", "rejected"):
                break
            time.sleep(0.1)
        assert body["state"] == "completed" and body["verdict"] in ("pass", "fail", "inconclusive")
        job = svc.client.get(body["links"]["job"], headers=svc.h("operator")).json()
        assert job["state"] == "succeeded" and job["attempts"] == 2
