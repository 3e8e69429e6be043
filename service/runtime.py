"""The per-app runtime: settings, database, blob store, metrics, rate limiter, job pool,
webhook sender.

Built by ``create_app(settings)`` (no I/O); :meth:`Runtime.start` migrates the
database, seeds it, and starts the job threads; :meth:`Runtime.stop` ends them.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import sys
from collections.abc import Collection
from typing import Any

from service.auth import AuthCache
from service.class_verify import ClassVerifier
from service.jobs import queue
from service.jobs.lifeline import die_with_parent
from service.jobs.worker import LeaseRegistry, WorkerPool
from service.metrics import Metrics
from service.ratelimit import RateLimiter, RateLimits, build_store
from service.settings import Settings
from service.storage import repo
from service.storage.blobs import BlobStore, TempSweeper
from service.storage.db import Database
from service.webhooks.delivery import SenderConfig, WebhookSender

__all__ = ["Runtime"]

_log = logging.getLogger("jawqc.service")


class Runtime:
    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.db = Database.from_settings(settings)
        self.blobs = BlobStore(settings.data_dir, min_free_bytes=settings.min_free_bytes)
        self.sweeper = TempSweeper(
            self.blobs, settings.temp_max_age_seconds, referenced=self._referenced_scans
        )
        self.metrics = Metrics()
        self.leases = LeaseRegistry(self.db, settings.job_lease_seconds)
        self.pool = WorkerPool(
            db=self.db,
            blobs=self.blobs,
            leases=self.leases,
            metrics=self.metrics,
            n=settings.job_workers,
            poll_seconds=settings.job_poll_seconds,
            max_attempts=settings.job_max_attempts,
            executor=settings.job_executor,
            settings_json=settings.model_dump_json(),
        )
        self.webhooks = WebhookSender(db=self.db, config=SenderConfig.from_settings(settings))
        self.bootstrap_key: str | None = None
        self.auth_cache = AuthCache(ttl=settings.auth_cache_seconds)
        self.limits = RateLimits.from_settings(settings)
        self.limiter = RateLimiter(build_store(settings, self.db), metrics=self.metrics)
        self._celery: Any = None
        self.metrics.watch_queue(self._depth)
        self.class_verifier = ClassVerifier(self.db, settings.verify_classes_seconds)

    def dispatch(self, job_id: str) -> None:
        """A job row was committed as queued: wake the local pool and, with a broker, send the
        Celery hint (a failed send only logs: the row stays queued for any pool)."""
        self.pool.notify()
        if not self.settings.broker_url:
            return
        try:
            from service.jobs.celery_app import TASK_NAME, create_celery

            if self._celery is None:
                self._celery = create_celery(self.settings)
            self._celery.send_task(TASK_NAME, args=[job_id], queue=self.settings.celery_queue)
        except Exception:
            _log.exception("could not hand the job to Celery", extra={"job_id": job_id})

    def _referenced_scans(self, digests: Collection[str]) -> Collection[str]:
        """Which of these scan digests have a scan row (the orphan sweep keeps those)."""
        found: set[str] = set()
        ordered = sorted(digests)
        with self.db.session() as s:
            for i in range(0, len(ordered), 500):  # (bound the IN list)
                found |= set(repo.scans_by_digest(session=s, sha256s=ordered[i : i + 500]))
        return found

    def _depth(self) -> dict[str, int]:
        with self.db.session() as s:
            return queue.queue_depth(session=s)

    def prepare(self, *, announce: bool = True) -> None:
        """Migrate, seed and bootstrap (idempotent; serialised between processes)."""
        from service.seed import bootstrap_admin, seed_example
        from service.storage.migrate import upgrade

        self.db.check_files()  # an unwritable -shm would crash SQLite later (SIGBUS)
        self.blobs.ensure()
        with self.db.migration_lock(self.settings.data_dir):
            upgrade(self.db)
            if self.settings.bootstrap_admin:
                self.bootstrap_key = bootstrap_admin(self.db)
            if self.settings.seed:
                seed_example(self.db, self.settings.effective_seed_path)
        self.sweeper.sweep()  # (after the migration: the orphan sweep reads the scan rows)
        if announce and self.bootstrap_key:
            print(
                f"jawqc: bootstrap admin API key (shown once, store it now): {self.bootstrap_key}",
                file=sys.stdout,
                flush=True,
            )

    def start(self) -> None:
        if self.settings.workers > 1 and multiprocessing.parent_process() is not None:
            die_with_parent(os.getppid())  # a uvicorn worker ends with its supervisor
        self.prepare()
        self.leases.start()
        self.pool.start()
        self.webhooks.start()
        self.sweeper.start()
        self.class_verifier.start()  # background: readiness does not wait for it
        _log.info(
            "jawqc ready",
            extra={"url": self.settings.url, "job_workers": self.settings.job_workers},
        )

    def stop(self) -> None:
        self.class_verifier.stop()
        self.webhooks.stop()
        if self._celery is not None:
            self._celery.close()
        self.sweeper.stop()
        self.pool.stop()
        self.leases.stop()
        self.limiter.close()
        self.db.dispose()
