"""Spooling an upload body straight into its temp file in the data directory.

A multipart form is parsed with python-multipart's streaming parser: the bytes of the file
part ``scan`` go directly into the caller's :class:`~service.storage.blobs.TempFile`
(hashed on the way, written off the event loop 1 MiB at a time), so an upload is never
spooled a second time (Starlette's form parser would first copy it into a
``SpooledTemporaryFile`` in the system temp directory). The other parts are small text
fields kept in memory (at most ``max_fields`` of ``max_field_bytes`` each).
"""

from __future__ import annotations

import codecs
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Any

from fastapi.concurrency import run_in_threadpool
from python_multipart import MultipartParser
from python_multipart.exceptions import FormParserError
from python_multipart.multipart import parse_options_header

from service.storage.blobs import TempFile

__all__ = ["MultipartError", "SpooledForm", "spool_multipart", "spool_raw"]

_CHUNK = 1 << 20
SCAN_PART = "scan"


class MultipartError(ValueError):
    """The multipart body is malformed or breaks a limit (the message says which)."""


@dataclass(slots=True)
class SpooledForm:
    """What a multipart upload held besides the scan bytes (those are in the temp file)."""

    has_scan: bool = False
    filename: str | None = None
    size: int = 0
    fields: dict[str, str] = field(default_factory=dict)


def _write(out: TempFile, digest: Any, data: bytes) -> None:
    digest.update(data)
    out.write(data)


async def spool_raw(stream: AsyncIterator[bytes], out: TempFile, digest: Any) -> int:
    """Write a raw body to ``out`` (hashing it); returns its size."""
    size = 0
    buf = bytearray()
    async for chunk in stream:
        size += len(chunk)
        buf += chunk
        if len(buf) >= _CHUNK:  # hash and write off the event loop, 1 MiB at a time
            await run_in_threadpool(_write, out, digest, bytes(buf))
            buf.clear()
    if buf:
        await run_in_threadpool(_write, out, digest, bytes(buf))
    return size


def _decode(data: bytes, charset: str) -> str:
    try:
        return data.decode(charset)
    except (UnicodeDecodeError, LookupError):
        return data.decode("latin-1")


class _Parts:
    """python-multipart callbacks: fields in memory, the scan part into ``pending``."""

    def __init__(self, charset: str, max_fields: int, max_field_bytes: int) -> None:
        self.charset = charset
        self.max_fields, self.max_field_bytes = max_fields, max_field_bytes
        self.form = SpooledForm()
        self.pending = bytearray()  # scan bytes not yet written
        self._n_fields = self._n_files = 0
        self._header_name = bytearray()
        self._header_value = bytearray()
        self._disposition = b""
        self._name = ""
        self._kind = "field"  # field | scan | other-file
        self._data = bytearray()

    def callbacks(self) -> dict[str, Any]:
        return {
            "on_part_begin": self.on_part_begin,
            "on_part_data": self.on_part_data,
            "on_part_end": self.on_part_end,
            "on_header_field": self.on_header_field,
            "on_header_value": self.on_header_value,
            "on_header_end": self.on_header_end,
            "on_headers_finished": self.on_headers_finished,
        }

    def on_part_begin(self) -> None:
        self._disposition, self._name, self._kind = b"", "", "field"
        self._data.clear()

    def on_header_field(self, data: bytes, start: int, end: int) -> None:
        self._header_name += data[start:end]

    def on_header_value(self, data: bytes, start: int, end: int) -> None:
        self._header_value += data[start:end]

    def on_header_end(self) -> None:
        if bytes(self._header_name).lower() == b"content-disposition":
            self._disposition = bytes(self._header_value)
        self._header_name.clear()
        self._header_value.clear()

    def on_headers_finished(self) -> None:
        _, options = parse_options_header(self._disposition)
        if b"name" not in options:
            raise MultipartError('the Content-Disposition header field "name" must be provided')
        self._name = _decode(options[b"name"], self.charset)
        if b"filename" in options:
            self._n_files += 1
            if self._n_files > 1:
                raise MultipartError("too many files: send one file part")
            if self._name == SCAN_PART:
                self._kind = "scan"
                self.form.has_scan = True
                self.form.filename = _decode(options[b"filename"], self.charset)
            else:
                self._kind = "other-file"
        else:
            self._n_fields += 1
            if self._n_fields > self.max_fields:
                raise MultipartError(f"too many fields: at most {self.max_fields}")

    def on_part_data(self, data: bytes, start: int, end: int) -> None:
        if self._kind == "scan":
            self.pending += data[start:end]
            self.form.size += end - start
        elif self._kind == "field":
            if len(self._data) + end - start > self.max_field_bytes:
                raise MultipartError(f"a field is larger than {self.max_field_bytes} bytes")
            self._data += data[start:end]

    def on_part_end(self) -> None:
        if self._kind == "field":
            self.form.fields[self._name] = _decode(bytes(self._data), self.charset)


async def spool_multipart(
    content_type: str,
    stream: AsyncIterator[bytes],
    out: TempFile,
    digest: Any,
    *,
    max_fields: int = 32,
    max_field_bytes: int = 1 << 20,
) -> SpooledForm:
    """Parse a ``multipart/form-data`` body, writing the file part ``scan`` to ``out``.

    Raises :class:`MultipartError` for a malformed body or a broken limit (one file part;
    ``max_fields`` text fields of at most ``max_field_bytes``).
    """
    _, params = parse_options_header(content_type)
    if b"boundary" not in params:
        raise MultipartError("missing boundary in multipart")
    raw_charset = params.get(b"charset", b"utf-8").decode("latin-1")
    try:
        charset = codecs.lookup(raw_charset).name
    except LookupError:
        charset = "latin-1"
    parts = _Parts(charset, max_fields, max_field_bytes)
    parser = MultipartParser(params[b"boundary"], parts.callbacks())  # type: ignore[arg-type]
    try:
        async for chunk in stream:
            parser.write(chunk)
            if len(parts.pending) >= _CHUNK:
                data = bytes(parts.pending)
                parts.pending.clear()
                await run_in_threadpool(_write, out, digest, data)
        parser.finalize()
    except FormParserError as exc:
        raise MultipartError(f"invalid multipart data ({exc})") from None
    if parts.pending:
        await run_in_threadpool(_write, out, digest, bytes(parts.pending))
        parts.pending.clear()
    return parts.form
