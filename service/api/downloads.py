"""Binary downloads (PDF, SVG, QIF, CSV): their OpenAPI content and their answer.

Every binary download (PDF, SVG, QIF) is published under its own media type *and* as
``application/octet-stream`` (both a binary string; CSV as a text string), so client generators that only understand octet-stream bodies
(openapi-python-client) still generate the operation with a typed ``File`` result instead of
dropping its response (issue 14). The server answers the real media type unless the client asks
for octet-stream alone (``Accept: application/octet-stream`` without the real type, its
``type/*`` or ``*/*``), which is then what it gets: same bytes, same headers
(``docs/api.md``, "Downloads").
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from fastapi import Request, Response

__all__ = ["OCTET_STREAM", "download", "download_content", "negotiated_media_type"]

OCTET_STREAM = "application/octet-stream"
_BINARY: dict[str, Any] = {"schema": {"type": "string", "format": "binary"}}


def download_content(media_type: str, description: str) -> dict[int | str, dict[str, Any]]:
    """The ``responses`` entry of a download: 200 as ``media_type`` or octet-stream.

    JSON documents stay JSON only and text (CSV) is a text string only: generators read both
    (a binary schema on a text type makes openapi-python-client wrap ``response.text`` as a
    byte payload, which fails).
    """
    if media_type == "application/json":
        return {200: {"description": description, "content": {media_type: {}}}}
    if media_type.startswith("text/"):
        return {
            200: {
                "description": description,
                "content": {media_type: {"schema": {"type": "string"}}},
            }
        }
    return {
        200: {
            "description": description,
            "content": {media_type: dict(_BINARY), OCTET_STREAM: dict(_BINARY)},
        }
    }


def _accepted(accept: str) -> dict[str, float]:
    """Media ranges of an ``Accept`` header with their q-values (malformed q counts as 1)."""
    out: dict[str, float] = {}
    for item in accept.split(","):
        parts = [p.strip() for p in item.split(";")]
        if not parts[0]:
            continue
        q = 1.0
        for p in parts[1:]:
            if p.startswith("q="):
                try:
                    q = float(p[2:])
                except ValueError:
                    q = 1.0
        out[parts[0].lower()] = q
    return out


def negotiated_media_type(media_type: str, accept: str | None) -> str:
    """``media_type``, or octet-stream when the client prefers it to the real type."""
    if not accept:
        return media_type
    ranges = _accepted(accept)
    base = media_type.split(";")[0].strip().lower()
    real = max(
        ranges.get(base, 0.0), ranges.get(base.split("/")[0] + "/*", 0.0), ranges.get("*/*", 0.0)
    )
    return OCTET_STREAM if ranges.get(OCTET_STREAM, 0.0) > real else media_type


def download(
    request: Request, body: bytes, media_type: str, headers: Mapping[str, str] | None = None
) -> Response:
    """The download answer, its media type negotiated with the request's ``Accept``."""
    chosen = negotiated_media_type(media_type, request.headers.get("accept"))
    return Response(body, media_type=chosen, headers={"Vary": "Accept"} | dict(headers or {}))
