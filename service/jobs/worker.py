"""The embedded job runner: a small pool of threads in the server process.

Each thread claims the oldest claimable job row, runs the task body, and loops; it
sleeps ``job_poll_seconds`` when the queue is empty (or less: :meth:`notify` wakes
it when a request queued a job). A heartbeat thread renews the leases of every job
this process runs — pool jobs and synchronous request jobs alike — every third of
the lease. Jobs of a process that died are resumed by whichever worker claims
them after their lease expires. The fitting itself (numpy/scipy/Open3D) releases
the GIL for most of its time, but by default (``job_executor="process"``) each claimed job
is run in a spawned worker process so a fit never competes with the HTTP threads for the
GIL; the thread keeps the lease (heartbeat) and the child writes progress and the outcome
through its own engine. ``job_executor="thread"`` runs the fit in the job thread itself.
"""

from __future__ import annotations

import logging
import multiprocessing
import threading
from concurrent.futures import ProcessPoolExecutor

from service.jobs import queue
from service.jobs.tasks import LeaseLost, record, run_in_child, run_inspection
from service.metrics import Metrics
from service.problems import ProblemError
from service.storage.blobs import BlobStore
from service.storage.db import Database
from service.storage.models import InspectionRow, utcnow

__all__ = ["LeaseRegistry", "WorkerPool"]

_log = logging.getLogger("jawqc.jobs")


class LeaseRegistry:
    """Leases held by this process (job_id -> token), renewed by one heartbeat thread."""

    def __init__(self, db: Database, lease_seconds: float) -> None:
        self.db = db
        self.lease_seconds = lease_seconds
        self._leases: dict[str, str] = {}
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def hold(self, job_id: str, token: str) -> None:
        with self._lock:
            self._leases[job_id] = token

    def release(self, job_id: str) -> None:
        with self._lock:
            self._leases.pop(job_id, None)

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="jawqc-heartbeat", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def _run(self) -> None:
        while not self._stop.wait(self.lease_seconds / 3):
            with self._lock:
                leases = dict(self._leases)
            try:
                queue.heartbeat(db=self.db, leases=leases, lease_seconds=self.lease_seconds)
            except Exception:
                _log.exception("heartbeat failed")


class WorkerPool:
    """``n`` worker threads over the durable job table."""

    def __init__(
        self,
        *,
        db: Database,
        blobs: BlobStore,
        leases: LeaseRegistry,
        metrics: Metrics | None,
        n: int,
        poll_seconds: float,
        max_attempts: int,
        executor: str = "thread",
        settings_json: str = "",
    ) -> None:
        self.db, self.blobs, self.leases, self.metrics = db, blobs, leases, metrics
        self.n, self.poll_seconds, self.max_attempts = n, poll_seconds, max_attempts
        self._wake = threading.Condition()
        self._pending = 0
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self.executor_kind = executor
        self.settings_json = settings_json
        self._procs: ProcessPoolExecutor | None = None

    def start(self) -> None:
        if self.n and self.executor_kind == "process":
            self._procs = ProcessPoolExecutor(
                max_workers=self.n, mp_context=multiprocessing.get_context("spawn")
            )
        for i in range(self.n):
            t = threading.Thread(target=self._run, name=f"jawqc-worker-{i}", daemon=True)
            t.start()
            self._threads.append(t)

    def stop(self, timeout: float = 10.0) -> None:
        self._stop.set()
        with self._wake:
            self._wake.notify_all()
        for t in self._threads:
            t.join(timeout=timeout)
        if self._procs is not None:
            # a fit still running is abandoned: its lease expires and it resumes on restart
            procs = list(getattr(self._procs, "_processes", {}).values())
            self._procs.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                p.terminate()

    def notify(self) -> None:
        """A job was queued: wake one idle worker now."""
        with self._wake:
            self._pending += 1
            self._wake.notify()

    def _wait(self) -> None:
        with self._wake:
            if self._pending == 0:
                self._wake.wait(self.poll_seconds)
            self._pending = max(0, self._pending - 1)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._fail_exhausted()
                claim = queue.claim_next(
                    db=self.db,
                    lease_seconds=self.leases.lease_seconds,
                    max_attempts=self.max_attempts,
                )
            except Exception:
                _log.exception("job claim failed")
                claim = None
            if claim is None:
                self._wait()
                continue
            self.leases.hold(claim.job_id, claim.token)
            try:
                if self._procs is not None:
                    outcome = self._procs.submit(run_in_child, self.settings_json, claim).result()
                    if self.metrics is not None:
                        record(self.metrics, outcome)
                else:
                    run_inspection(db=self.db, blobs=self.blobs, claim=claim, metrics=self.metrics)
            except LeaseLost:
                _log.warning("lease lost", extra={"job_id": claim.job_id})
            except Exception:
                _log.exception("job crashed", extra={"job_id": claim.job_id})
            finally:
                self.leases.release(claim.job_id)

    def _fail_exhausted(self) -> None:
        with self.db.session() as s:
            jobs = [
                (j.id, j.inspection_id)
                for j in queue.exhausted_jobs(session=s, max_attempts=self.max_attempts)
            ]
        for job_id, inspection_id in jobs:
            with self.db.transaction() as s:
                if not queue.finish_job(session=s, job_id=job_id, token=None, state="failed"):
                    continue
                insp = s.get(InspectionRow, inspection_id) if inspection_id else None
                if insp is not None and insp.state in ("queued", "running"):
                    err = ProblemError(
                        500,
                        "job-attempts-exhausted",
                        "Inspection abandoned",
                        f"the job was interrupted {self.max_attempts} times",
                    )
                    now = utcnow()
                    insp.state, insp.problem = "rejected", err.to_dict(f"/v1/inspections/{insp.id}")
                    insp.completed_at = insp.updated_at = now
            if self.metrics is not None:
                self.metrics.inspections.labels(verdict="rejected").inc()
