"""Task bodies, independent of the runner (in-process pool today, Celery later).

A runner claims a job (service.jobs.queue) and calls :func:`run_inspection` with
the claim; the function opens its own sessions (never a request's), runs
``core.scan.pipeline.inspect_scan`` on the stored scan, and writes the outcome of the
inspection *and* of its job in one transaction, guarded by the lease token.
A core error ends the inspection ``rejected`` with its problem document; the
scan stays stored. A storage fault (full disk, locked or missing database) is no verdict on
the scan: a progress report that cannot be written is skipped, and when the outcome cannot
be written the runner stops with :class:`JobDeferred` — the job stays ``running`` under a
lease that nobody renews, so it is claimed again (a new attempt) once the lease expires. A
database that is gone (``DatabaseMissing``) is raised as it is: there is nothing to resume.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

from service.batch_events import batch_item_finished
from service.jobs.queue import Claim, finish_job, report_progress
from service.metrics import Metrics
from service.problems import problem_for_exception
from service.reports.context import characteristic_records
from service.stations import fixture_missing, scanner_of
from service.storage import repo
from service.storage.blobs import BlobStore
from service.storage.db import Database
from service.storage.faults import DatabaseMissing, StorageFault
from service.storage.models import InspectionRow, JobRow, ScanRow, ToleranceClassRow, utcnow
from service.webhooks.events import inspection_finished

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.formats import ScanCloud
    from core.typed import AlignmentMode

__all__ = [
    "JobDeferred",
    "LeaseLost",
    "Outcome",
    "jsonable",
    "load_class",
    "load_class_doc",
    "record",
    "run_in_child",
    "run_inspection",
]

_log = logging.getLogger("jawqc.jobs")


class LeaseLost(Exception):
    """Another worker holds this job now; stop without writing."""


class JobDeferred(LeaseLost):
    """The outcome could not be written (a storage fault): stop; the job resumes after its
    lease expires. A :class:`LeaseLost` for the callers: this runner no longer finishes it."""


@dataclass(frozen=True, slots=True)
class Outcome:
    """Final state of an inspection job (picklable: it crosses process boundaries)."""

    state: str
    verdict: str | None
    problem: dict[str, Any] | None
    fit_seconds: float
    kind: str = "inspection"


def jsonable(x: Any, ndigits: int | None = None) -> Any:
    """Plain JSON values from core dicts (numpy arrays/scalars, tuples; non-finite -> None);
    floats rounded to ``ndigits`` decimals when given (pictures only, never results)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v, ndigits) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v, ndigits) for v in x]
    if hasattr(x, "tolist"):
        return jsonable(x.tolist(), ndigits)
    if isinstance(x, float):
        if not math.isfinite(x):
            return None
        return x if ndigits is None else round(x, ndigits)
    return x


#: overlay pictures: at most this many profile points, coordinates to 0.1 um (mm, 4 decimals)
OVERLAY_POINTS = 2000
OVERLAY_DIGITS = 4


@lru_cache(maxsize=64)
def _class_from_json(revision: str, doc_json: str) -> ToleranceClass:
    import json

    from core.mechanics.tolerance_class import ToleranceClass

    return ToleranceClass.from_dict(json.loads(doc_json))


def load_class_doc(revision: str, doc: dict[str, Any]) -> ToleranceClass:
    """The core ToleranceClass of a stored class document (cached: revisions are immutable)."""
    import json

    return _class_from_json(revision, json.dumps(doc, sort_keys=True))


def load_class(row: ToleranceClassRow) -> ToleranceClass:
    """The core ToleranceClass of a stored row."""
    return load_class_doc(row.revision, row.document)


def record(metrics: Metrics, outcome: Outcome) -> None:
    """Count a finished inspection in the metrics of the process that serves /metrics."""
    if outcome.kind != "inspection":  # e.g. a design synthesis (service.design_syntheses)
        return
    metrics.fit_seconds.observe(outcome.fit_seconds)
    metrics.inspections.labels(verdict=outcome.verdict or "rejected").inc()


_child_runtime: dict[str, tuple[Database, BlobStore]] = {}


def run_in_child(settings_json: str, claim: Claim) -> Outcome:
    """Entry point in a job worker process: own engine (built once per process), same task body."""
    from service.settings import Settings

    rt = _child_runtime.get(settings_json)
    if rt is None:
        st = Settings.model_validate_json(settings_json)
        rt = (Database.from_settings(st), BlobStore(st.data_dir))
        _child_runtime[settings_json] = rt
    return run_inspection(db=rt[0], blobs=rt[1], claim=claim)


