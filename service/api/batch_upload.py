"""Receiving a batch: a multipart body streamed part by part into the data directory.

Parts (``POST /v1/batches``): text fields (``class_revision``), a ``manifest`` (a file part or
a text field, CSV or JSON, at most ``max_json_bytes``), and either several ``scan`` file parts
or one ``archive`` file part (a zip). Each file part is streamed into its own locked temp file
of ``<data_dir>/tmp`` while its SHA-256 is computed (python-multipart's streaming parser,
never held in memory); the file names the client sent are kept only as names. Limits, each a
413 before anything is kept: the whole body ``max_batch_bytes`` (the middleware counts it), a
scan part ``max_upload_bytes`` (the single-upload cap), at most ``max_batch_items`` scan parts.
Every temp file is closed, and removed unless it was stored as a blob, when the request ends.
"""

from __future__ import annotations

import codecs
import hashlib
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Annotated, Any

from fastapi import Depends, Request
from fastapi.concurrency import run_in_threadpool
from python_multipart import MultipartParser
from python_multipart.exceptions import FormParserError
from python_multipart.multipart import parse_options_header

from service.deps import RuntimeDep
from service.problems import ProblemError
from service.storage.blobs import TempFile, TempUpload

__all__ = ["BatchUpload", "BatchUploadDep", "receive_batch"]

_CHUNK = 1 << 20
_MAX_FIELDS = 32
_MAX_FIELD_BYTES = 1 << 20


@dataclass(slots=True)
class BatchUpload:
    """What a batch body held: text fields, the manifest bytes, the scan parts (in the order
    sent, with the file names the client gave) or the archive."""

    fields: dict[str, str] = field(default_factory=dict)
    manifest: bytes | None = None
    manifest_name: str = "manifest"
    scans: list[tuple[str, TempUpload]] = field(default_factory=list)
    archive: TempUpload | None = None


def _too_large(what: str, cap: int) -> ProblemError:
    return ProblemError(
        413,
        "payload-too-large",
        "Payload too large",
        f"{what} is limited to {cap} bytes",
        limit=cap,
    )


def _bad(msg: str) -> ProblemError:
    return ProblemError(400, "bad-request", "Bad request", f"malformed multipart body: {msg}")


class _FilePart:
    def __init__(self, name: str, filename: str, temp: TempFile, cap: int, what: str) -> None:
        self.name, self.filename, self.temp, self.cap, self.what = name, filename, temp, cap, what
        self.digest = hashlib.sha256()
        self.size = 0
        self.pending = bytearray()

    def flush(self) -> None:
        if self.pending:
            data = bytes(self.pending)
            self.pending.clear()
            self.digest.update(data)
            self.temp.write(data)

    def upload(self) -> TempUpload:
        return TempUpload(self.temp.path, self.digest.hexdigest(), self.size)


