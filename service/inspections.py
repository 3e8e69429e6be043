"""Inspection use cases: accept an uploaded scan and inspect it; read inspections back.

Lifecycle (DESIGN.md §6, issue 5). Before anything is kept the upload is checked: the
router has parsed the metadata (422 naming the field) and the format (415), the size cap
held while the body was received (413); here the class revision must exist (422) and the
scan's points are counted from its header or in one streaming pass
(``core.scan.formats.count_points``, memory independent of the file's size): a malformed
header is a 422 with the scan-* problem type, more than ``max_points`` points a 413. Scans
with at most ``sync_max_points`` points are then read whole (``read_scan``: 422 when they do
not read); larger ones are never parsed in the request, only in the fit process. Only then the
scan is stored content-addressed and, in one transaction, the scan row, the inspection row and
its job row are written. Scans that were read are inspected in this request (the answer
carries the verdict) unless ``allow_sync`` is off; the others are queued for the job pool. An
accepted scan whose inspection fails ends ``rejected`` with its problem document; the scan is
kept.

Sessions follow the rule of :mod:`service.deps`: the read functions take the caller's
``session``; :func:`accept_scan` opens its own short sessions and write transactions.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import PurePath
from typing import TYPE_CHECKING, Any

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service import stations
from service.jobs import queue
from service.jobs.tasks import LeaseLost, run_inspection
from service.problems import ProblemError, not_found, problem_for_exception
from service.runtime import Runtime
from service.schemas.inspections import InspectionMetadata, InspectionPublic
from service.storage import repo
from service.storage.blobs import TempUpload
from service.storage.models import InspectionRow

if TYPE_CHECKING:
    from core.scan.formats import ScanCloud

__all__ = [
    "Accepted",
    "accept_scan",
    "find_inspection",
    "overlay_inputs",
    "public_inspections",
    "require_class",
]


@dataclass(frozen=True, slots=True)
class Accepted:
    """What an upload led to: the inspection as it stands now, and whether the upload was a
    retry answered with the inspection an earlier request with its Idempotency-Key made."""

    inspection: InspectionPublic
    replayed: bool


# --- reads (the caller's session) -------------------------------------------------------------


def find_inspection(*, session: Session, inspection_id: str) -> InspectionPublic | None:
    """The public representation of one inspection (with its scan and job), or None (one
    query: :func:`service.storage.repo.inspection_view`)."""
    found = repo.inspection_view(session=session, inspection_id=inspection_id)
    return None if found is None else InspectionPublic.from_rows(*found)


def public_inspections(
    *, session: Session, rows: Sequence[InspectionRow]
) -> list[InspectionPublic]:
    """The public representations of a page of inspection rows (two queries, not 2 per row)."""
    scans = repo.scans_by_digest(session=session, sha256s={r.scan_sha256 for r in rows})
    jobs = repo.jobs_for_inspections(session=session, inspection_ids=[r.id for r in rows])
    return [InspectionPublic.from_rows(r, scans[r.scan_sha256], jobs.get(r.id)) for r in rows]


def overlay_inputs(
    *, session: Session, inspection_id: str
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """The stored overlay data and result of a completed inspection (404, or 409 until then)."""
    row = repo.get_inspection(session=session, inspection_id=inspection_id)
    if row is None:
        raise not_found("inspection", inspection_id)
    if row.state != "completed" or row.overlay is None:
        raise ProblemError(
            409,
            "inspection-not-completed",
            "No overlay",
            f"the inspection is {row.state}; no overlay exists",
        )
    return row.overlay, row.result


# --- accepting a scan (own sessions and transactions) -----------------------------------------


def accept_scan(
    *,
    rt: Runtime,
    scan: TempUpload,
    filename: str | None,
    meta: InspectionMetadata,
    fmt: str,
    idempotency_key: str | None,
    api_key_id: str | None,
    allow_sync: bool = True,
) -> Accepted:
    """Check, store and inspect (now or as a job) one uploaded scan; see the module docstring.

    ``allow_sync=False`` always queues the inspection as a job (the items of a batch, which
    answers at once and is inspected by the pool).

    ``scan`` is the spooled upload, ``fmt`` its format name (``core.scan.formats``), ``meta`` the
    validated metadata. With ``idempotency_key`` a retry of the same request answers the first
    inspection (``replayed``), the same key with another scan or metadata is a 422
    ``idempotency-key-mismatch``. The upload of a station-bound key (``api_key_id``) is that
    station's; naming another station is a 422 (:func:`service.stations.attributed_station`).
    """
    if scan.size == 0:
        raise ProblemError(
            422,
            "scan-format",
            "Scan file cannot be read",
            "the upload is empty",
            error="ScanFormatError",
        )
    meta = _attribute_station(rt, meta, api_key_id)
    fingerprint = _fingerprint(scan.sha256, meta, fmt)
    if idempotency_key is not None:
        replay = _replay(rt, idempotency_key, fingerprint)
        if replay is not None:
            return replay
    require_class(rt, meta.class_revision)
    if meta.alignment == "fixture":
        _require_fixture(rt, meta.station)
    n_points = _count(rt, scan, fmt, filename, meta.scan_index)
    cloud = (
        _read(scan, fmt, filename, meta.scan_index)
        if n_points <= rt.settings.sync_max_points
        else None
    )
    if cloud is not None:
        n_points = cloud.n_points  # (a mesh: the points sampled from it)
    small = cloud is not None and cloud.n_points <= rt.settings.sync_max_points
    token = repo.new_id() if allow_sync and small else None
    inspection_id = repo.new_id()
    _, blob_created = rt.blobs.commit(scan)
    try:
        job_id = _insert_rows(
            rt,
            inspection_id=inspection_id,
            meta=meta,
            scan=scan,
            filename=filename,
            fmt=fmt,
            n_points=n_points,
            token=token,
            idempotency_key=idempotency_key,
            fingerprint=fingerprint,
            api_key_id=api_key_id,
        )
    except Exception:
        if blob_created:
            _discard_unreferenced(rt, scan.sha256)
        raise
    if job_id is None:  # a concurrent request with this Idempotency-Key was first
        if blob_created:
            _discard_unreferenced(rt, scan.sha256)
        assert idempotency_key is not None
        replay = _replay(rt, idempotency_key, fingerprint)
        assert replay is not None
        return replay
    if token is None:
        rt.dispatch(job_id)
    else:
        assert cloud is not None  # (a token only for a scan read here)
        _inspect_now(rt, job_id, token, cloud)
    return Accepted(inspection=_public(rt, inspection_id), replayed=False)


def _fingerprint(sha: str, meta: InspectionMetadata, fmt: str) -> str:
    """What makes two uploads the same request (scan content, metadata, format)."""
    # (lot is left out when absent: requests from before the lot existed keep their print)
    # (and scan_index: an upload that selects no scan keeps the print it had before E57;
    # alignment likewise: one that names none keeps its print from before the field)
    absent = {k for k in ("lot", "scan_index", "alignment") if getattr(meta, k) is None}
    doc = meta.model_dump(exclude=absent or None)
    doc |= {"format": fmt, "sha256": sha}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _attribute_station(
    rt: Runtime, meta: InspectionMetadata, api_key_id: str | None
) -> InspectionMetadata:
    """The metadata with the station of a station-bound key (422 when it names another)."""
    with rt.db.session() as s:
        station = stations.attributed_station(session=s, api_key_id=api_key_id, named=meta.station)
    return meta if station == meta.station else meta.model_copy(update={"station": station})


def _public(rt: Runtime, inspection_id: str) -> InspectionPublic:
    with rt.db.session() as s:
        body = find_inspection(session=s, inspection_id=inspection_id)
    if body is None:
        raise not_found("inspection", inspection_id)
    return body


def _replay(rt: Runtime, key: str, fingerprint: str) -> Accepted | None:
    """The earlier inspection made with this Idempotency-Key, or None when there is none."""
    with rt.db.session() as s:
        row = repo.find_inspection_by_key(session=s, idempotency_key=key)
        if row is None:
            return None
        if row.fingerprint != fingerprint:
            raise ProblemError(
                422,
                "idempotency-key-mismatch",
                "Idempotency-Key reused with a different request",
                "this Idempotency-Key was used for another scan or other metadata",
                inspection=f"/v1/inspections/{row.id}",
            )
        ident = row.id
    return Accepted(inspection=_public(rt, ident), replayed=True)


def require_class(rt: Runtime, revision: str) -> None:
    """422 on ``class_revision`` unless a tolerance class with that revision is stored."""
    with rt.db.session() as s:
        found = repo.get_class(session=s, revision=revision) is not None
    if not found:
        raise ProblemError(
            422,
            "validation",
            "Request validation failed",
            "invalid: class_revision",
            errors=[
                {
                    "field": "class_revision",
                    "pointer": "/class_revision",
                    "message": f"no tolerance class with revision {revision!r}",
                }
            ],
        )


def _require_fixture(rt: Runtime, station: str | None) -> None:
    """alignment=fixture: the station's fixture frame must exist (else 422, nothing stored)."""
    with rt.db.session() as s:
        scanner = stations.scanner_of(session=s, station=station)
    if scanner is None or scanner.fixture is None:
        raise stations.fixture_missing(station)


