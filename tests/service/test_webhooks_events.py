"""Inspection events end to end: an upload reaches its final state and the MES receiver on
127.0.0.1 gets the signed, thin event (verified with the ``standardwebhooks`` package)."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from sqlalchemy import func, select

from service.jobs import queue
from service.storage import repo
from service.storage.models import WebhookDeliveryRow
from tests.service.conftest import install_class, start, synth_scan_bytes
from tests.service.test_webhooks import FAST, register
from tests.service.webhook_receiver import Receiver, verified

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass


def test_a_verdict_is_pushed_with_links_the_mes_can_follow(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST)):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url)
            r = svc.client.post(
                "/v1/inspections",
                files={"scan": ("SN-77.ply", seed_scan)},
                data={"class_revision": rev, "side": "right", "serial": "SN-77", "station": "QC-2"},
                headers=svc.h("operator"),
            )
            assert r.status_code == 201, r.text
            insp = r.json()
            (req,) = receiver.wait_for(1)
            event = verified(hook["secret"], req)
            assert event["type"] == "inspection.completed"
            data = event["data"]
            assert data["inspection_id"] == insp["id"] and data["verdict"] == insp["verdict"]
            assert (data["serial"], data["station"], data["side"]) == ("SN-77", "QC-2", "right")
            assert data["class_revision"] == rev and data["state"] == "completed"
            # thin: no result in the payload; the consumer follows the links with its key
            assert "result" not in data and set(data["links"]) >= {"inspection", "report_pdf"}
            got = svc.client.get(data["links"]["inspection"], headers=svc.h("operator")).json()
            assert got["verdict"] == insp["verdict"]
            pdf = svc.client.get(data["links"]["report_pdf"], headers=svc.h("operator"))
            assert pdf.status_code == 200 and pdf.content.startswith(b"%PDF")
            time.sleep(0.3)
            assert len(receiver.requests) == 1  # one event per inspection


def test_a_rejected_inspection_is_pushed_with_its_problem_type(
    settings_factory: Any, seed_tclass: ToleranceClass, tmp_path: Any
) -> None:
    metres = synth_scan_bytes(seed_tclass, scale=0.001, tmp=tmp_path)  # readable, in metres
    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST)):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url, ["inspection.rejected"])
            r = svc.client.post(
                "/v1/inspections",
                files={"scan": ("m.ply", metres)},
                data={"class_revision": rev, "side": "right", "serial": "SN-9"},
                headers=svc.h("operator"),
            )
            assert r.status_code == 201 and r.json()["state"] == "rejected", r.text
            event = verified(hook["secret"], receiver.wait_for(1)[0])
            assert event["type"] == "inspection.rejected"
            assert event["data"]["verdict"] is None and event["data"]["serial"] == "SN-9"
            assert event["data"]["problem_type"] == "urn:jawqc:problem:scan-units"
            assert event["data"]["inspection_id"] == r.json()["id"]


def test_a_job_pool_inspection_is_pushed(
    settings_factory: Any, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST | {"sync_max_points": 1000})):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url)
            r = svc.client.post(
                "/v1/inspections",
                files={"scan": ("a.ply", seed_scan)},
                data={"class_revision": rev, "side": "right"},
                headers=svc.h("operator"),
            )
            assert r.status_code == 202, r.text
            event = verified(hook["secret"], receiver.wait_for(1, timeout=120)[0])
            assert event["type"] == "inspection.completed"
            insp = svc.client.get(r.headers["content-location"], headers=svc.h("operator")).json()
            assert insp["state"] == "completed"
            assert event["data"]["verdict"] == insp["verdict"]


def test_an_abandoned_job_is_pushed_as_rejected(settings_factory: Any, seed_tclass: ToleranceClass) -> None:  # fmt: skip
    """A job whose process died after its last attempt is failed by the pool: the inspection
    ends rejected (job-attempts-exhausted), and that final state is an event too."""
    with Receiver() as receiver:
        for svc in start(settings_factory(**FAST | {"job_max_attempts": 1})):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url)
            with svc.runtime.db.transaction() as s:
                repo.add_scan(session=s, sha256="0" * 64, size=1, fmt="xyz", n_points=1)
                row = repo.add_inspection(
                    session=s, inspection_id=repo.new_id(), class_revision=rev, side="right",
                    serial="SN-dead", station=None, operator=None, scan_sha256="0" * 64,
                    filename=None, state="running", idempotency_key=None, fingerprint="f",
                    synchronous=False, api_key_id=None,
                )  # fmt: skip
                queue.create_job(
                    session=s, kind="inspection", inspection_id=row.id, running_token="gone",
                    lease_seconds=-1.0,
                )  # fmt: skip
            event = verified(hook["secret"], receiver.wait_for(1)[0])
            assert event["type"] == "inspection.rejected"
            assert event["data"]["problem_type"] == "urn:jawqc:problem:job-attempts-exhausted"
            assert event["data"]["serial"] == "SN-dead"
            with svc.runtime.db.session() as s:
                assert s.scalar(select(func.count()).select_from(WebhookDeliveryRow)) == 1
