"""A Python client generated from openapi.yaml runs the MES flow against the real app (issue 14).

``openapi-python-client`` (pinned in tools/openapi-client-requirements.txt; its own virtual
environment because it requires httpx<0.29) generates the client from the published contract.
Generation must not warn about any operation (no request body and no download response
dropped: downloads are published as octet-stream too); the MES flow then goes through the generated code only:
register a station, upload with an Idempotency-Key (multipart and raw body), poll the job,
read the typed result, fetch the reports, register a webhook.
"""

from __future__ import annotations

import importlib
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from service.openapi import OPENAPI_PATH
from tests.service.conftest import Svc, install_class, start, synth_scan_bytes

ROOT = Path(__file__).resolve().parents[2]
GENERATOR = ROOT / ".venv-openapi-client" / "bin" / "openapi-python-client"


def _generator() -> str:
    found = str(GENERATOR) if GENERATOR.exists() else shutil.which("openapi-python-client")
    if found is None:
        if os.environ.get("JAWQC_REQUIRE_CLIENT_GENERATOR") == "1":
            pytest.fail(f"./dev.sh test installs the client generator, but {GENERATOR} is missing")
        pytest.skip(
            "openapi-python-client is not installed (it needs httpx<0.29, jawqc pins 0.29.0): "
            "python3 -m venv .venv-openapi-client && .venv-openapi-client/bin/pip install -r "
            "tools/openapi-client-requirements.txt"
        )
    return found


def _warnings(output: str) -> list[str]:
    """The generator's warning blocks (a 'WARNING parsing …' line and what follows it)."""
    blocks = re.split(r"\n(?=WARNING )", output)
    return [b.strip() for b in blocks if b.startswith("WARNING") or "\nWARNING" in b]