def _count(
    rt: Runtime, scan: TempUpload, fmt: str, filename: str | None, scan_index: int | None
) -> int:
    """The scan's point count (header or one streaming pass): 422 when the header is
    malformed, 413 above ``max_points``."""
    from core.scan.formats import count_points

    try:
        n = count_points(scan.path, fmt, scan_index=scan_index)
    except Exception as exc:
        raise _scan_problem(exc, scan, filename) from None
    limit = rt.settings.max_points
    if n > limit:
        raise ProblemError(
            413,
            "payload-too-large",
            "Payload too large",
            f"the scan holds {n} points; at most {limit} are accepted (JAWQC_MAX_POINTS)",
            points=n,
            limit=limit,
        )
    return n


def _read(scan: TempUpload, fmt: str, filename: str | None, scan_index: int | None) -> ScanCloud:
    """The scan's points, or its problem (naming the upload, never the temp file)."""
    from core.scan.formats import read_scan

    try:
        return read_scan(scan.path, fmt, scan_index=scan_index)
    except Exception as exc:
        raise _scan_problem(exc, scan, filename) from None


def _scan_problem(exc: Exception, scan: TempUpload, filename: str | None) -> ProblemError:
    err = problem_for_exception(exc)
    if err.detail:
        err.detail = err.detail.replace(scan.path.name, filename or "upload")
    return err


