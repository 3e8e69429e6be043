"""Operations: readiness, metrics, request ids and JSON logs, the operator page."""

from __future__ import annotations

import json
import logging
import shutil
from typing import Any

from service.logs import JsonFormatter, request_id_var
from tests.service.conftest import Svc, install_class, start


def test_readyz_reports_an_unwritable_data_dir(svc: Svc) -> None:
    ready = svc.client.get("/readyz").json()
    assert ready.pop("free_bytes") > 0
    assert ready == {"status": "ok", "database": "ok", "data_dir": "ok", "job_pool": "ok"}
    tmp = svc.runtime.blobs.tmp
    shutil.rmtree(tmp)
    tmp.write_text("not a directory")
    r = svc.client.get("/readyz")
    assert r.status_code == 503 and r.json()["data_dir"].startswith("storage-unwritable: ")
    assert r.headers["Retry-After"]
    assert svc.client.get("/healthz").status_code == 200  # the process itself is fine
    tmp.unlink()


def test_request_id_is_echoed_and_in_problems(svc: Svc) -> None:
    r = svc.client.get("/v1/parts", headers={"X-Request-ID": "mes-abc-1"})
    assert r.status_code == 401
    assert r.headers["X-Request-ID"] == "mes-abc-1" and r.json()["request_id"] == "mes-abc-1"
    r = svc.client.get("/healthz", headers={"X-Request-ID": "bad id with spaces"})
    assert (
        r.headers["X-Request-ID"] != "bad id with spaces" and len(r.headers["X-Request-ID"]) == 32
    )


def test_json_log_line_carries_request_id() -> None:
    token = request_id_var.set("rid-7")
    try:
        rec = logging.LogRecord("jawqc.access", logging.INFO, __file__, 1, "request", None, None)
        rec.status = 201
        doc = json.loads(JsonFormatter().format(rec))
    finally:
        request_id_var.reset(token)
    assert doc["request_id"] == "rid-7" and doc["status"] == 201 and doc["level"] == "info"


def test_metrics_count_requests_and_queue_depth(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    for svc in start(settings_factory(sync_max_points=1000, job_workers=0)):
        rev = install_class(svc.runtime, seed_tclass)
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("a.ply", seed_scan)},
            data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"),
        )  # fmt: skip
        assert r.status_code == 202
        svc.client.get("/v1/parts", headers=svc.h())
        text = svc.client.get("/metrics").text
        assert 'jawqc_job_queue_depth{state="queued"} 1.0' in text
        assert 'jawqc_http_requests_total{method="GET",route="/v1/parts",status="200"} 1.0' in text
        assert (
            'jawqc_http_requests_total{method="POST",route="/v1/inspections",status="202"} 1.0'
            in text
        )
        assert "jawqc_http_request_duration_seconds_bucket" in text


def test_operator_page_needs_no_key_and_asks_for_one(svc: Svc) -> None:
    r = svc.client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert 'id="apikey"' in r.text and '<label for="apikey">' in r.text
    # the page's modules are served without a key too, and they send the key as X-API-Key
    js = svc.client.get("/web/api.js")
    assert js.status_code == 200 and "X-API-Key" in js.text


def test_readyz_reports_a_job_pool_that_does_not_run(svc: Svc) -> None:
    assert svc.client.get("/readyz").json()["job_pool"] == "ok"
    svc.runtime.pool.stop()
    r = svc.client.get("/readyz")
    assert r.status_code == 503 and r.json()["job_pool"] == "error: the job pool is stopped"
