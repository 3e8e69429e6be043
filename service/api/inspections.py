"""Inspections: upload a scan, read the verdict, list, download the scan, see the overlay.

HTTP only: the metadata (multipart fields or query parameters) and the scan format are
parsed here, :func:`service.inspections.accept_scan` does the rest (DESIGN.md §6, issue 5)
and the answer's status and headers are chosen here. Small scans are answered 201 with the
verdict, larger ones 202 with ``Location`` of the job; reads take the request session
(``SessionDep``, see service/deps.py).
"""

from __future__ import annotations

import datetime as dt
from typing import Annotated, Any, get_args

from fastapi import APIRouter, Header, Query, Request, Response, status
from fastapi.responses import FileResponse, JSONResponse
from pydantic import ValidationError

from core.scan.formats import SCAN_FORMATS as REGISTRY
from core.scan.formats import format_for_path, format_names, raw_media_types
from service import inspections
from service.api.common import OPERATOR, fetch_page, not_found, problems
from service.api.downloads import download, download_content
from service.api.uploads import UploadDep
from service.deps import BlobStoreDep, CurrentKey, RuntimeDep, SessionDep, run_read
from service.figures_adapter import overlay_svg
from service.problems import ProblemError
from service.schemas.inspections import (
    AlignmentMode,
    InspectionMetadata,
    InspectionPublic,
    InspectionsPublic,
    InspectionState,
    InspectionVerdict,
    ScanFormatName,
    Side,
)
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/inspections", tags=["inspections"])

_META_FIELDS = (
    "class_revision", "side", "serial", "station", "operator", "lot", "format", "scan_index",
    "alignment",
)  # fmt: skip
#: format name -> media type of the scan download (the registry's first one; else octet-stream)
_MEDIA = {f.name: f.media_types[0] for f in REGISTRY if f.media_types}

#: The published request body. Raw bodies are published as application/octet-stream only, so
#: that code generators (openapi-python-client) accept the operation; the server accepts every
#: raw media type of the scan-format registry, listed in ``x-jawqc-raw-media-types`` and the
#: description (issue 14: wire-compatible, docs/api.md).
_UPLOAD_BODY: dict[str, Any] = {
    "required": True,
    "description": "The scan: a multipart form (file part `scan` plus metadata fields) or the raw "
    "file as the body with the metadata as query parameters. A raw body may be sent as "
    "`application/octet-stream` or as any of "
    + ", ".join(f"`{m}`" for m in sorted(raw_media_types()) if m != "application/octet-stream")
    + " (`x-jawqc-raw-media-types`); the format then comes from `format`, the media type or the "
    "file name.",
    "x-jawqc-raw-media-types": sorted(raw_media_types()),
    "content": {
        "multipart/form-data": {
            "schema": {
                "type": "object",
                "required": ["scan", "class_revision", "side"],
                "properties": {
                    "scan": {
                        "type": "string",
                        "format": "binary",
                        "description": f"scan file ({', '.join(format_names())})",
                    },
                    "class_revision": {"type": "string"},
                    "side": {"type": "string", "enum": ["right", "left"]},
                    "serial": {"type": "string"},
                    "station": {"type": "string"},
                    "operator": {"type": "string"},
                    "lot": {"type": "string"},
                    "format": {"type": "string", "enum": list(format_names())},
                    "scan_index": {"type": "integer", "minimum": 0, "maximum": 1_000_000},
                    "alignment": {"type": "string", "enum": list(get_args(AlignmentMode))},
                },
            }
        },
        "application/octet-stream": {"schema": {"type": "string", "format": "binary"}},
    },
}