@pytest.fixture(scope="module")
def generated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, str]:
    exe = _generator()
    out = tmp_path_factory.mktemp("client")
    pkg = out / "jawqc_client"
    run = subprocess.run(
        [exe, "generate", "--path", str(OPENAPI_PATH), "--output-path", str(pkg), "--meta", "none"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr
    sys.path.insert(0, str(out))
    try:
        yield importlib.import_module("jawqc_client"), run.stdout + run.stderr
    finally:
        sys.path.remove(str(out))
        for name in [m for m in sys.modules if m.split(".")[0] == "jawqc_client"]:
            del sys.modules[name]


def test_generation_does_not_warn_about_any_operation(generated: tuple[Any, str]) -> None:
    """No request body is dropped, and no download's response either (all published as
    octet-stream too), so every operation is generated whole."""
    _, output = generated
    bad = _warnings(output)
    assert not bad, "\n\n".join(bad)
    assert "WARNING" not in output  # (its post-generation hooks may still note a missing ruff)


def _mod(client: Any, path: str) -> Any:
    return importlib.import_module(f"jawqc_client.api.{path}")


def test_mes_flow_through_the_generated_client(
    generated: tuple[Any, str], settings_factory: Any, seed_tclass: Any, tmp_path: Path
) -> None:
    jc, _ = generated
    from jawqc_client import AuthenticatedClient
    from jawqc_client.models import (
        InspectionsCreateInspectionFilesBody,
        StationCreate,
        WebhookCreate,
    )
    from jawqc_client.types import File

    settings = settings_factory(sync_max_points=1000, webhook_allow="127.0.0.1")
    running = start(settings)
    svc: Svc = next(running)
    try:
        rev = install_class(svc.runtime, seed_tclass)
        scan = synth_scan_bytes(seed_tclass, tmp=tmp_path)

        def client(role: str) -> Any:
            """A generated client whose transport is the ASGI app (in-process, no socket)."""
            c = AuthenticatedClient(base_url="http://testserver", token=svc.keys[role],
                                    prefix="", auth_header_name="X-API-Key")  # fmt: skip
            c.set_httpx_client(TestClient(svc.client.app, headers={"X-API-Key": svc.keys[role]}))
            return c

        mes, engineer, admin = client("operator"), client("engineer"), client("admin")

        st = _mod(jc, "stations.stations_create_station").sync_detailed(
            client=engineer, body=StationCreate(name="QC-7", sigma=0.01, registration_error=0.002)
        )
        assert st.status_code == 201, st.content
        assert st.parsed.name == "QC-7"

        upload = _mod(jc, "inspections.inspections_create_inspection")
        side = importlib.import_module(
            "jawqc_client.models.inspections_create_inspection_files_body_side"
        ).InspectionsCreateInspectionFilesBodySide

        def multipart() -> Any:
            body = InspectionsCreateInspectionFilesBody(
                scan=File(payload=scan, file_name="SN-77.ply"), class_revision=rev,
                side=side.RIGHT, serial="SN-77", station="QC-7",
            )  # fmt: skip
            return upload.sync_detailed(client=mes, body=body, idempotency_key="mes-SN-77-1")

        first = multipart()
        assert first.status_code == 202, first.content  # above sync_max_points: a job
        job_url = first.headers["Location"]
        job_id = job_url.rsplit("/", 1)[1]
        get_job = _mod(jc, "jobs.jobs_get_job")
        deadline = time.monotonic() + 120
        while True:
            job = get_job.sync(client=mes, job_id=job_id)
            if str(job.state) in ("succeeded", "failed") or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert str(job.state) == "succeeded", job

        again = multipart()  # a retry with the same Idempotency-Key makes nothing new
        assert again.parsed.id == first.parsed.id
        assert again.headers.get("Idempotency-Replayed") == "true"

        insp = _mod(jc, "inspections.inspections_get_inspection").sync(
            client=mes, inspection_id=first.parsed.id
        )
        result = insp.result  # typed: enums and models, not a dict
        assert str(result.verdict) == "pass" and str(insp.verdict) == "pass"
        kinds = {str(c.kind) for c in result.characteristics}
        assert {"lambda", "profile", "admissibility"} <= kinds
        assert all(str(c.decision) == "conform" for c in result.characteristics)
        assert result.scanner.station == "QC-7" and result.scanner.sigma == 0.01

        raw = upload.sync_detailed(
            client=mes, body=File(payload=scan, file_name="SN-78.ply"), class_revision=rev,
            side=importlib.import_module(
                "jawqc_client.models.inspections_create_inspection_side_type_0"
            ).InspectionsCreateInspectionSideType0.RIGHT,
            serial="SN-78", format_=importlib.import_module(
                "jawqc_client.models.inspections_create_inspection_format_type_0"
            ).InspectionsCreateInspectionFormatType0.PLY,
            idempotency_key="mes-SN-78-1",
        )  # fmt: skip
        assert raw.status_code == 202, raw.content

        iid = first.parsed.id
        csv = _mod(jc, "inspections.inspections_get_report_csv").sync_detailed(
            client=mes, inspection_id=iid
        )
        assert csv.status_code == 200 and b"SN-77" in csv.content
        assert isinstance(csv.parsed, str) and csv.parsed.startswith("inspection,")
        pdf = _mod(jc, "inspections.inspections_get_report_pdf").sync_detailed(
            client=mes, inspection_id=iid
        )
        assert pdf.status_code == 200 and pdf.content.startswith(b"%PDF")
        # binary downloads are typed (published as octet-stream too): the client parses a File
        assert pdf.parsed.payload.read().startswith(b"%PDF")
        qif = _mod(jc, "inspections.inspections_get_report_qif").sync_detailed(
            client=mes, inspection_id=iid
        )
        assert qif.status_code == 200 and b"QIFDocument" in qif.content

        events = importlib.import_module("jawqc_client.models.event_type").EventType
        hook = _mod(jc, "webhooks.webhooks_create_webhook").sync_detailed(
            client=admin,
            body=WebhookCreate(url="http://127.0.0.1:9/mes", events=[events.INSPECTION_COMPLETED]),
        )
        assert hook.status_code == 201, hook.content
        assert hook.parsed.secret.startswith("whsec_")
        listed = _mod(jc, "webhooks.webhooks_list_webhooks").sync(client=admin)
        assert [w.url for w in listed.data] == ["http://127.0.0.1:9/mes"]
    finally:
        running.close()
