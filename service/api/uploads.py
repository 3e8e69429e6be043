"""Receiving a scan upload: multipart form or raw body, streamed to the data directory.

The body is streamed (never held in memory, never spooled elsewhere first: see
service/api/spooling.py) into ``<data_dir>/tmp`` while its SHA-256 is computed; more than
``max_upload_bytes`` answers 413 before anything is kept, and an upload that would leave less
than ``min_free_bytes`` free answers 507 before anything is written. The temp file is locked
while the request runs and removed when it ends unless it was committed as a blob.
"""

from __future__ import annotations

import hashlib
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Annotated

from fastapi import Depends, Request

from core.scan.formats import format_for_media_type, raw_media_types
from service.api.spooling import MultipartError, spool_multipart, spool_raw
from service.deps import RuntimeDep
from service.problems import ProblemError
from service.storage.blobs import TempUpload

__all__ = ["RAW_MEDIA_TYPES", "ScanUpload", "UploadDep"]

#: raw-body media types -> the scan format they imply (None = give ?format= or a file name);
#: derived from the scan-format registry (core.scan.formats)
RAW_MEDIA_TYPES: dict[str, str | None] = {
    m: (f.name if (f := format_for_media_type(m)) is not None else None) for m in raw_media_types()
}


@dataclass(slots=True)
class ScanUpload:
    temp: TempUpload
    filename: str | None
    media_type: str
    implied_format: str | None
    fields: dict[str, str] = field(default_factory=dict)


def _too_large(cap: int) -> ProblemError:
    return ProblemError(
        413,
        "payload-too-large",
        "Payload too large",
        f"uploads are limited to {cap} bytes",
        limit=cap,
    )


async def _limited(request: Request, cap: int) -> AsyncIterator[bytes]:
    seen = 0
    async for chunk in request.stream():
        seen += len(chunk)
        if seen > cap:
            raise _too_large(cap)
        yield chunk


async def receive_scan(request: Request, rt: RuntimeDep) -> AsyncIterator[ScanUpload]:
    """Dependency: the uploaded scan as a hashed temp file (cleaned up afterwards)."""
    cap = rt.settings.max_upload_bytes
    ctype = request.headers.get("content-type", "")
    media = ctype.split(";")[0].strip().lower()
    length = request.headers.get("content-length")
    if length is not None and length.isdigit() and int(length) > cap:
        raise _too_large(cap)
    if media != "multipart/form-data" and media not in RAW_MEDIA_TYPES:
        raise ProblemError(
            415,
            "unsupported-media-type",
            "Unsupported media type",
            f"send multipart/form-data or a raw body ({', '.join(sorted(RAW_MEDIA_TYPES))}), not {media or 'nothing'}",
        )
    rt.blobs.check_space(int(length) if length is not None and length.isdigit() else 0)
    temp = rt.blobs.open_temp()  # locked until the request ends: never swept while in flight
    digest = hashlib.sha256()
    filename: str | None = None
    fields: dict[str, str] = {}
    try:
        if media == "multipart/form-data":
            try:
                form = await spool_multipart(ctype, _limited(request, cap), temp, digest)
            except MultipartError as exc:
                raise ProblemError(
                    400, "bad-request", "Bad request", f"malformed multipart body: {exc}"
                ) from None
            if not form.has_scan:
                raise ProblemError(
                    422,
                    "validation",
                    "Request validation failed",
                    "invalid: scan",
                    errors=[
                        {
                            "field": "scan",
                            "pointer": "/scan",
                            "message": "a file part named 'scan' is required",
                        }
                    ],
                )
            filename, fields, size = form.filename, form.fields, form.size
        else:
            size = await spool_raw(_limited(request, cap), temp, digest)
        yield ScanUpload(
            temp=TempUpload(temp.path, digest.hexdigest(), size),
            filename=filename,
            media_type=media,
            implied_format=RAW_MEDIA_TYPES.get(media),
            fields=fields,
        )
    finally:
        temp.close()  # removes the temp file unless it was stored as a blob


UploadDep = Annotated[ScanUpload, Depends(receive_scan)]
