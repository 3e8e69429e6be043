"""Inspections: upload a scan, read the verdict, list, download the scan, see the overlay.

Lifecycle (DESIGN.md §6, issue 5). Before anything is kept the request is checked:
metadata (422 naming the field), media type (415), size (413), the class revision
(422), and the scan must be readable by ``core.scan.formats.read_scan`` (422 with the
scan-* problem type). Only then the scan is stored content-addressed and, in one
transaction, the scan row, the inspection row and its job row are written. Scans
with at most ``sync_max_points`` points are inspected in this request (201 with
the verdict); larger ones are queued (202 + ``Location`` of the job). An accepted
scan whose inspection fails ends ``rejected`` with its problem document; the scan
is kept.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
from pathlib import PurePath
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Header, Query, Response, status
from fastapi.responses import FileResponse, JSONResponse
from pydantic import ValidationError
from sqlalchemy import select
from sqlalchemy.exc import IntegrityError

from service.api.common import OPERATOR, fetch_page, not_found, problems
from service.api.uploads import RAW_MEDIA_TYPES, UploadDep
from service.deps import CurrentKey, RuntimeDep, SessionDep
from service.figures_adapter import overlay_svg
from service.jobs import queue
from service.jobs.tasks import LeaseLost, run_inspection
from service.problems import ProblemError, problem_for_exception
from service.runtime import Runtime
from service.schemas.inspections import (
    SCAN_FORMATS,
    InspectionMetadata,
    InspectionPublic,
    InspectionsPublic,
)
from service.storage import repo
from service.storage.models import InspectionRow, JobRow, ScanRow, utcnow

__all__ = ["router"]

router = APIRouter(prefix="/inspections", tags=["inspections"])

_META_FIELDS = ("class_revision", "side", "serial", "station", "operator", "format")
_MEDIA = {
    "ply": "application/x-ply",
    "pcd": "application/x-pcd",
    "stl": "model/stl",
    "obj": "model/obj",
}

_UPLOAD_BODY: dict[str, Any] = {
    "required": True,
    "description": "The scan: a multipart form (file part `scan` plus metadata fields) or the raw "
    "file as the body with the metadata as query parameters.",
    "content": {
        "multipart/form-data": {
            "schema": {
                "type": "object",
                "required": ["scan", "class_revision", "side"],
                "properties": {
                    "scan": {
                        "type": "string",
                        "format": "binary",
                        "description": "scan file (ply, pcd, xyz, pts, stl, obj)",
                    },
                    "class_revision": {"type": "string"},
                    "side": {"type": "string", "enum": ["right", "left"]},
                    "serial": {"type": "string"},
                    "station": {"type": "string"},
                    "operator": {"type": "string"},
                    "format": {"type": "string", "enum": list(SCAN_FORMATS)},
                },
            }
        },
        **{m: {"schema": {"type": "string", "format": "binary"}} for m in sorted(RAW_MEDIA_TYPES)},
    },
}


_HDR: dict[str, dict[str, Any]] = {
    "Location": {"description": "/v1/inspections/{id}", "schema": {"type": "string"}},
    "Replayed": {
        "description": "`true` when this answers a retry with the same Idempotency-Key",
        "schema": {"type": "string", "enum": ["true"]},
    },
}


def _representation(rt: Runtime, inspection_id: str) -> InspectionPublic:
    with rt.db.session() as s:
        row = repo.get_inspection(session=s, inspection_id=inspection_id)
        if row is None:
            raise not_found("inspection", inspection_id)
        scan = repo.get_scan(session=s, sha256=row.scan_sha256)
        job = repo.job_for_inspection(session=s, inspection_id=row.id)
        assert scan is not None
        return InspectionPublic.from_rows(row, scan, job)


def _answer(body: InspectionPublic, *, replayed: bool = False) -> JSONResponse:
    final = body.state in ("completed", "rejected")
    headers = {"Location": body.links.self}
    if not final:
        headers["Location"] = f"/v1/jobs/{body.job_id}"
        headers["Content-Location"] = body.links.self
        headers["Retry-After"] = "1"
    if replayed:
        headers["Idempotency-Replayed"] = "true"
    if not final:
        code = status.HTTP_202_ACCEPTED
    elif not replayed or body.synchronous:
        code = status.HTTP_201_CREATED
    else:
        code = status.HTTP_200_OK
    return JSONResponse(body.model_dump(mode="json"), status_code=code, headers=headers)


def _validation(field: str, message: str) -> ProblemError:
    return ProblemError(
        422,
        "validation",
        "Request validation failed",
        f"invalid: {field}",
        errors=[{"field": field, "pointer": f"/{field}", "message": message}],
    )


def _metadata(query: dict[str, str | None], fields: dict[str, str]) -> InspectionMetadata:
    merged: dict[str, Any] = {k: v for k, v in query.items() if v is not None}
    merged.update({k: v for k, v in fields.items() if k != "scan"})
    try:
        return InspectionMetadata(**merged)
    except ValidationError as exc:
        errs = []
        for e in exc.errors():
            f = ".".join(str(p) for p in e["loc"]) or "body"
            errs.append({"field": f, "pointer": "/" + f.replace(".", "/"), "message": e["msg"]})
        names = ", ".join(sorted({e["field"] for e in errs}))
        raise ProblemError(
            422, "validation", "Request validation failed", f"invalid: {names}", errors=errs
        ) from None


def _format(meta: InspectionMetadata, filename: str | None, implied: str | None) -> str:
    if meta.format is not None:
        return meta.format
    if implied is not None:
        return implied
    if filename:
        ext = PurePath(filename).suffix.lower().lstrip(".")
        if ext in SCAN_FORMATS:
            return ext
    raise ProblemError(
        415,
        "unsupported-media-type",
        "Unsupported media type",
        "cannot tell the scan format: give format= (ply, pcd, xyz, pts, stl, obj) or a file name with that extension",
    )


def _fingerprint(sha: str, meta: InspectionMetadata, fmt: str) -> str:
    doc = meta.model_dump() | {"format": fmt, "sha256": sha}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _replay(rt: Runtime, key: str, fingerprint: str) -> JSONResponse | None:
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
    return _answer(_representation(rt, ident), replayed=True)


@router.post(
    "",
    status_code=status.HTTP_201_CREATED,
    response_model=InspectionPublic,
    dependencies=OPERATOR,
    openapi_extra={"requestBody": _UPLOAD_BODY},
    responses={
        **problems(400, 413, 415),
        201: {
            "description": "Inspected in this request (or replayed): `state` completed or rejected",
            "headers": {"Location": _HDR["Location"], "Idempotency-Replayed": _HDR["Replayed"]},
        },
        200: {
            "description": "Idempotent replay of a finished asynchronous inspection",
            "model": InspectionPublic,
            "headers": {"Location": _HDR["Location"], "Idempotency-Replayed": _HDR["Replayed"]},
        },
        202: {
            "description": "Accepted as a job; `Location` is the job status resource",
            "model": InspectionPublic,
            "headers": {
                "Location": {"description": "/v1/jobs/{id}", "schema": {"type": "string"}},
                "Content-Location": {
                    "description": "/v1/inspections/{id}",
                    "schema": {"type": "string"},
                },
                "Retry-After": {
                    "description": "seconds before polling",
                    "schema": {"type": "integer"},
                },
                "Idempotency-Replayed": _HDR["Replayed"],
            },
        },
    },
)
def create_inspection(
    upload: UploadDep,
    rt: RuntimeDep,
    key: CurrentKey,
    class_revision: Annotated[str | None, Query(description="Tolerance-class revision")] = None,
    side: Annotated[Literal["right", "left"] | None, Query(description="Jaw side scanned")] = None,
    serial: Annotated[str | None, Query(description="Serial number of the jaw")] = None,
    station: Annotated[str | None, Query(description="QC station")] = None,
    operator: Annotated[str | None, Query(description="Operator")] = None,
    format: Annotated[
        Literal["ply", "pcd", "xyz", "pts", "stl", "obj"] | None, Query(description="Scan format")
    ] = None,
    idempotency_key: Annotated[
        str | None,
        Header(
            max_length=255,
            description="Retry-safe key: the same key never makes a second inspection",
        ),
    ] = None,
) -> JSONResponse:
    """Upload one scan for inspection against a tolerance class.

    Metadata comes as multipart form fields or query parameters (form wins). Scans with at
    most the synchronous threshold of points are answered 201 with the verdict; larger ones
    202 with `Location: /v1/jobs/{id}`. With `Idempotency-Key`, a retry of the same request
    answers the original inspection (header `Idempotency-Replayed: true`); the same key with
    another scan or metadata answers 422 `idempotency-key-mismatch`.
    """
    from core.scan.formats import read_scan

    query = {"class_revision": class_revision, "side": side, "serial": serial, "station": station,
             "operator": operator, "format": format}  # fmt: skip
    meta = _metadata(query, upload.fields)
    fmt = _format(meta, upload.filename, upload.implied_format)
    temp = upload.temp
    if temp.size == 0:
        raise ProblemError(
            422,
            "scan-format",
            "Scan file cannot be read",
            "the upload is empty",
            error="ScanFormatError",
        )
    fingerprint = _fingerprint(temp.sha256, meta, fmt)
    if (
        idempotency_key is not None
        and (replay := _replay(rt, idempotency_key, fingerprint)) is not None
    ):
        return replay
    with rt.db.session() as s:
        if repo.get_class(session=s, revision=meta.class_revision) is None:
            raise _validation(
                "class_revision", f"no tolerance class with revision {meta.class_revision!r}"
            )
    try:
        cloud = read_scan(temp.path, fmt)
    except Exception as exc:
        err = problem_for_exception(exc)
        if err.detail and upload.filename:
            err.detail = err.detail.replace(temp.path.name, upload.filename)
        elif err.detail:
            err.detail = err.detail.replace(temp.path.name, "upload")
        raise err from None
    n = cloud.n_points
    synchronous = n <= rt.settings.sync_max_points
    token = repo.new_id() if synchronous else None
    _, blob_created = rt.blobs.commit(temp)
    now = utcnow()
    inspection_id = repo.new_id()
    fields: dict[str, Any] = dict(
        id=inspection_id,
        class_revision=meta.class_revision,
        side=meta.side,
        serial=meta.serial,
        station=meta.station,
        operator=meta.operator,
        scan_sha256=temp.sha256,
        filename=(PurePath(upload.filename).name[:255] if upload.filename else None),
        state="running" if synchronous else "queued",
        idempotency_key=idempotency_key,
        fingerprint=fingerprint,
        synchronous=synchronous,
        api_key_id=key.id,
        created_at=now,
        updated_at=now,
    )
    for attempt in (1, 2):  # a concurrent upload of the same bytes may insert the scan row first
        try:
            job_id = _insert(rt, InspectionRow(**fields), temp.sha256, temp.size, fmt, n, token)
            break
        except Exception as exc:
            if isinstance(exc, IntegrityError):
                if idempotency_key is not None:
                    replay = _replay(rt, idempotency_key, fingerprint)
                    if replay is not None:
                        return replay
                if attempt == 1:
                    continue
            if blob_created:
                with rt.db.session() as s:
                    if repo.get_scan(session=s, sha256=temp.sha256) is None:
                        rt.blobs.discard(temp.sha256)
            raise
    if not synchronous:
        rt.dispatch(job_id)
        return _answer(_representation(rt, inspection_id))
    rt.leases.hold(job_id, token)  # type: ignore[arg-type]
    try:
        run_inspection(
            db=rt.db,
            blobs=rt.blobs,
            claim=queue.Claim(job_id, token, 1),  # type: ignore[arg-type]
            metrics=rt.metrics,
            cloud=cloud,
        )
    except LeaseLost:
        pass  # another worker owns it now: answer with the current (running) state
    finally:
        rt.leases.release(job_id)
    return _answer(_representation(rt, inspection_id))


def _insert(
    rt: Runtime, row: InspectionRow, sha: str, size: int, fmt: str, n: int, token: str | None
) -> str:
    """Scan row (shared by identical content), inspection row and job row: one transaction."""
    with rt.db.transaction() as s:
        repo.add_scan(session=s, sha256=sha, size=size, fmt=fmt, n_points=n)
        s.add(row)
        s.flush()
        job = queue.create_job(
            session=s,
            kind="inspection",
            inspection_id=row.id,
            running_token=token,
            lease_seconds=rt.settings.job_lease_seconds,
        )
        return job.id


@router.get("", response_model=InspectionsPublic, dependencies=OPERATOR, responses=problems())
def list_inspections(
    session: SessionDep,
    class_revision: str | None = None,
    serial: str | None = None,
    station: str | None = None,
    verdict: Literal["pass", "fail", "inconclusive"] | None = None,
    state: Literal["queued", "running", "completed", "rejected"] | None = None,
    created_after: Annotated[
        dt.datetime | None, Query(description="Inclusive, ISO 8601 (UTC if no offset)")
    ] = None,
    created_before: Annotated[
        dt.datetime | None, Query(description="Exclusive, ISO 8601 (UTC if no offset)")
    ] = None,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> InspectionsPublic:
    """Inspections, newest first, filtered; follow `next_cursor` for the next page."""

    def utc(t: dt.datetime | None) -> dt.datetime | None:
        return None if t is None else (t.replace(tzinfo=dt.UTC) if t.tzinfo is None else t)

    page = fetch_page(
        lambda: repo.list_inspections(
            session=session,
            class_revision=class_revision,
            serial=serial,
            station=station,
            verdict=verdict,
            state=state,
            created_after=utc(created_after),
            created_before=utc(created_before),
            cursor=cursor,
            limit=limit,
        )
    )
    scans = {
        r.sha256: r
        for r in session.scalars(
            select(ScanRow).where(ScanRow.sha256.in_({i.scan_sha256 for i in page.items}))
        )
    }
    jobs = {
        r.inspection_id: r
        for r in session.scalars(
            select(JobRow).where(JobRow.inspection_id.in_([i.id for i in page.items]))
        )
    }
    data = [InspectionPublic.from_rows(r, scans[r.scan_sha256], jobs.get(r.id)) for r in page.items]
    return InspectionsPublic(data=data, count=page.count, next_cursor=page.next_cursor)


@router.get(
    "/{inspection_id}",
    response_model=InspectionPublic,
    dependencies=OPERATOR,
    responses=problems(404),
)
def get_inspection(inspection_id: str, rt: RuntimeDep) -> InspectionPublic:
    return _representation(rt, inspection_id)


@router.get(
    "/{inspection_id}/scan",
    response_class=FileResponse,
    dependencies=OPERATOR,
    responses={
        **problems(404),
        200: {
            "content": {"application/octet-stream": {}},
            "description": "The raw scan as uploaded",
        },
    },
)
def download_scan(inspection_id: str, rt: RuntimeDep) -> FileResponse:
    """The stored raw scan, byte for byte as uploaded (`Digest`-style sha256 in `ETag`)."""
    body = _representation(rt, inspection_id)
    path = rt.blobs.path_for(body.scan.sha256)
    name = f"{body.serial or body.id}.{body.scan.format}".replace("/", "_").replace('"', "_")
    return FileResponse(
        path,
        media_type=_MEDIA.get(body.scan.format, "application/octet-stream"),
        filename=name,
        headers={"ETag": f'"{body.scan.sha256}"'},
    )


@router.get(
    "/{inspection_id}/overlay.svg",
    response_class=Response,
    dependencies=OPERATOR,
    responses={
        **problems(404, 409),
        200: {"content": {"image/svg+xml": {}}, "description": "Overlay picture"},
    },
)
def get_overlay(inspection_id: str, rt: RuntimeDep) -> Response:
    """The measured jaw profile over J_min/J_max with the verdict (409 until completed)."""
    with rt.db.session() as s:
        row = repo.get_inspection(session=s, inspection_id=inspection_id)
        if row is None:
            raise not_found("inspection", inspection_id)
        if row.state != "completed" or row.overlay is None:
            raise ProblemError(
                409,
                "inspection-not-completed",
                "No overlay",
                f"the inspection is {row.state}; no overlay exists",
            )
        data, result = row.overlay, row.result
    return Response(overlay_svg(inspection_id, data, result), media_type="image/svg+xml")
