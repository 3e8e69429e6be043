"""The typed inspection result: what core produces is what the contract publishes and serves.

``service.schemas.inspections.InspectionResult`` must name every key of
``core.scan.pipeline.InspectionResult.to_dict()`` (at every level), parse every stored result,
and serve it unchanged; a client generated from openapi.yaml gets typed objects, with only
the Problem (1) tree left open.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel

from core.mechanics.tolerance_class import ToleranceClass
from core.scan.pipeline import inspect_scan
from service.jobs.tasks import jsonable
from service.openapi import current_spec
from service.reports.to_text import inspection_text
from service.schemas.inspections import (
    CharacteristicResult,
    DatumResult,
    DispositionActionResult,
    DispositionResult,
    InspectionResult,
    SegmentResult,
)
from service.storage import repo
from service.storage.models import utcnow
from tests.service.conftest import Svc, install_class

ROOT = Path(__file__).resolve().parents[2]
SCANS = ROOT / "samples" / "scans"
CLASS = ToleranceClass.from_dict((SCANS / "seed-class.json").read_bytes())
#: a pass (every value measured) and a fail whose short tip leaves values unmeasured (nulls)
SAMPLES = ["seed-right-good.ply", "seed-left-bad-short.ascii.ply"]


@pytest.fixture(scope="module", params=SAMPLES)
def stored(request: pytest.FixtureRequest) -> dict[str, Any]:
    """A result as the job stores it (``jsonable(to_dict())``)."""
    name = str(request.param)
    side = "left" if "left" in name else "right"
    out: dict[str, Any] = jsonable(inspect_scan(SCANS / name, CLASS, side).to_dict())
    return out


def _keys(model: type[BaseModel]) -> set[str]:
    return set(model.model_fields)


def test_the_model_names_every_key_core_produces(stored: dict[str, Any]) -> None:
    # ``scanner`` is added by the service when the upload names a registered station
    optional = {"scanner"} | ({"disposition"} if stored["verdict"] != "fail" else set())
    assert set(stored) == _keys(InspectionResult) - optional
    if stored["verdict"] == "fail":
        assert set(stored["disposition"]) == _keys(DispositionResult)
        for action in stored["disposition"]["actions"]:
            assert set(action) == _keys(DispositionActionResult)
    for seg in stored["segments"]:
        assert set(seg) == _keys(SegmentResult)
    for char in stored["characteristics"]:
        assert set(char) == _keys(CharacteristicResult)
    only_best_fit = set() if stored["alignment"] == "best-fit" else {"best_fit"}
    assert set(stored["datum"]) == _keys(DatumResult) - only_best_fit


def test_a_stored_result_parses_and_is_served_unchanged(stored: dict[str, Any]) -> None:
    parsed = InspectionResult.model_validate(stored)
    assert parsed.model_dump(mode="json") == stored
    assert json.loads(parsed.model_dump_json()) == stored
    assert parsed.verdict == stored["verdict"]
    assert [c.decision for c in parsed.characteristics] == [
        c["decision"] for c in stored["characteristics"]
    ]


def test_a_result_without_its_optional_keys_is_served_as_stored(
    classed: tuple[Svc, str], stored: dict[str, Any]
) -> None:
    """Provenance and notes may be missing from a stored result: it still parses, and the
    answer leaves them out instead of inventing nulls."""
    svc, rev = classed
    old = {k: v for k, v in stored.items() if k not in ("class_revision", "datum", "notes")}
    ident = _store_completed(svc, rev, old)
    body = svc.client.get(f"/v1/inspections/{ident}", headers=svc.h("operator")).json()
    assert body["result"] == old
    listed = svc.client.get("/v1/inspections", headers=svc.h("operator")).json()
    assert [i["result"] for i in listed["data"]] == [old]


def test_the_api_result_renders_like_the_cli(svc: Svc, capsys: pytest.CaptureFixture[str]) -> None:
    """service.reports renders the API's result exactly as ``jawqc inspect --format text``."""
    from service.cli import main

    scan = SCANS / "seed-right-good.ply"
    rev = install_class(svc.runtime, CLASS)
    r = svc.client.post(
        "/v1/inspections",
        files={"scan": (scan.name, scan.read_bytes())},
        data={"class_revision": rev, "side": "right"},
        headers=svc.h("operator"),
    )
    assert r.status_code == 201, r.text
    capsys.readouterr()
    code = main(["inspect", str(scan), "--class", str(SCANS / "seed-class.json"),
                 "--side", "right", "--format", "text"])  # fmt: skip
    assert code == 0
    assert inspection_text(r.json()["result"]) == capsys.readouterr().out


def _open_objects(schema: Any, spec: dict[str, Any], path: str, seen: set[str]) -> list[str]:
    """Paths below ``schema`` that a generator can only turn into a dict."""
    if isinstance(schema, dict):
        if "$ref" in schema:
            name = schema["$ref"].rsplit("/", 1)[-1]
            if name in seen:
                return []
            return _open_objects(spec["components"]["schemas"][name], spec, path, seen | {name})
        found = []
        if schema.get("type") == "object" and "properties" not in schema:
            found.append(path)
        for key, sub in schema.get("properties", {}).items():
            found += _open_objects(sub, spec, f"{path}/{key}", seen)
        for key in ("items", "anyOf", "oneOf", "allOf"):
            subs = schema.get(key)
            for sub in subs if isinstance(subs, list) else [subs] if subs else []:
                found += _open_objects(sub, spec, path, seen)
        return found
    return []


def test_the_contract_types_the_result() -> None:
    spec = current_spec()
    schemas = spec["components"]["schemas"]
    result = schemas["InspectionPublic"]["properties"]["result"]
    assert {"$ref": "#/components/schemas/InspectionResult"} in result["anyOf"]
    assert _open_objects(result, spec, "result", set()) == [
        "result/admissibility",
        "result/disposition/actions/evidence",
    ]
    assert schemas["InspectionVerdict"]["enum"] == ["pass", "fail", "inconclusive"]
    assert schemas["Decision"]["enum"] == ["conform", "nonconform", "inconclusive"]
    assert set(schemas["CharacteristicKind"]["enum"]) == {
        "lambda", "vertex_position", "profile", "defect", "admissibility"
    }  # fmt: skip
    props = schemas["InspectionResult"]["properties"]
    assert props["alignment"]["enum"] == ["datum", "datum+simulator", "fixture", "best-fit"]
    assert "disposition" not in schemas["InspectionResult"]["required"]
    assert schemas["DispositionResult"]["properties"]["overall"]["enum"] == [
        "rework", "remachine_or_scrap", "concession"
    ]  # fmt: skip


def _store_completed(svc: Svc, rev: str, result: dict[str, Any]) -> str:
    """A completed inspection row holding ``result`` (as an older version may have stored it)."""
    ident = repo.new_id()
    with svc.runtime.db.transaction() as s:
        repo.add_scan(session=s, sha256="0" * 64, size=1, fmt="ply", n_points=1)
        row = repo.add_inspection(
            session=s, inspection_id=ident, class_revision=rev, side=result["side"],
            serial=None, station=None, operator=None, scan_sha256="0" * 64, filename=None,
            state="completed", idempotency_key=None, fingerprint="0" * 64, synchronous=True,
            api_key_id=None,
        )  # fmt: skip
        row.verdict, row.result, row.completed_at = result["verdict"], result, utcnow()
    return ident
