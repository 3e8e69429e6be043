"""POST /v1/design-syntheses (issue 15) on SQLite and PostgreSQL: sync 201, job 202, store,
problem+json refusals, and a queued synthesis resumed by a restarted server."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from tests.service.conftest import Svc, start

PART = Path(__file__).resolve().parents[2] / "samples" / "seed" / "part.json"
CANONICAL_MM = 208.017  # total contact length of the canonical seed J_max (DESIGN.md §3)


def _part_doc() -> dict[str, Any]:
    return json.loads(PART.read_text())


def _catalog_part(svc: Svc, name: str = "P-synth") -> str:
    r = svc.client.post("/v1/parts", json={"name": name}, headers=svc.h("engineer"))
    assert r.status_code == 201, r.text
    return str(r.json()["id"])


def _poll(svc: Svc, url: str, timeout: float = 240.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while True:
        r = svc.client.get(url, headers=svc.h("engineer"))
        assert r.status_code == 200, r.text
        body: dict[str, Any] = r.json()
        if body["state"] in ("completed", "failed") or time.monotonic() > deadline:
            return body
        time.sleep(0.2)


def test_sync_synthesis_stores_an_admissible_design_and_its_class(svc: Svc) -> None:
    c, h = svc.client, svc.h("engineer")
    part_id = _catalog_part(svc)
    r = c.post(
        "/v1/design-syntheses",
        json={"part_id": part_id, "part": _part_doc(), "store": True, "name": "J_max synth"},
        headers=h,
    )
    assert r.status_code == 201, r.text
    body = r.json()
    assert r.headers["location"] == body["links"]["self"]
    assert body["state"] == "completed" and body["found"] is True
    assert body["contact_length_mm"] >= CANONICAL_MM
    design = parse_design(json.dumps(body["design"]))
    assert check_admissible(design).admissible
    tc = body["tolerance_class"]
    assert tc["lambda_max"] > 0 and len(tc["revision"]) == 64
    # stored as a design of the part; its class is the summary's
    stored = c.get(body["links"]["design"], headers=svc.h("operator"))
    assert stored.status_code == 200 and stored.json()["admissible"] is True
    assert stored.json()["part_id"] == part_id and stored.json()["name"] == "J_max synth"
    cls = c.post("/v1/tolerance-classes", json={"design_id": body["design_id"]}, headers=h)
    assert cls.status_code == 201, cls.text
    assert cls.json()["revision"] == tc["revision"]
    again = c.get(body["links"]["self"], headers=h)
    assert again.status_code == 200 and again.json()["design_id"] == body["design_id"]
    # without store nothing is added to the catalogue
    r2 = c.post("/v1/design-syntheses", json={"part_id": part_id, "part": _part_doc()}, headers=h)
    assert r2.status_code == 201 and r2.json()["design_id"] is None
    listed = c.get("/v1/designs", params={"part_id": part_id}, headers=h).json()
    assert listed["count"] == 1


def test_refusals_are_problem_documents(svc: Svc) -> None:
    c, h = svc.client, svc.h("engineer")
    part_id = _catalog_part(svc)
    bad = _part_doc()
    bad["part"]["com"] = [70.0, 10.0]  # outside the part: no jaw can be designed
    r = c.post("/v1/design-syntheses", json={"part_id": part_id, "part": bad}, headers=h)
    assert r.status_code == 422
    assert r.headers["content-type"].startswith("application/problem+json")
    p = r.json()
    assert p["type"] == "urn:jawqc:problem:no-admissible-jaw"
    assert p["requirement"] == "VALID_PART" and "INPUT_COM" in p["validation"]
    with_jaws = json.loads((PART.parent / "design.json").read_text())
    r = c.post("/v1/design-syntheses", json={"part_id": part_id, "part": with_jaws}, headers=h)
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:design-invalid"
    assert r.json()["pointer"] == "/jaws"
    r = c.post("/v1/design-syntheses", json={"part_id": "nope", "part": _part_doc()}, headers=h)
    assert r.status_code == 404 and r.json()["type"] == "urn:jawqc:problem:not-found"
    r = c.post(
        "/v1/design-syntheses", json={"part_id": part_id, "part": _part_doc(), "x": 1}, headers=h
    )
    assert r.status_code == 422
    r = c.post(
        "/v1/design-syntheses",
        json={"part_id": part_id, "part": _part_doc()},
        headers=svc.h("operator"),
    )
    assert r.status_code == 403
    assert c.get("/v1/design-syntheses/nope", headers=h).status_code == 404
    assert c.get("/v1/designs", params={"part_id": part_id}, headers=h).json()["count"] == 0


def test_large_part_runs_as_a_job_and_resumes_after_a_restart(settings_factory: Any) -> None:
    # every part is "large" here; no job worker first: the synthesis stays queued
    settings = settings_factory(synthesis_sync_max_vertices=0, job_workers=0)
    for svc in start(settings):
        part_id = _catalog_part(svc)
        r = svc.client.post(
            "/v1/design-syntheses",
            json={"part_id": part_id, "part": _part_doc(), "store": True},
            headers=svc.h("engineer"),
        )
        assert r.status_code == 202, r.text
        body = r.json()
        assert body["state"] == "queued" and body["found"] is None
        assert r.headers["location"] == f"/v1/jobs/{body['job_id']}"
        assert r.headers["content-location"] == body["links"]["self"]
        job = svc.client.get(r.headers["location"], headers=svc.h("operator")).json()
        assert job["kind"] == "design-synthesis" and job["state"] == "queued"
        url = body["links"]["self"]
    restarted = settings.model_copy(update={"job_workers": 1, "bootstrap_admin": False})
    for svc in start(restarted):
        done = _poll(svc, url)
        assert done["state"] == "completed", done
        assert done["found"] is True and done["contact_length_mm"] >= CANONICAL_MM
        assert done["design_id"] is not None
        job = svc.client.get(done["links"]["job"], headers=svc.h("operator")).json()
        assert job["state"] == "succeeded"
        d = svc.client.get(done["links"]["design"], headers=svc.h("operator")).json()
        assert d["admissible"] is True


def test_job_without_admissible_jaw_ends_failed_with_the_problem(settings_factory: Any) -> None:
    for svc in start(settings_factory(synthesis_sync_max_vertices=0)):
        bad = _part_doc()
        bad["part"]["com"] = [70.0, 10.0]
        r = svc.client.post(
            "/v1/design-syntheses",
            json={"part_id": _catalog_part(svc), "part": bad, "store": True},
            headers=svc.h("engineer"),
        )
        assert r.status_code == 202, r.text
        done = _poll(svc, r.json()["links"]["self"])
        assert done["state"] == "failed" and done["found"] is False
        assert done["problem"]["type"] == "urn:jawqc:problem:no-admissible-jaw"
        assert done["problem"]["requirement"] == "VALID_PART"
        assert done["design_id"] is None


def test_job_runs_in_the_spawned_fit_process(settings_factory: Any, backend: str) -> None:
    # the default executor: the job crosses into a spawned process (run_in_child), which hands
    # a design-synthesis job to its runner exactly like the thread executor
    if backend != "sqlite":
        pytest.skip("the process executor is backend-independent: run once, on SQLite")
    for svc in start(settings_factory(synthesis_sync_max_vertices=0, job_executor="process")):
        r = svc.client.post(
            "/v1/design-syntheses",
            json={"part_id": _catalog_part(svc), "part": _part_doc()},
            headers=svc.h("engineer"),
        )
        assert r.status_code == 202, r.text
        done = _poll(svc, r.json()["links"]["self"], timeout=400.0)
        assert done["state"] == "completed" and done["found"] is True, done
        assert done["contact_length_mm"] >= CANONICAL_MM
        metrics = svc.client.get("/metrics").text
        assert "jawqc_" in metrics
        assert 'verdict="rejected"' not in metrics  # a synthesis is not counted as an inspection