def _insert_rows(
    rt: Runtime,
    *,
    inspection_id: str,
    meta: InspectionMetadata,
    scan: TempUpload,
    filename: str | None,
    fmt: str,
    n_points: int,
    token: str | None,
    idempotency_key: str | None,
    fingerprint: str,
    api_key_id: str | None,
) -> str | None:
    """Scan row (shared by identical content), inspection row and job row in one transaction.

    Returns the job id, or None when a concurrent request with the same Idempotency-Key
    inserted its inspection first. A concurrent upload of the same bytes may insert the
    scan row first: that race is retried once.
    """
    for attempt in (1, 2):
        try:
            with rt.db.transaction() as s:
                repo.add_scan(session=s, sha256=scan.sha256, size=scan.size, fmt=fmt,
                              n_points=n_points)  # fmt: skip
                repo.add_inspection(
                    session=s,
                    inspection_id=inspection_id,
                    class_revision=meta.class_revision,
                    side=meta.side,
                    serial=meta.serial,
                    station=meta.station,
                    operator=meta.operator,
                    lot=meta.lot,
                    scan_index=meta.scan_index,
                    alignment=meta.alignment,
                    scan_sha256=scan.sha256,
                    filename=PurePath(filename).name[:255] if filename else None,
                    state="queued" if token is None else "running",
                    idempotency_key=idempotency_key,
                    fingerprint=fingerprint,
                    synchronous=token is not None,
                    api_key_id=api_key_id,
                )
                job = queue.create_job(
                    session=s,
                    kind="inspection",
                    inspection_id=inspection_id,
                    running_token=token,
                    lease_seconds=rt.settings.job_lease_seconds,
                )
                return job.id
        except IntegrityError:
            if idempotency_key is not None and _key_taken(rt, idempotency_key):
                return None
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def _key_taken(rt: Runtime, key: str) -> bool:
    with rt.db.session() as s:
        return repo.find_inspection_by_key(session=s, idempotency_key=key) is not None


def _discard_unreferenced(rt: Runtime, sha256: str) -> None:
    """Remove the blob this request created unless a scan row now refers to it."""
    with rt.db.session() as s:
        referenced = repo.get_scan(session=s, sha256=sha256) is not None
    if not referenced:
        rt.blobs.discard(sha256)


def _inspect_now(rt: Runtime, job_id: str, token: str, cloud: ScanCloud) -> None:
    """Run the job this request created (it holds the lease) on the cloud already read."""
    rt.leases.hold(job_id, token)
    try:
        run_inspection(
            db=rt.db,
            blobs=rt.blobs,
            claim=queue.Claim(job_id=job_id, token=token, attempt=1),
            metrics=rt.metrics,
            cloud=cloud,
        )
    except LeaseLost:
        pass  # another worker owns it now: answer with the current (running) state
    finally:
        rt.leases.release(job_id)
