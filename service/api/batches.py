"""Batches: many scans (or one zip) with a manifest in one request; progress; batch reports.

HTTP only: the parts are received by :mod:`service.api.batch_upload`, matched and checked by
:mod:`service.batches` (manifest and archive refusals are 422/413 naming each row or entry,
before anything is kept), which creates one ordinary inspection per item. The answer is 202
with ``Location: /v1/batches/{id}``; poll it for the state, the counts and each item's
inspection link or problem. Reports: ``report.csv|report.pdf|report.json`` (one row per item;
the PDF adds the summary with the yield chart and the failures with thumbnails).
"""

from __future__ import annotations

import contextlib
import datetime as dt
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import APIRouter, Header, Query, Request, Response, status
from fastapi.responses import JSONResponse

from core.scan.formats import format_names
from service import batches
from service.api.batch_upload import BatchUploadDep
from service.api.common import OPERATOR, fetch_page, problems
from service.api.downloads import download, download_content
from service.batch_input import MANIFEST_COLUMNS
from service.batch_report import batch_report
from service.deps import CurrentKey, RuntimeDep, SessionDep
from service.problems import ProblemError
from service.reports.batch_report import BATCH_REPORT_FORMATS, BatchReportFormat
from service.schemas.batches import BatchesPublic, BatchPublic
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/batches", tags=["batches"])

_BODY: dict[str, Any] = {
    "required": True,
    "description": "multipart/form-data: `class_revision`, a `manifest` (CSV with a header row or "
    f"JSON; columns {', '.join(MANIFEST_COLUMNS)}: file, side, serial required) and several "
    "`scan` file parts named as in the manifest's `file` column; or `class_revision` and one "
    "`archive` part (zip) holding the scans and `manifest.csv`.",
    "content": {
        "multipart/form-data": {
            "schema": {
                "type": "object",
                "required": ["class_revision"],
                "properties": {
                    "class_revision": {"type": "string"},
                    "manifest": {
                        "type": "string",
                        "format": "binary",
                        "description": "CSV or JSON manifest (file or text field)",
                    },
                    "scan": {
                        "type": "array",
                        "items": {"type": "string", "format": "binary"},
                        "description": f"scan files ({', '.join(format_names())})",
                    },
                    "archive": {
                        "type": "string",
                        "format": "binary",
                        "description": "zip of the scans and manifest.csv",
                    },
                },
            }
        }
    },
}


def _utc(t: dt.datetime | None) -> dt.datetime | None:
    return None if t is None else (t.replace(tzinfo=dt.UTC) if t.tzinfo is None else t)


