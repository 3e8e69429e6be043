"""Scale-out: a Celery worker on Redis runs the queued job rows (no in-process pool)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import uuid
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

from tests.service.conftest import install_class, make_settings, start

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

REDIS = "redis://127.0.0.1:6379/9"
ROOT = Path(__file__).resolve().parents[2]


def _redis_up() -> bool:
    try:
        import redis

        return bool(redis.Redis.from_url(REDIS, socket_connect_timeout=1).ping())
    except Exception:
        return False


@pytest.mark.skipif(not _redis_up(), reason="Redis at 127.0.0.1:6379 is not answering")
def test_celery_worker_runs_the_job(
    tmp_path: Path, seed_tclass: ToleranceClass, seed_scan: bytes
) -> None:
    queue_name = f"jawqc-test-{uuid.uuid4().hex[:8]}"  # parallel runs never share a queue
    settings, _ = make_settings(
        tmp_path,
        "sqlite",
        broker_url=REDIS,
        celery_queue=queue_name,
        job_workers=0,
        sync_max_points=1000,
    )
    env = os.environ | {
        "JAWQC_DATA_DIR": str(settings.data_dir),
        "JAWQC_BROKER_URL": REDIS,
        "JAWQC_CELERY_QUEUE": queue_name,
        "JAWQC_LOG_LEVEL": "WARNING",
    }
    env.pop("JAWQC_DATABASE_URL", None)
    celery = Path(sys.executable).with_name("celery")
    log = tmp_path / "celery.log"
    for svc in start(settings):
        rev = install_class(svc.runtime, seed_tclass)
        r = svc.client.post(
            "/v1/inspections",
            files={"scan": ("a.ply", seed_scan)},
            data={"class_revision": rev, "side": "right"},
            headers=svc.h("operator"),
        )
        assert r.status_code == 202, r.text
        job_url = r.headers["Location"]
        with open(log, "wb") as out:
            worker = subprocess.Popen(
                [str(celery), "-A", "service.jobs.celery_app", "worker", "--pool", "solo",
                 "--without-gossip", "--without-mingle", "--without-heartbeat", "-l", "WARNING"],
                cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT,
            )  # fmt: skip
        try:
            deadline = time.monotonic() + 90
            job: dict[str, Any] = {}
            while time.monotonic() < deadline:
                job = svc.client.get(job_url, headers=svc.h("operator")).json()
                if job["state"] in ("succeeded", "failed") or worker.poll() is not None:
                    break
                time.sleep(0.2)
            assert job["state"] == "succeeded", log.read_text()[-3000:]
            assert job["attempts"] == 1
            insp = svc.client.get(job["links"]["inspection"], headers=svc.h("operator")).json()
            assert insp["state"] == "completed" and insp["verdict"] in (
                "pass",
                "fail",
                "inconclusive",
            )
        finally:
            worker.terminate()
            worker.wait(timeout=20)
            import redis

            redis.Redis.from_url(REDIS).delete(queue_name)  # leave nothing in the broker
