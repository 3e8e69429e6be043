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

Crash safety of the process executor: every job thread owns one fit process (a one-worker
``ProcessPoolExecutor``). When that process dies mid-job (kill -9, the OOM killer) the
thread gets ``BrokenProcessPool``: it gives the job's lease up at once — the job is claimed
again as a new attempt, or failed as ``job-attempts-exhausted`` after ``job_max_attempts``
— replaces its fit process and goes on; the other threads' fits and later jobs are not
touched. Fit processes die with the server: ``service.jobs.lifeline.die_with_parent`` is the
child initializer (Linux ``PR_SET_PDEATHSIG`` = SIGKILL, plus a parent-pid watchdog thread).
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import threading
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from service.batch_events import batch_item_finished
from service.jobs import queue
from service.jobs.lifeline import die_with_parent
from service.jobs.tasks import LeaseLost, Outcome, record, run_in_child, run_inspection
from service.metrics import Metrics
from service.problems import ProblemError
from service.storage.blobs import BlobStore
from service.storage.db import Database
from service.storage.faults import StorageFault
from service.storage.models import InspectionRow, utcnow
from service.webhooks.events import inspection_finished

__all__ = ["CRASH_LIMIT", "FitProcess", "LeaseRegistry", "WorkerPool"]

_log = logging.getLogger("jawqc.jobs")

#: consecutive fit-process deaths (no job finished between) after which the pool is unhealthy
CRASH_LIMIT = 3


class FitProcess:
    """One spawned fit process of a job thread, re-created after it dies."""

    def __init__(self, settings_json: str) -> None:
        self.settings_json = settings_json
        self._executor: ProcessPoolExecutor | None = None

    def run(self, claim: queue.Claim) -> Outcome:
        """Run the claimed job in the child (raises ``BrokenProcessPool`` if the child dies)."""
        if self._executor is None:
            self._executor = ProcessPoolExecutor(
                max_workers=1,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=die_with_parent,
                initargs=(os.getpid(),),
            )
        outcome: Outcome = self._executor.submit(run_in_child, self.settings_json, claim).result()
        return outcome

    def pids(self) -> list[int]:
        """Pids of the live child (empty before the first job and after a crash)."""
        procs = getattr(self._executor, "_processes", None) or {}
        return [p.pid for p in list(procs.values()) if p.is_alive() and p.pid is not None]

    def reset(self) -> None:
        """Drop the executor (its child is dead or is killed now); the next job spawns anew."""
        executor, self._executor = self._executor, None
        if executor is None:
            return
        procs = list((getattr(executor, "_processes", None) or {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.kill()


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

    def alive(self) -> bool:
        """True while the heartbeat thread runs."""
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        while not self._stop.wait(self.lease_seconds / 3):
            with self._lock:
                leases = dict(self._leases)
            try:
                queue.heartbeat(db=self.db, leases=leases, lease_seconds=self.lease_seconds)
            except StorageFault as fault:
                _log.warning("heartbeat failed: %s", fault)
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
        self._fits: list[FitProcess] = []
        self._crashes = 0  # consecutive fit-process deaths
        self.crashes_total = 0

    def start(self) -> None:
        for i in range(self.n):
            fit = FitProcess(self.settings_json) if self.executor_kind == "process" else None
            if fit is not None:
                self._fits.append(fit)
            t = threading.Thread(
                target=self._run, args=(fit,), name=f"jawqc-worker-{i}", daemon=True
            )
            t.start()
            self._threads.append(t)

    def stop(self, timeout: float = 10.0) -> None:
        self._stop.set()
        with self._wake:
            self._wake.notify_all()
        for fit in self._fits:
            # a fit still running is abandoned: its lease expires and it resumes on restart
            fit.reset()
        for t in self._threads:
            t.join(timeout=timeout)

    def notify(self) -> None:
        """A job was queued: wake one idle worker now."""
        with self._wake:
            self._pending += 1
            self._wake.notify()

    def child_pids(self) -> list[int]:
        """Pids of the live fit processes."""
        return [pid for fit in self._fits for pid in fit.pids()]

    def health(self) -> str | None:
        """None when the pool can run jobs (or has none to run), else why not."""
        if self.n == 0:
            return None
        if self._stop.is_set():
            return "the job pool is stopped"
        dead = sum(not t.is_alive() for t in self._threads)
        if dead or not self._threads:
            return f"{dead or self.n} of {self.n} job threads are not running"
        if not self.leases.alive():
            return "the lease heartbeat thread is not running"
        if self._crashes >= CRASH_LIMIT:
            return f"the fit processes died {self._crashes} times in a row"
        return None

    def _wait(self) -> None:
        with self._wake:
            if self._pending == 0:
                self._wake.wait(self.poll_seconds)
            self._pending = max(0, self._pending - 1)

    def _run(self, fit: FitProcess | None) -> None:
        while not self._stop.is_set():
            try:
                self._fail_exhausted()
                claim = queue.claim_next(
                    db=self.db,
                    lease_seconds=self.leases.lease_seconds,
                    max_attempts=self.max_attempts,
                )
            except StorageFault as fault:  # e.g. the database is locked: try again later
                _log.warning("job claim failed: %s", fault)
                claim = None
            except Exception:
                _log.exception("job claim failed")
                claim = None
            if claim is None:
                self._wait()
                continue
            self.leases.hold(claim.job_id, claim.token)
            try:
                if fit is not None:
                    outcome = fit.run(claim)
                    if self.metrics is not None:
                        record(self.metrics, outcome)
                else:
                    run_inspection(db=self.db, blobs=self.blobs, claim=claim, metrics=self.metrics)
                self._crashes = 0
            except BrokenProcessPool:
                if not self._stop.is_set():
                    self._fit_died(fit, claim)
            except LeaseLost:
                _log.warning("lease lost", extra={"job_id": claim.job_id})
            except Exception:
                _log.exception("job crashed", extra={"job_id": claim.job_id})
            finally:
                self.leases.release(claim.job_id)

    def _fit_died(self, fit: FitProcess | None, claim: queue.Claim) -> None:
        """The child died mid-job: new child, and the job claimable again (a new attempt)."""
        self._crashes += 1
        self.crashes_total += 1
        _log.error(
            "fit process died; the job will be claimed again",
            extra={"job_id": claim.job_id, "attempt": claim.attempt},
        )
        if fit is not None:
            fit.reset()
        try:
            queue.give_up(db=self.db, job_id=claim.job_id, token=claim.token)
        except Exception:  # the lease then expires by itself
            _log.exception("could not give the job up", extra={"job_id": claim.job_id})
        if self._crashes > 1:  # a child that cannot live: do not spin
            self._stop.wait(min(float(self._crashes), 5.0))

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
                    inspection_finished(session=s, inspection=insp)  # webhook deliveries
                    batch_item_finished(session=s, inspection_id=insp.id)  # batch.completed
            if self.metrics is not None:
                self.metrics.inspections.labels(verdict="rejected").inc()
