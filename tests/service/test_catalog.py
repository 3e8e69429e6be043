"""Parts, designs, tolerance classes and admissibility checks through the app; the seed."""

from __future__ import annotations

import json
from typing import Any

from tests.service.conftest import SEED, Svc, start


def _part(svc: Svc, name: str = "P-100") -> str:
    r = svc.client.post("/v1/parts", json={"name": name}, headers=svc.h("engineer"))
    assert r.status_code == 201
    return str(r.json()["id"])


def test_design_is_validated_by_core_and_stored_once(svc: Svc) -> None:
    c, h = svc.client, svc.h("engineer")
    part = _part(svc)
    doc = json.loads(SEED.read_text())
    r = c.post("/v1/designs", json={"part_id": part, "name": "J1", "design": doc}, headers=h)
    assert r.status_code == 201, r.text
    d = r.json()
    assert d["admissible"] is True and d["failures"] == [] and d["part_id"] == part
    again = c.post(
        "/v1/designs", json={"part_id": part, "name": "J1 again", "design": doc}, headers=h
    )
    assert again.status_code == 200 and again.json()["id"] == d["id"]
    bad = json.loads(SEED.read_text())
    bad["part"]["colour"] = "red"
    r = c.post("/v1/designs", json={"part_id": part, "name": "bad", "design": bad}, headers=h)
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:design-invalid"
    assert r.json()["pointer"].startswith("/part")
    r = c.post("/v1/designs", json={"part_id": "nope", "name": "x", "design": doc}, headers=h)
    assert r.status_code == 404
    listed = c.get("/v1/designs", params={"part_id": part}, headers=svc.h("operator")).json()
    assert listed["count"] == 1


def test_class_is_computed_once_with_pictures(svc: Svc) -> None:
    c, h = svc.client, svc.h("engineer")
    part = _part(svc)
    design = c.post("/v1/designs", json={"part_id": part, "name": "J", "design": json.loads(SEED.read_text())},
                    headers=h).json()  # fmt: skip
    r = c.post("/v1/tolerance-classes", json={"design_id": design["id"]}, headers=h)
    assert r.status_code == 201, r.text
    tc = r.json()
    assert len(tc["revision"]) == 64 and tc["lambda_max"] > 0
    assert tc["document"]["format"] == "jawqc.tolerance-class/1"
    again = c.post("/v1/tolerance-classes", json={"design_id": design["id"]}, headers=h)
    assert again.status_code == 200 and again.json()["revision"] == tc["revision"]
    other = c.post(
        "/v1/tolerance-classes", json={"design_id": design["id"], "t_vertex": 0.2}, headers=h
    )
    assert other.status_code == 201 and other.json()["revision"] != tc["revision"]
    for link in ("toppling_graph", "figure"):
        svg = c.get(tc["links"][link], headers=svc.h("operator"))
        assert svg.status_code == 200 and svg.headers["content-type"] == "image/svg+xml"
        assert svg.content.lstrip().startswith(b"<?xml") or b"<svg" in svg.content[:500]
    r = c.post("/v1/tolerance-classes", json={"design_id": design["id"], "t_vertex": -1}, headers=h)
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "t_vertex"
    listed = c.get(
        "/v1/tolerance-classes", params={"part_id": part}, headers=svc.h("operator")
    ).json()
    assert listed["count"] == 2


def test_admissibility_check_is_stateless(svc: Svc) -> None:
    c, h = svc.client, svc.h("operator")
    doc = json.loads(SEED.read_text())
    r = c.post("/v1/admissibility-checks", json={"design": doc}, headers=h)
    assert r.status_code == 200 and r.json()["admissible"] is True
    assert "toppling" in r.json() and "form_closure" in r.json()
    doc["part"]["theta_f_deg"] = 80.0  # a jaw that cannot reach this grasp is a completed check
    r = c.post("/v1/admissibility-checks", json={"design": doc}, headers=h)
    assert r.status_code == 200 and isinstance(r.json()["admissible"], bool)
    r = c.post("/v1/admissibility-checks", json={}, headers=h)
    assert r.status_code == 422
    r = c.post("/v1/admissibility-checks", json={"design": {"part": {}}}, headers=h)
    assert r.status_code == 422 and r.json()["type"] == "urn:jawqc:problem:design-invalid"
    assert c.get("/v1/parts", headers=h).json()["count"] == 0


def test_seed_is_loaded_once_and_bootstrap_key_printed_once(settings_factory: Any) -> None:
    settings = settings_factory(seed=True)
    first_key = None
    for svc in start(settings):
        first_key = svc.runtime.bootstrap_key
        assert first_key is not None
        classes = svc.client.get("/v1/tolerance-classes", headers=svc.h()).json()
        assert classes["count"] == 1
        revision = classes["data"][0]["revision"]
    for svc in start(settings):  # restart on the same database
        assert svc.runtime.bootstrap_key is None
        h = {"X-API-Key": first_key or ""}
        assert (
            svc.client.get("/v1/tolerance-classes", headers=h).json()["data"][0]["revision"]
            == revision
        )
        assert svc.client.get("/v1/parts", headers=h).json()["count"] == 1
        assert svc.client.get("/v1/designs", headers=h).json()["count"] == 1
