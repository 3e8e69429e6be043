"""Webhooks with the Celery runner: a Celery worker finishes the inspection (and writes its
delivery in that transaction); the server's sender pushes it to the receiver."""

from __future__ import annotations

import os
import subprocess
import sys
import uuid
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from tests.integration.test_celery_runner import REDIS, ROOT, _redis_up
from tests.service.conftest import install_class, make_settings, start
from tests.service.test_webhooks import FAST, register
from tests.service.webhook_receiver import Receiver, verified

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass


@pytest.mark.skipif(not _redis_up(), reason="Redis at 127.0.0.1:6379 is not answering")
def test_an_inspection_run_by_celery_is_pushed(
    tmp_path: Path, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    queue_name = f"jawqc-test-{uuid.uuid4().hex[:8]}"
    settings, _ = make_settings(
        tmp_path, "sqlite", broker_url=REDIS, celery_queue=queue_name, job_workers=0,
        sync_max_points=1000, **FAST,
    )  # fmt: skip
    env = os.environ | {
        "JAWQC_DATA_DIR": str(settings.data_dir),
        "JAWQC_BROKER_URL": REDIS,
        "JAWQC_CELERY_QUEUE": queue_name,
        "JAWQC_LOG_LEVEL": "WARNING",
        "JAWQC_WEBHOOK_WORKERS": "0",  # the worker only writes deliveries; the server sends
    }
    env.pop("JAWQC_DATABASE_URL", None)
    celery = Path(sys.executable).with_name("celery")
    log = tmp_path / "celery.log"
    with Receiver() as receiver:
        for svc in start(settings):
            rev = install_class(svc.runtime, seed_tclass)
            hook = register(svc, receiver.url)
            r = svc.client.post(
                "/v1/inspections",
                files={"scan": ("a.ply", seed_scan)},
                data={"class_revision": rev, "side": "right", "serial": "SN-C"},
                headers=svc.h("operator"),
            )
            assert r.status_code == 202, r.text
            with open(log, "wb") as out:
                worker = subprocess.Popen(
                    [str(celery), "-A", "service.jobs.celery_app", "worker", "--pool", "solo",
                     "--without-gossip", "--without-mingle", "--without-heartbeat", "-l", "WARNING"],
                    cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
                )  # fmt: skip
            try:
                try:
                    (req,) = receiver.wait_for(1, timeout=120)
                except AssertionError:
                    raise AssertionError(log.read_text()[-3000:]) from None
                event = verified(hook["secret"], req)
                assert event["type"] == "inspection.completed"
                assert event["data"]["serial"] == "SN-C"
                insp = svc.client.get(r.headers["content-location"], headers=svc.h()).json()
                assert event["data"]["verdict"] == insp["verdict"] is not None
            finally:
                worker.terminate()
                worker.wait(timeout=20)
                import redis

                redis.Redis.from_url(REDIS).delete(queue_name)