@router.post(
    "",
    status_code=status.HTTP_202_ACCEPTED,
    response_model=BatchPublic,
    dependencies=OPERATOR,
    openapi_extra={"requestBody": _BODY},
    responses={
        **problems(400, 413, 415),
        202: {
            "description": "Accepted: every item is an inspection job (or refused with its "
            "problem); `Location` is the batch",
            "headers": {
                "Location": {"description": "/v1/batches/{id}", "schema": {"type": "string"}}
            },
        },
        200: {"description": "Idempotent replay of an accepted batch", "model": BatchPublic},
    },
)
def create_batch(
    upload: BatchUploadDep,
    rt: RuntimeDep,
    key: CurrentKey,
    class_revision: Annotated[str | None, Query(description="Tolerance-class revision")] = None,
    idempotency_key: Annotated[
        str | None,
        Header(max_length=255, description="Retry-safe key: a retry creates nothing new"),
    ] = None,
) -> JSONResponse:
    """Upload a batch of scans with its manifest (or one zip) against one tolerance class.

    Manifest errors (unknown file, missing side or serial, a duplicate (serial, side), a scan
    with no manifest row) and archive refusals (too many entries, too many expanded bytes, a
    compression ratio above the cap, a nested archive, a symbolic link) answer 422 or 413 with
    `errors` naming each row or entry; nothing is kept. Otherwise 202: each item is an
    ordinary inspection queued for the job pool.
    """
    revision = upload.fields.get("class_revision") or class_revision
    if not revision:
        raise ProblemError(
            422,
            "validation",
            "Request validation failed",
            "invalid: class_revision",
            errors=[
                {
                    "field": "class_revision",
                    "pointer": "/class_revision",
                    "message": "the tolerance-class revision is required",
                }
            ],
        )
    with contextlib.ExitStack() as stack:
        if upload.archive is not None:
            if upload.scans:
                raise ProblemError(
                    422,
                    "validation",
                    "Request validation failed",
                    "invalid: archive",
                    errors=[
                        {
                            "field": "archive",
                            "pointer": "/archive",
                            "message": "send scan parts or one archive, not both",
                        }
                    ],
                )
            got = batches.unpack_archive(rt, upload.archive.path, stack)
        else:
            if upload.manifest is None:
                raise ProblemError(
                    422,
                    "validation",
                    "Request validation failed",
                    "invalid: manifest",
                    errors=[
                        {
                            "field": "manifest",
                            "pointer": "/manifest",
                            "message": "a manifest part (CSV or JSON) is required with scan parts",
                        }
                    ],
                )
            got = batches.match_parts(rt, upload.manifest, upload.manifest_name, upload.scans)
        done = batches.accept_batch(
            rt=rt,
            class_revision=revision,
            got=got,
            idempotency_key=idempotency_key,
            api_key_id=key.id,
        )
    body = done.batch
    headers = {"Location": body.links.self}
    code = status.HTTP_202_ACCEPTED
    if done.replayed:
        headers["Idempotency-Replayed"] = "true"
        code = status.HTTP_200_OK if body.state == "completed" else status.HTTP_202_ACCEPTED
    return JSONResponse(body.model_dump(mode="json"), status_code=code, headers=headers)


@router.get("", response_model=BatchesPublic, dependencies=OPERATOR, responses=problems())
def list_batches(
    session: SessionDep,
    class_revision: str | None = None,
    created_after: Annotated[
        dt.datetime | None, Query(description="Inclusive, ISO 8601 (UTC if no offset)")
    ] = None,
    created_before: Annotated[
        dt.datetime | None, Query(description="Exclusive, ISO 8601 (UTC if no offset)")
    ] = None,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> BatchesPublic:
    """Batches, newest first (summaries: state, counts, progress); follow `next_cursor`."""
    page = fetch_page(
        lambda: repo.list_batches(
            session=session,
            class_revision=class_revision,
            created_after=_utc(created_after),
            created_before=_utc(created_before),
            cursor=cursor,
            limit=limit,
        )
    )
    data = batches.public_batches(session=session, rows=page.items)
    return BatchesPublic(data=data, count=page.count, next_cursor=page.next_cursor)


@router.get(
    "/{batch_id}", response_model=BatchPublic, dependencies=OPERATOR, responses=problems(404)
)
def get_batch(batch_id: str, session: SessionDep) -> BatchPublic:
    """State, counts by state and verdict, progress 0..1, and every item with its inspection
    link or its problem."""
    return batches.require_batch(session=session, batch_id=batch_id)


def _endpoint(fmt: BatchReportFormat) -> Callable[[str, Request, SessionDep], Response]:
    def endpoint(batch_id: str, request: Request, session: SessionDep) -> Response:
        report = batch_report(session=session, batch_id=batch_id, thumbnails=fmt.thumbnails)
        session.close()  # rendering is CPU work: no transaction stays open meanwhile
        name = f"batch-{batch_id[:8]}.{fmt.extension}"
        return download(
            request,
            fmt.render(report),
            fmt.media_type,
            {"Content-Disposition": f'attachment; filename="{name}"'},
        )

    endpoint.__name__ = f"get_batch_report_{fmt.name}"
    endpoint.__doc__ = f"The batch report as {fmt.description} (items still running show so)."
    return endpoint


for _fmt in BATCH_REPORT_FORMATS:
    router.add_api_route(
        f"/{{batch_id}}/report.{_fmt.extension}",
        _endpoint(_fmt),
        methods=["GET"],
        name=f"get_batch_report_{_fmt.name}",
        response_class=Response,
        dependencies=OPERATOR,
        responses={
            **problems(404),
            **download_content(_fmt.media_type, _fmt.description),
        },
    )