def run_inspection(
    *,
    db: Database,
    blobs: BlobStore,
    claim: Claim,
    metrics: Metrics | None = None,
    cloud: ScanCloud | None = None,
    progress_interval: float = 0.5,
    on_progress: Callable[[float, str], None] | None = None,
) -> Outcome:
    """Run the inspection of a claimed job to its final state (see module docstring)."""
    from core.scan.pipeline import InspectOptions, inspect_scan

    with db.session() as s:
        job = s.get(JobRow, claim.job_id)
        kind = None if job is None else job.kind
    if kind == "design-synthesis":  # the other job kind: service.design_syntheses runs it
        from service.design_syntheses import run_synthesis_job

        return run_synthesis_job(db=db, claim=claim)
    with db.session() as s:
        job = s.get(JobRow, claim.job_id)
        if job is None or job.inspection_id is None:
            raise LeaseLost(claim.job_id)
        insp = s.get(InspectionRow, job.inspection_id)
        assert insp is not None
        crow = s.get(ToleranceClassRow, insp.class_revision)
        srow = s.get(ScanRow, insp.scan_sha256)
        assert crow is not None and srow is not None
        inspection_id, side, sha, fmt = insp.id, insp.side, srow.sha256, srow.format
        scan_index = insp.scan_index
        alignment: AlignmentMode = insp.alignment or "datum"  # type: ignore[assignment]
        station = insp.station
        scanner = scanner_of(session=s, station=station)

    last = [0.0]
    lock = threading.Lock()

    def progress(frac: float, stage: str) -> None:
        if on_progress is not None:
            on_progress(frac, stage)
        now = time.monotonic()
        with lock:
            if now - last[0] < progress_interval:
                return
            last[0] = now
        try:
            held = report_progress(
                db=db, job_id=claim.job_id, token=claim.token, progress=frac, stage=stage
            )
        except StorageFault as fault:  # progress is advisory: the fit goes on
            _log.warning("progress not recorded: %s", fault, extra={"job_id": claim.job_id})
            return
        if not held:
            raise LeaseLost(claim.job_id)

    result_doc: dict[str, Any] | None = None
    overlay: dict[str, Any] | None = None
    verdict: str | None = None
    problem: dict[str, Any] | None = None
    t0 = time.perf_counter()
    try:
        tclass = load_class(crow)
        if cloud is None:
            from core.scan.formats import read_scan

            cloud = read_scan(blobs.path_for(sha), fmt, scan_index=scan_index)
        options = None if alignment == "datum" else InspectOptions(alignment=alignment)
        if scanner is not None:  # a registered station's scanner replaces the class's sigma
            from core.scan.alignment import FixtureFrame

            options = InspectOptions(  # its registration error is its own budget term
                alignment=alignment,
                scanner_sigma=tclass.scanner_sigma if scanner.sigma is None else scanner.sigma,
                registration_error=scanner.registration_error or 0.0,
                # its fixture frame is the datum fallback before the best fit (issue 12)
                fixture=None
                if scanner.fixture is None
                else FixtureFrame.from_dict(scanner.fixture),
            )
        if alignment == "fixture" and (options is None or options.fixture is None):
            raise fixture_missing(station)  # (its fixture was removed since the upload)
        result = inspect_scan(cloud, tclass, side, options=options, progress=progress)
        verdict = str(result.verdict)
        result_doc = jsonable(result.to_dict())
        if scanner is not None and options is not None:
            result_doc["scanner"] = {
                "station": scanner.station,
                "sigma": scanner.sigma,
                "registration_error": scanner.registration_error,
                "sigma_used": options.scanner_sigma,
            }
        overlay = jsonable(result.overlay_data(tclass, max_points=OVERLAY_POINTS), OVERLAY_DIGITS)
    except LeaseLost:
        raise
    except DatabaseMissing:
        raise
    except StorageFault as fault:  # e.g. the stored scan cannot be read now: no verdict
        raise JobDeferred(f"{claim.job_id}: {fault}") from fault
    except Exception as exc:  # every failure of an accepted scan ends 'rejected'
        err = problem_for_exception(exc)
        if err.status >= 500:
            _log.exception("inspection failed unexpectedly", extra={"inspection_id": inspection_id})
        problem = err.to_dict(instance=f"/v1/inspections/{inspection_id}")
    fit_seconds = time.perf_counter() - t0
    state = "completed" if problem is None else "rejected"
    outcome = Outcome(state=state, verdict=verdict, problem=problem, fit_seconds=fit_seconds)

    try:
        with db.transaction() as s:
            if not finish_job(
                session=s,
                job_id=claim.job_id,
                token=claim.token,
                state="succeeded" if problem is None else "failed",
            ):
                raise LeaseLost(claim.job_id)
            insp = s.get(InspectionRow, inspection_id)
            assert insp is not None
            now = utcnow()
            insp.state = state
            insp.verdict = verdict
            insp.result = result_doc
            insp.overlay = overlay
            insp.problem = problem
            insp.fit_seconds = fit_seconds
            insp.completed_at = now
            insp.updated_at = now
            inspection_finished(session=s, inspection=insp)  # its webhook deliveries
            batch_item_finished(session=s, inspection_id=inspection_id)  # batch.completed
            if result_doc is not None:  # the rows SPC reads, in the transaction of the result
                repo.add_characteristics(
                    session=s, inspection_id=inspection_id, rows=characteristic_records(result_doc)
                )
    except DatabaseMissing:
        raise  # nothing to resume: the caller answers database-missing
    except StorageFault as fault:
        _log.warning(
            "inspection outcome not written; the job resumes after its lease: %s",
            fault,
            extra={"inspection_id": inspection_id, "job_id": claim.job_id},
        )
        raise JobDeferred(f"{claim.job_id}: {fault}") from fault
    if metrics is not None:
        record(metrics, outcome)
    _log.info(
        "inspection finished",
        extra={
            "inspection_id": inspection_id,
            "state": state,
            "verdict": verdict,
            "fit_seconds": round(fit_seconds, 4),
        },
    )
    return outcome
