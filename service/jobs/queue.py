"""Job rows as a durable queue: state machine, claim with a lease, heartbeat, resume.

States: ``queued -> running -> succeeded | failed``. A worker *claims* a job with a
conditional UPDATE (``state='queued'`` or an expired lease) that sets a fresh
``lease_token``; only the holder of the current token may report progress or
finish it. A process that dies leaves its lease to expire, after which any worker
(of this or another process, after a restart) claims it again: unfinished jobs
resume. Each claim counts an attempt; past ``max_attempts`` the job fails for good.
Works identically on SQLite and PostgreSQL (no SKIP LOCKED needed).
"""

from __future__ import annotations

import datetime as dt
import uuid
from dataclasses import dataclass

from sqlalchemy import func, or_, select, update
from sqlalchemy.orm import Session

from service.storage.db import Database
from service.storage.models import InspectionRow, JobRow, utcnow

__all__ = [
    "Claim",
    "claim_job",
    "claim_next",
    "create_job",
    "exhausted_jobs",
    "finish_job",
    "give_up",
    "heartbeat",
    "queue_depth",
    "report_progress",
]


@dataclass(frozen=True, slots=True)
class Claim:
    job_id: str
    token: str
    attempt: int


def create_job(
    *,
    session: Session,
    kind: str,
    inspection_id: str | None,
    running_token: str | None = None,
    lease_seconds: float = 60.0,
) -> JobRow:
    """A new job row: queued, or already running under ``running_token`` (synchronous path)."""
    now = utcnow()
    row = JobRow(
        id=str(uuid.uuid4()),
        kind=kind,
        inspection_id=inspection_id,
        state="running" if running_token else "queued",
        progress=0.0,
        stage="running" if running_token else "queued",
        attempts=1 if running_token else 0,
        lease_token=running_token,
        lease_expires_at=now + dt.timedelta(seconds=lease_seconds) if running_token else None,
        created_at=now,
        started_at=now if running_token else None,
        updated_at=now,
    )
    session.add(row)
    session.flush()
    return row


def _claimable(now: dt.datetime, max_attempts: int) -> object:
    return or_(
        JobRow.state == "queued",
        (JobRow.state == "running")
        & (JobRow.lease_expires_at < now)
        & (JobRow.attempts < max_attempts),
    )


def claim_job(
    *, db: Database, job_id: str, lease_seconds: float, max_attempts: int
) -> Claim | None:
    """Claim one given job (Celery runner) or return None when it is not claimable."""
    now = utcnow()
    token = str(uuid.uuid4())
    with db.transaction() as s:
        res = s.execute(
            update(JobRow)
            .where(JobRow.id == job_id, _claimable(now, max_attempts))  # type: ignore[arg-type]
            .values(
                state="running",
                lease_token=token,
                lease_expires_at=now + dt.timedelta(seconds=lease_seconds),
                attempts=JobRow.attempts + 1,
                started_at=func.coalesce(JobRow.started_at, now),
                stage="running",
                updated_at=now,
            )
        )
        if res.rowcount != 1:  # type: ignore[attr-defined]
            return None
        job = s.get(JobRow, job_id)
        attempt = job.attempts if job is not None else 1
        if job is not None and job.inspection_id is not None:
            s.execute(
                update(InspectionRow)
                .where(
                    InspectionRow.id == job.inspection_id,
                    InspectionRow.state.in_(("queued", "running")),
                )
                .values(state="running", updated_at=now)
            )
    return Claim(job_id, token, int(attempt))


def claim_next(*, db: Database, lease_seconds: float, max_attempts: int) -> Claim | None:
    """Claim the oldest claimable job, or None when the queue is empty."""
    for _ in range(5):  # lost races retry on the next candidate
        now = utcnow()
        with db.session() as s:
            job_id = s.scalar(
                select(JobRow.id)
                .where(_claimable(now, max_attempts))  # type: ignore[arg-type]
                .order_by(JobRow.created_at)
                .limit(1)
            )
        if job_id is None:
            return None
        claim = claim_job(
            db=db, job_id=job_id, lease_seconds=lease_seconds, max_attempts=max_attempts
        )
        if claim is not None:
            return claim
    return None


def exhausted_jobs(*, session: Session, max_attempts: int) -> list[JobRow]:
    """Running jobs whose lease expired after their last allowed attempt."""
    now = utcnow()
    return list(
        session.scalars(
            select(JobRow).where(
                JobRow.state == "running",
                JobRow.lease_expires_at < now,
                JobRow.attempts >= max_attempts,
            )
        )
    )


def heartbeat(*, db: Database, leases: dict[str, str], lease_seconds: float) -> None:
    """Extend the leases this process holds (job_id -> token)."""
    if not leases:
        return
    now = utcnow()
    with db.transaction() as s:
        for job_id, token in list(leases.items()):
            s.execute(
                update(JobRow)
                .where(JobRow.id == job_id, JobRow.lease_token == token, JobRow.state == "running")
                .values(lease_expires_at=now + dt.timedelta(seconds=lease_seconds))
            )


def give_up(*, db: Database, job_id: str, token: str) -> bool:
    """End this holder's lease now (its fit process died): the job is claimable again at
    once — a new attempt — or, after its last attempt, failed as exhausted. False when the
    lease was not this holder's any more."""
    now = utcnow()
    with db.transaction() as s:
        res = s.execute(
            update(JobRow)
            .where(JobRow.id == job_id, JobRow.lease_token == token, JobRow.state == "running")
            .values(lease_expires_at=now - dt.timedelta(seconds=1), updated_at=now)
        )
        return bool(res.rowcount == 1)  # type: ignore[attr-defined]


def report_progress(*, db: Database, job_id: str, token: str, progress: float, stage: str) -> bool:
    """Record progress (0..1) and stage; False when the lease was lost."""
    now = utcnow()
    with db.transaction() as s:
        res = s.execute(
            update(JobRow)
            .where(JobRow.id == job_id, JobRow.lease_token == token, JobRow.state == "running")
            .values(progress=min(max(progress, 0.0), 1.0), stage=stage[:64], updated_at=now)
        )
        return bool(res.rowcount == 1)  # type: ignore[attr-defined]


def finish_job(*, session: Session, job_id: str, token: str | None, state: str) -> bool:
    """Move a running job to succeeded/failed inside the caller's transaction.

    With ``token=None`` the lease is ignored (used to fail exhausted jobs).
    Returns False when this caller no longer holds the job.
    """
    now = utcnow()
    conds = [JobRow.id == job_id, JobRow.state == "running"]
    if token is not None:
        conds.append(JobRow.lease_token == token)
    res = session.execute(
        update(JobRow)
        .where(*conds)
        .values(
            state=state,
            progress=1.0 if state == "succeeded" else JobRow.progress,
            stage=state,
            lease_token=None,
            lease_expires_at=None,
            finished_at=now,
            updated_at=now,
        )
    )
    return bool(res.rowcount == 1)  # type: ignore[attr-defined]


def queue_depth(*, session: Session) -> dict[str, int]:
    """Number of jobs per unfinished state (``queued``, ``running``)."""
    rows = session.execute(
        select(JobRow.state, func.count())
        .where(JobRow.state.in_(("queued", "running")))
        .group_by(JobRow.state)
    ).all()
    out = {"queued": 0, "running": 0}
    out.update({str(k): int(v) for k, v in rows})
    return out
