"""openapi.yaml at the repository root is the published contract: it must equal app.openapi()."""

from __future__ import annotations

import pytest
import yaml

from service.openapi import OPENAPI_PATH, current_spec, render
from tests.service.conftest import Svc


def test_openapi_yaml_is_what_the_app_serves(svc: Svc) -> None:
    served = svc.client.get("/openapi.json").json()
    published = yaml.safe_load(OPENAPI_PATH.read_text(encoding="utf-8"))
    assert published == served, "openapi.yaml is stale: run `python -m service.openapi`"
    assert OPENAPI_PATH.read_text(encoding="utf-8") == render(current_spec())


def test_operation_ids_are_stable_and_unique() -> None:
    spec = current_spec()
    ids = [op["operationId"] for item in spec["paths"].values() for op in item.values()]
    assert len(ids) == len(set(ids))
    assert (
        "inspections-create_inspection" in ids and "tolerance-classes-create_tolerance_class" in ids
    )


def test_errors_are_documented_as_problem_json() -> None:
    spec = current_spec()
    assert "Problem" in spec["components"]["schemas"]
    op = spec["paths"]["/v1/inspections"]["post"]
    for code in ("401", "403", "413", "415", "422"):
        assert "application/problem+json" in op["responses"][code]["content"], code
    body = op["requestBody"]["content"]
    assert "multipart/form-data" in body and "application/octet-stream" in body


def test_openapi_yaml_is_a_valid_openapi_document() -> None:
    """An MES integrator's code generator must accept it (OpenAPI 3.1 schema validation)."""
    validator = pytest.importorskip("openapi_spec_validator")
    validator.validate(yaml.safe_load(OPENAPI_PATH.read_text(encoding="utf-8")))


def test_the_scan_formats_of_the_contract_are_the_registry() -> None:
    """Upload query, multipart field and raw media types all derive from core.scan.formats."""
    from core.scan.formats import format_names, raw_media_types

    op = current_spec()["paths"]["/v1/inspections"]["post"]
    query = next(p for p in op["parameters"] if p["name"] == "format")
    assert {"enum": list(format_names()), "type": "string"} in query["schema"]["anyOf"]
    body = op["requestBody"]["content"]
    form = body["multipart/form-data"]["schema"]["properties"]
    assert form["format"]["enum"] == list(format_names())
    # raw bodies are published as octet-stream (code generators take it); the server accepts
    # each raw media type of the registry, listed in the extension
    assert set(body) == {"multipart/form-data", "application/octet-stream"}
    assert op["requestBody"]["x-jawqc-raw-media-types"] == sorted(raw_media_types())


def test_storage_faults_are_declared_per_operation() -> None:
    """Issue 11 item 5: every /v1 operation documents 503 problem+json with `Retry-After`
    (naming the fault types a read or a write can meet), and every operation that writes
    documents 507 `insufficient-storage`; the statuses are the ones the server answers."""
    from service.problems import STORAGE_FAULT_MAP
    from service.storage import faults as F

    assert STORAGE_FAULT_MAP[F.InsufficientStorage][0] == 507
    for fault in (F.DatabaseLocked, F.DatabaseMissing, F.StorageUnwritable):
        assert STORAGE_FAULT_MAP[fault][0] == 503
    spec = current_spec()
    writes = reads = 0
    for path, item in spec["paths"].items():
        if not path.startswith("/v1/"):
            continue
        for method, op in item.items():
            where = f"{method.upper()} {path}"
            answers = op["responses"]
            busy = answers.get("503")
            assert busy is not None, where
            assert "application/problem+json" in busy["content"], where
            assert busy["headers"]["Retry-After"]["schema"]["type"] == "integer", where
            assert "`database-missing`" in busy["description"], where
            stateless = op["operationId"] == "admissibility-check_admissibility"
            if method in ("post", "put", "patch", "delete") and not stateless:
                writes += 1
                for kind in ("database-locked", "storage-unwritable", "database-unavailable"):
                    assert f"`{kind}`" in busy["description"], (where, kind)
                assert "`insufficient-storage`" in answers["507"]["description"], where
                assert "application/problem+json" in answers["507"]["content"], where
            else:
                reads += 1
                assert "507" not in answers, where  # a read never fills the disk
                assert "`database-locked`" not in busy["description"], where
    assert writes >= 12 and reads >= 30  # uploads, batches, catalog, stations, keys, webhooks
    assert "503" in spec["paths"]["/readyz"]["get"]["responses"]  # its own, kept as it was
