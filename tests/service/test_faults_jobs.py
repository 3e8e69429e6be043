"""A fit process killed mid-fit (SIGKILL, as the OOM killer does) costs one attempt of that job
only: the job thread replaces its process, the job is claimed again, later jobs are untouched.

Real process pool, real signals. To kill *mid-fit* deterministically the test waits for the
child's first progress report (stage ``clean``, written from inside the pipeline), then takes
the SQLite write lock itself: from then on the child cannot write its outcome, so whatever it
is doing when the SIGKILL lands, the job is unfinished.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest

from tests.service.conftest import Svc, install_class, start

pytestmark = pytest.mark.parametrize("backend", ["sqlite"])


def _upload(svc: Svc, rev: str, scan: bytes) -> str:
    r = svc.client.post(
        "/v1/inspections", files={"scan": ("jaw.ply", scan)},
        data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"),
    )  # fmt: skip
    assert r.status_code == 202, r.text
    return str(r.json()["job_id"])


def _job(svc: Svc, job_id: str) -> dict[str, Any]:
    doc: dict[str, Any] = svc.client.get(f"/v1/jobs/{job_id}", headers=svc.h()).json()
    return doc


def _wait_done(svc: Svc, job_id: str, timeout: float = 60) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job = _job(svc, job_id)
        if job["state"] in ("succeeded", "failed"):
            return job
        time.sleep(0.05)
    pytest.fail(f"job {job_id} not finished: {_job(svc, job_id)}")


@contextmanager
def _write_lock(svc: Svc) -> Iterator[sqlite3.Connection]:
    path = svc.runtime.db.sqlite_path
    assert path is not None
    conn = sqlite3.connect(path, isolation_level=None, timeout=10)
    try:
        conn.execute("BEGIN IMMEDIATE")
        yield conn
    finally:
        conn.rollback()
        conn.close()


def _kill_mid_fit(svc: Svc, job_id: str, attempt: int) -> int:
    """SIGKILL the fit process while attempt ``attempt`` of the job fits; returns its pid."""
    path = svc.runtime.db.sqlite_path
    assert path is not None
    probe = sqlite3.connect(path, timeout=10)
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            row = probe.execute(
                "SELECT stage, attempts, state FROM jobs WHERE id = ?", (job_id,)
            ).fetchone()
            if row is not None and row[2] != "running" and row[1] >= attempt:
                pytest.fail(f"attempt {attempt} finished before it could be killed: {row}")
            if row is not None and row[0] == "clean" and row[1] == attempt:
                break
            time.sleep(0.002)
        else:
            pytest.fail(f"attempt {attempt} of job {job_id} never started fitting")
    finally:
        probe.close()
    with _write_lock(svc) as lock:
        (state,) = lock.execute("SELECT state FROM jobs WHERE id = ?", (job_id,)).fetchone()
        assert state == "running"  # and it cannot finish while the lock is held
        pids = svc.runtime.pool.child_pids()
        assert len(pids) == 1
        os.kill(pids[0], signal.SIGKILL)
        deadline = time.monotonic() + 10
        while svc.runtime.pool.child_pids() == pids and time.monotonic() < deadline:
            time.sleep(0.01)
    return pids[0]


def _settings(settings_factory: Any, **kw: Any) -> Any:
    return settings_factory(
        sync_max_points=1000, job_executor="process", database_busy_timeout_seconds=10, **kw
    )


def test_fault_fit_child_killed_mid_fit_is_retried(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    for svc in start(_settings(settings_factory)):
        rev = install_class(svc.runtime, seed_tclass)
        job_id = _upload(svc, rev, seed_scan)
        killed = _kill_mid_fit(svc, job_id, attempt=1)
        job = _wait_done(svc, job_id)
        assert job["state"] == "succeeded" and job["attempts"] == 2, job
        insp = svc.client.get(job["links"]["inspection"], headers=svc.h()).json()
        assert insp["state"] == "completed" and insp["verdict"] == "pass"
        assert killed not in svc.runtime.pool.child_pids()
        later = _wait_done(svc, _upload(svc, rev, seed_scan))  # the pool works as before
        assert later["state"] == "succeeded" and later["attempts"] == 1
        assert svc.runtime.pool.crashes_total == 1 and svc.runtime.pool.health() is None
        assert svc.client.get("/readyz").json()["job_pool"] == "ok"


def test_fault_fit_child_killed_every_attempt_is_rejected(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    """A job whose fit dies at every attempt ends rejected after ``job_max_attempts``; the
    next job runs normally."""
    for svc in start(_settings(settings_factory, job_max_attempts=2)):
        rev = install_class(svc.runtime, seed_tclass)
        job_id = _upload(svc, rev, seed_scan)
        _kill_mid_fit(svc, job_id, attempt=1)
        _kill_mid_fit(svc, job_id, attempt=2)
        job = _wait_done(svc, job_id)
        assert job["state"] == "failed" and job["attempts"] == 2, job
        insp = svc.client.get(job["links"]["inspection"], headers=svc.h()).json()
        assert insp["state"] == "rejected"
        assert insp["problem"]["type"] == "urn:jawqc:problem:job-attempts-exhausted"
        later = _wait_done(svc, _upload(svc, rev, seed_scan))
        assert later["state"] == "succeeded" and later["attempts"] == 1
