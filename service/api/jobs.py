"""Job status resources (progress of asynchronous inspections)."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query

from service.api.common import OPERATOR, not_found, problems
from service.deps import SessionDep
from service.schemas.inspections import JobPublic
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/jobs", tags=["jobs"], dependencies=OPERATOR)


@router.get("/{job_id}", response_model=JobPublic, responses=problems(404))
def get_job(job_id: str, session: SessionDep) -> JobPublic:
    """State and progress (0..1, with the current stage) of a job; `links.inspection` has the result."""
    row = repo.get_job(session=session, job_id=job_id)
    if row is None:
        raise not_found("job", job_id)
    return JobPublic.from_row(row)


@router.get("", response_model=list[JobPublic], responses=problems())
def list_jobs(
    session: SessionDep,
    state: Literal["queued", "running", "succeeded", "failed"] | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> list[JobPublic]:
    """Most recent jobs, optionally by state (the queue: `state=queued`)."""
    return [
        JobPublic.from_row(r) for r in repo.list_jobs(session=session, state=state, limit=limit)
    ]