class _Parts:
    """python-multipart callbacks: each file part into its own temp file, fields in memory."""

    def __init__(self, rt: Any, charset: str) -> None:
        self.rt, self.charset = rt, charset
        self.out = BatchUpload()
        self.files: list[_FilePart] = []
        self.temps: list[TempFile] = []
        self.current: _FilePart | None = None
        self._hname, self._hvalue = bytearray(), bytearray()
        self._disposition = b""
        self._name = ""
        self._field: bytearray | None = None
        self._n_fields = 0

    def callbacks(self) -> dict[str, Any]:
        return {
            "on_part_begin": self.on_part_begin,
            "on_part_data": self.on_part_data,
            "on_part_end": self.on_part_end,
            "on_header_field": lambda d, a, b: self._hname.extend(d[a:b]),
            "on_header_value": lambda d, a, b: self._hvalue.extend(d[a:b]),
            "on_header_end": self.on_header_end,
            "on_headers_finished": self.on_headers_finished,
        }

    def _text(self, raw: bytes) -> str:
        try:
            return raw.decode(self.charset)
        except (UnicodeDecodeError, LookupError):
            return raw.decode("latin-1")

    def on_part_begin(self) -> None:
        self._disposition, self._name, self._field, self.current = b"", "", None, None

    def on_header_end(self) -> None:
        if bytes(self._hname).lower() == b"content-disposition":
            self._disposition = bytes(self._hvalue)
        self._hname.clear()
        self._hvalue.clear()

    def on_headers_finished(self) -> None:
        st = self.rt.settings
        _, opts = parse_options_header(self._disposition)
        if b"name" not in opts:
            raise _bad('the Content-Disposition header field "name" must be provided')
        self._name = self._text(opts[b"name"])
        if b"filename" not in opts or self._name == "manifest":
            self._n_fields += 1
            if self._n_fields > _MAX_FIELDS:
                raise _bad(f"too many fields: at most {_MAX_FIELDS}")
            self._field = bytearray()
            if b"filename" in opts:
                self.out.manifest_name = self._text(opts[b"filename"])[:255] or "manifest"
            return
        filename = self._text(opts[b"filename"])
        if self._name == "scan":
            if sum(f.name == "scan" for f in self.files) >= st.max_batch_items:
                raise ProblemError(
                    413,
                    "payload-too-large",
                    "Payload too large",
                    f"a batch has at most {st.max_batch_items} scans",
                    limit=st.max_batch_items,
                )
            cap, what = st.max_upload_bytes, f"the scan {filename!r}"
        elif self._name == "archive":
            if any(f.name == "archive" for f in self.files):
                raise _bad("send one archive part")
            cap, what = st.max_batch_bytes, "the archive"
        else:
            raise ProblemError(
                422,
                "validation",
                "Request validation failed",
                f"invalid: {self._name}",
                errors=[
                    {
                        "field": self._name,
                        "pointer": f"/{self._name}",
                        "message": "unknown file part: send scan, archive or manifest parts",
                    }
                ],
            )
        temp = self.rt.blobs.open_temp()
        self.temps.append(temp)
        self.current = _FilePart(self._name, filename, temp, cap, what)
        self.files.append(self.current)

    def on_part_data(self, data: bytes, start: int, end: int) -> None:
        if self.current is not None:
            self.current.pending += data[start:end]
            self.current.size += end - start
            if self.current.size > self.current.cap:
                raise _too_large(self.current.what, self.current.cap)
        elif self._field is not None:
            cap = self.rt.settings.max_json_bytes if self._name == "manifest" else _MAX_FIELD_BYTES
            if len(self._field) + end - start > cap:
                raise _too_large(f"the {self._name} part", cap)
            self._field += data[start:end]

    def on_part_end(self) -> None:
        if self._field is not None:
            if self._name == "manifest":
                self.out.manifest = bytes(self._field)
            else:
                self.out.fields[self._name] = self._text(bytes(self._field))
        self._field = None

    def flush(self) -> None:
        for f in self.files:
            f.flush()

    def finish(self) -> BatchUpload:
        self.flush()
        for f in self.files:
            if f.name == "scan":
                self.out.scans.append((f.filename, f.upload()))
            else:
                self.out.archive = f.upload()
        return self.out


async def _body(request: Request) -> AsyncIterator[bytes]:
    async for chunk in request.stream():
        yield chunk


async def receive_batch(request: Request, rt: RuntimeDep) -> AsyncIterator[BatchUpload]:
    """Dependency: the batch body's parts (module docstring); temp files end with the request."""
    ctype = request.headers.get("content-type", "")
    if ctype.split(";")[0].strip().lower() != "multipart/form-data":
        raise ProblemError(
            415,
            "unsupported-media-type",
            "Unsupported media type",
            "send the batch as multipart/form-data",
        )
    _, params = parse_options_header(ctype)
    if b"boundary" not in params:
        raise _bad("missing boundary in multipart")
    try:
        charset = codecs.lookup(params.get(b"charset", b"utf-8").decode("latin-1")).name
    except LookupError:
        charset = "latin-1"
    length = request.headers.get("content-length", "")
    rt.blobs.check_space(int(length) if length.isdigit() else 0)
    parts = _Parts(rt, charset)
    parser = MultipartParser(params[b"boundary"], parts.callbacks())  # type: ignore[arg-type]
    try:
        try:
            unflushed = 0
            async for chunk in _body(request):
                parser.write(chunk)
                unflushed += len(chunk)
                if unflushed >= _CHUNK:  # write off the event loop, about 1 MiB at a time
                    await run_in_threadpool(parts.flush)
                    unflushed = 0
            parser.finalize()
        except FormParserError as exc:
            raise _bad(f"invalid multipart data ({exc})") from None
        yield await run_in_threadpool(parts.finish)
    finally:
        for temp in parts.temps:
            temp.close()  # removes the temp file unless it was stored as a blob


BatchUploadDep = Annotated[BatchUpload, Depends(receive_batch)]
