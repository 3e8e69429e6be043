"""Receiving a scan upload: multipart form or raw body, streamed to the data directory.

The body is streamed (never held in memory) into ``<data_dir>/tmp`` while its SHA-256
is computed; more than ``max_upload_bytes`` answers 413 before anything is kept. The
temp file is removed when the request ends unless it was committed as a blob.
"""

from __future__ import annotations

import hashlib
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Annotated, Any, BinaryIO

from fastapi import Depends, Request
from fastapi.concurrency import run_in_threadpool
from starlette.datastructures import Headers, UploadFile
from starlette.formparsers import MultiPartException, MultiPartParser

from core.scan.formats import format_for_media_type, raw_media_types
from service.deps import RuntimeDep
from service.problems import ProblemError
from service.storage.blobs import TempUpload

__all__ = ["RAW_MEDIA_TYPES", "ScanUpload", "UploadDep"]

#: raw-body media types -> the scan format they imply (None = give ?format= or a file name);
#: derived from the scan-format registry (core.scan.formats)
RAW_MEDIA_TYPES: dict[str, str | None] = {
    m: (f.name if (f := format_for_media_type(m)) is not None else None) for m in raw_media_types()
}
_CHUNK = 1 << 20


@dataclass(slots=True)
class ScanUpload:
    temp: TempUpload
    filename: str | None
    media_type: str
    implied_format: str | None
    fields: dict[str, str] = field(default_factory=dict)


def _spool(out: BinaryIO, digest: Any, data: bytes) -> None:
    digest.update(data)
    out.write(data)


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
    path = rt.blobs.new_temp()
    digest = hashlib.sha256()
    size = 0
    filename: str | None = None
    fields: dict[str, str] = {}
    try:
        with open(path, "wb") as out:
            if media == "multipart/form-data":
                parser = MultiPartParser(
                    Headers(raw=request.headers.raw),
                    _limited(request, cap),
                    max_files=1,
                    max_fields=32,
                )
                try:
                    form = await parser.parse()
                except MultiPartException as exc:
                    raise ProblemError(
                        400,
                        "bad-request",
                        "Bad request",
                        f"malformed multipart body: {exc.message}",
                    ) from None
                try:
                    scan = form.get("scan")
                    if not isinstance(scan, UploadFile):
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
                    filename = scan.filename
                    while chunk := await scan.read(_CHUNK):
                        size += len(chunk)
                        await run_in_threadpool(_spool, out, digest, chunk)
                    for k, v in form.multi_items():
                        if isinstance(v, str):
                            fields[k] = v
                finally:
                    await form.close()
            else:
                buf = bytearray()
                async for chunk in _limited(request, cap):
                    size += len(chunk)
                    buf += chunk
                    if len(buf) >= _CHUNK:  # hash and write off the event loop, 1 MiB at a time
                        await run_in_threadpool(_spool, out, digest, bytes(buf))
                        buf.clear()
                if buf:
                    await run_in_threadpool(_spool, out, digest, bytes(buf))
        yield ScanUpload(
            temp=TempUpload(path, digest.hexdigest(), size),
            filename=filename,
            media_type=media,
            implied_format=RAW_MEDIA_TYPES.get(media),
            fields=fields,
        )
    finally:
        path.unlink(missing_ok=True)


UploadDep = Annotated[ScanUpload, Depends(receive_scan)]
