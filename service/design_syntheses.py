"""Use cases of J_max synthesis (issue 15): ``POST /v1/design-syntheses`` and its job.

A request names a catalogue part (404 when unknown) and carries the part document (the design
JSON without ``jaws``; 422 ``design-invalid`` naming the field when malformed). Parts with at most
``synthesis_sync_max_vertices`` vertices are synthesized in the request: the answer is 201 with
the design and its class summary, and nothing is kept but the synthesis row (and the design,
``store: true``); a part with no admissible jaw is a 422 ``no-admissible-jaw`` problem naming the
requirement that cannot be met (nothing kept). Larger parts are queued: the synthesis row and its
job row (kind ``design-synthesis``) are written in one transaction and the answer is 202 with the
resource to poll; the job runs :func:`run_synthesis_job` in the same pool, fit process or Celery
worker as inspections (``service.jobs.tasks.run_inspection`` hands it over by kind) and writes the
outcome, the job's final state and the stored design (``store``) in one transaction.
"""

from __future__ import annotations

import logging
import time
import uuid
from dataclasses import dataclass
from typing import Any

from sqlalchemy.orm import Session

from service.catalog import register_design
from service.jobs import queue
from service.jobs.tasks import LeaseLost, Outcome, jsonable
from service.problems import ProblemError, not_found, problem_for_exception
from service.runtime import Runtime
from service.schemas.syntheses import DesignSynthesisPublic
from service.storage import repo
from service.storage.db import Database
from service.storage.faults import DatabaseMissing, StorageFault
from service.storage.models import DesignSynthesisRow, JobRow, utcnow

__all__ = [
    "SYNTHESIS_JOB_KIND",
    "Started",
    "find_synthesis",
    "run_synthesis_job",
    "start_synthesis",
]

SYNTHESIS_JOB_KIND = "design-synthesis"
_log = logging.getLogger("jawqc.jobs")


@dataclass(frozen=True, slots=True)
class Started:
    """The synthesis as it stands after the request: completed (201) or queued (202)."""

    synthesis: DesignSynthesisPublic
    queued: bool


def _no_jaw(result: dict[str, Any]) -> ProblemError:
    f = result.get("failure") or {}
    return ProblemError(
        422,
        "no-admissible-jaw",
        "No admissible jaw for this part",
        f"{f.get('requirement')}: {f.get('reason')}",
        requirement=f.get("requirement"),
        reason=f.get("reason"),
        codes=f.get("codes") or {},
        validation=f.get("validation") or [],
    )


def _run(part_document: dict[str, Any]) -> dict[str, Any]:
    """The synthesis document (DesignError when the part document is malformed)."""
    from core.mechanics.synthesis import synthesize_jaws

    doc: dict[str, Any] = jsonable(synthesize_jaws(part_document).to_dict())
    return doc


def _design_name(name: str | None) -> str:
    return name or "J_max (synthesized)"


def _store(*, session: Session, row: DesignSynthesisRow, result: dict[str, Any]) -> None:
    if row.store and result.get("found") and result.get("design") is not None:
        design, _ = register_design(
            session=session, part_id=row.part_id, name=row.name, doc=result["design"]
        )
        row.design_id = design.id


def start_synthesis(
    *,
    rt: Runtime,
    part_id: str,
    part: dict[str, Any],
    store: bool,
    name: str | None,
) -> Started:
    """Synthesize now (small parts) or queue a job (large ones); see the module docstring."""
    from core.mechanics.synthesis import parse_part_document

    parsed, _, _ = parse_part_document(part)  # 422 design-invalid before anything is kept
    n = int(parsed.vertices.shape[0])
    db = rt.db
    with db.session() as s:
        if repo.get_part(session=s, part_id=part_id) is None:
            raise not_found("part", part_id)
    now = utcnow()
    row_id = str(uuid.uuid4())
    if n > rt.settings.synthesis_sync_max_vertices:
        with db.transaction() as s:
            job = queue.create_job(session=s, kind=SYNTHESIS_JOB_KIND, inspection_id=None)
            row = DesignSynthesisRow(
                id=row_id,
                part_id=part_id,
                name=_design_name(name),
                part_document=part,
                store=store,
                state="queued",
                job_id=job.id,
                created_at=now,
            )
            s.add(row)
            s.flush()
            public = DesignSynthesisPublic.from_row(row, job.state)
            job_id = job.id
        rt.dispatch(job_id)
        return Started(public, True)
    result = _run(part)
    if not result.get("found"):
        raise _no_jaw(result)
    with db.transaction() as s:
        if repo.get_part(session=s, part_id=part_id) is None:  # deleted meanwhile
            raise not_found("part", part_id)
        row = DesignSynthesisRow(
            id=row_id,
            part_id=part_id,
            name=_design_name(name),
            part_document=part,
            store=store,
            state="completed",
            result=result,
            created_at=now,
            completed_at=utcnow(),
        )
        s.add(row)
        _store(session=s, row=row, result=result)
        s.flush()
        return Started(DesignSynthesisPublic.from_row(row), False)


def find_synthesis(*, session: Session, synthesis_id: str) -> DesignSynthesisPublic | None:
    """The public representation of one synthesis (with its job's state), or None."""
    row = session.get(DesignSynthesisRow, synthesis_id)
    if row is None:
        return None
    job = session.get(JobRow, row.job_id) if row.job_id else None
    return DesignSynthesisPublic.from_row(row, None if job is None else job.state)


def run_synthesis_job(*, db: Database, claim: queue.Claim) -> Outcome:
    """Run a claimed ``design-synthesis`` job to its final state (one transaction at the end)."""
    with db.session() as s:
        row = repo.synthesis_for_job(session=s, job_id=claim.job_id)
        if row is None:
            raise LeaseLost(claim.job_id)
        synthesis_id, part_document = row.id, dict(row.part_document)
    queue.report_progress(
        db=db, job_id=claim.job_id, token=claim.token, progress=0.05, stage="synthesizing"
    )
    t0 = time.perf_counter()
    result: dict[str, Any] | None = None
    problem: dict[str, Any] | None = None
    try:
        result = _run(part_document)
        if not result.get("found"):
            problem = _no_jaw(result).to_dict(f"/v1/design-syntheses/{synthesis_id}")
    except (LeaseLost, DatabaseMissing):
        raise
    except Exception as exc:
        err = problem_for_exception(exc)
        if err.status >= 500:
            _log.exception("synthesis failed unexpectedly", extra={"synthesis_id": synthesis_id})
        problem = err.to_dict(instance=f"/v1/design-syntheses/{synthesis_id}")
    seconds = time.perf_counter() - t0
    state = "completed" if problem is None else "failed"
    try:
        with db.transaction() as s:
            if not queue.finish_job(
                session=s,
                job_id=claim.job_id,
                token=claim.token,
                state="succeeded" if problem is None else "failed",
            ):
                raise LeaseLost(claim.job_id)
            row = s.get(DesignSynthesisRow, synthesis_id)
            assert row is not None
            row.state = state
            row.result = result
            row.problem = problem
            row.completed_at = utcnow()
            if result is not None and problem is None:
                _store(session=s, row=row, result=result)
    except DatabaseMissing:
        raise
    except StorageFault as fault:
        from service.jobs.tasks import JobDeferred

        raise JobDeferred(f"{claim.job_id}: {fault}") from fault
    _log.info(
        "design synthesis finished",
        extra={"synthesis_id": synthesis_id, "state": state, "seconds": round(seconds, 3)},
    )
    return Outcome(
        state=state, verdict=None, problem=problem, fit_seconds=seconds, kind=SYNTHESIS_JOB_KIND
    )
