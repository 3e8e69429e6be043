"""Scale-out runner: Celery workers on Redis (``JAWQC_BROKER_URL``) over the same job rows.

    JAWQC_BROKER_URL=redis://127.0.0.1:6379/0 celery -A service.jobs.celery_app worker --pool solo

The API still writes the job row first (the durable truth) and then sends the hint
``jawqc.run_job(job_id)``. A Celery worker claims the row with the same conditional update
as the in-process pool (so a job never runs twice, whoever sees it first), keeps the lease
with a heartbeat, and runs :func:`service.jobs.tasks.run_inspection` unchanged. A message
lost by the broker leaves the job ``queued``: any in-process pool thread
(``JAWQC_JOB_WORKERS`` > 0 on some server) picks it up, as it does jobs whose lease expired.
Settings come from the same ``JAWQC_*`` environment as the server. The Celery app is built
on first use (module ``__getattr__``), never at import.
"""

from __future__ import annotations

import logging
from typing import Any

from celery import Celery

from service.jobs import queue
from service.jobs.tasks import LeaseLost, run_inspection
from service.jobs.worker import LeaseRegistry
from service.settings import Settings, get_settings
from service.storage.blobs import BlobStore
from service.storage.db import Database

__all__ = ["TASK_NAME", "create_celery"]

TASK_NAME = "jawqc.run_job"
_log = logging.getLogger("jawqc.jobs")


def create_celery(settings: Settings) -> Celery:
    """A Celery app for ``settings`` (broker ``broker_url``, queue ``celery_queue``)."""
    if not settings.broker_url:
        raise ValueError("JAWQC_BROKER_URL is not set")
    app = Celery("jawqc", broker=settings.broker_url, set_as_current=False)
    app.conf.update(
        task_default_queue=settings.celery_queue,
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        task_ignore_result=True,
        worker_prefetch_multiplier=1,
        worker_hijack_root_logger=False,
        broker_connection_retry_on_startup=True,
    )
    state: dict[str, Any] = {}

    def runtime() -> tuple[Database, BlobStore, LeaseRegistry]:
        if not state:
            db = Database.from_settings(settings)
            db.check_files()  # as `jawqc serve` does: an unwritable -shm would crash SQLite
            leases = LeaseRegistry(db, settings.job_lease_seconds)
            leases.start()
            state["rt"] = (db, BlobStore(settings.data_dir), leases)
        rt: tuple[Database, BlobStore, LeaseRegistry] = state["rt"]
        return rt

    @app.task(name=TASK_NAME)  # type: ignore[untyped-decorator]
    def run_job(job_id: str) -> str:
        db, blobs, leases = runtime()
        claim = queue.claim_job(
            db=db,
            job_id=job_id,
            lease_seconds=settings.job_lease_seconds,
            max_attempts=settings.job_max_attempts,
        )
        if claim is None:  # done, running elsewhere, or unknown here
            return "not-claimable"
        leases.hold(claim.job_id, claim.token)
        try:
            return run_inspection(db=db, blobs=blobs, claim=claim).state
        except LeaseLost:
            return "lease-lost"
        finally:
            leases.release(claim.job_id)

    return app


_app: list[Celery] = []


def __getattr__(name: str) -> Any:
    """``celery -A service.jobs.celery_app`` looks up ``app``: build it from the environment."""
    if name == "app":
        if not _app:
            _app.append(create_celery(get_settings()))
        return _app[0]
    raise AttributeError(name)