_HDR: dict[str, dict[str, Any]] = {
    "Location": {"description": "/v1/inspections/{id}", "schema": {"type": "string"}},
    "Replayed": {
        "description": "`true` when this answers a retry with the same Idempotency-Key",
        "schema": {"type": "string", "enum": ["true"]},
    },
}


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
    named = format_for_path(filename) if filename else None
    if named is not None:
        return named.name
    raise ProblemError(
        415,
        "unsupported-media-type",
        "Unsupported media type",
        f"cannot tell the scan format: give format= ({', '.join(format_names())}) or a file name "
        "with that extension",
    )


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
    side: Annotated[Side | None, Query(description="Jaw side scanned")] = None,
    serial: Annotated[str | None, Query(description="Serial number of the jaw")] = None,
    station: Annotated[str | None, Query(description="QC station")] = None,
    operator: Annotated[str | None, Query(description="Operator")] = None,
    lot: Annotated[str | None, Query(description="Production lot")] = None,
    format: Annotated[ScanFormatName | None, Query(description="Scan format")] = None,
    scan_index: Annotated[
        int | None,
        Query(
            ge=0,
            le=1_000_000,
            description="E57: inspect only this scan (0-based); default all, merged by pose",
        ),
    ] = None,
    alignment: Annotated[
        AlignmentMode | None,
        Query(description="datum (default: datum faces, then the fallbacks), best-fit or fixture"),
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
    query = {"class_revision": class_revision, "side": side, "serial": serial, "station": station,
             "operator": operator, "lot": lot, "format": format,
             "scan_index": None if scan_index is None else str(scan_index),
             "alignment": alignment}  # fmt: skip
    meta = _metadata(query, upload.fields)
    fmt = _format(meta, upload.filename, upload.implied_format)
    done = inspections.accept_scan(
        rt=rt,
        scan=upload.temp,
        filename=upload.filename,
        meta=meta,
        fmt=fmt,
        idempotency_key=idempotency_key,
        api_key_id=key.id,
    )
    return _answer(done.inspection, replayed=done.replayed)


@router.get("", response_model=InspectionsPublic, dependencies=OPERATOR, responses=problems())
def list_inspections(
    session: SessionDep,
    class_revision: str | None = None,
    serial: str | None = None,
    station: str | None = None,
    lot: str | None = None,
    verdict: InspectionVerdict | None = None,
    state: InspectionState | None = None,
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
            lot=lot,
            verdict=verdict,
            state=state,
            created_after=utc(created_after),
            created_before=utc(created_before),
            cursor=cursor,
            limit=limit,
        )
    )
    data = inspections.public_inspections(session=session, rows=page.items)
    return InspectionsPublic(data=data, count=page.count, next_cursor=page.next_cursor)


@router.get(
    "/{inspection_id}",
    response_model=InspectionPublic,
    dependencies=OPERATOR,
    responses=problems(404),
)
async def get_inspection(inspection_id: str, session: SessionDep, rt: RuntimeDep) -> Response:
    # encoded once by pydantic-core: returning the model would have FastAPI validate it
    # against the response model again and encode it through jsonable_encoder (the same JSON);
    # async, with the read inline on SQLite (deps.run_read): no worker-thread hop per request
    # (docs/benchmarks.md, "reading one inspection": the profiles)
    body = await run_read(rt, _encoded, session, inspection_id)
    return Response(body, media_type="application/json")


def _encoded(session: SessionDep, inspection_id: str) -> str:
    return _found(session, inspection_id).model_dump_json(by_alias=True)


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
def download_scan(inspection_id: str, session: SessionDep, blobs: BlobStoreDep) -> FileResponse:
    """The stored raw scan, byte for byte as uploaded (`Digest`-style sha256 in `ETag`)."""
    body = _found(session, inspection_id)
    path = blobs.path_for(body.scan.sha256)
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
        **download_content("image/svg+xml", "Overlay picture"),
    },
)
def get_overlay(inspection_id: str, request: Request, session: SessionDep) -> Response:
    """The measured jaw profile over J_min/J_max with the verdict (409 until completed)."""
    data, result = inspections.overlay_inputs(session=session, inspection_id=inspection_id)
    session.close()  # drawing is CPU work: no transaction stays open meanwhile
    return download(request, overlay_svg(inspection_id, data, result), "image/svg+xml")


def _found(session: SessionDep, inspection_id: str) -> InspectionPublic:
    body = inspections.find_inspection(session=session, inspection_id=inspection_id)
    if body is None:
        raise not_found("inspection", inspection_id)
    return body
