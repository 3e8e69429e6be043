"""Pure-ASGI request middleware: request id, JSON body cap, metrics and the access log line."""

from __future__ import annotations

import json
import logging
import re
import time
import uuid
from typing import Any

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from service.logs import request_id_var
from service.metrics import Metrics
from service.problems import PROBLEM_MEDIA_TYPE, ProblemError

__all__ = ["RequestContextMiddleware"]

_access = logging.getLogger("jawqc.access")
_RID = re.compile(r"^[A-Za-z0-9._:-]{1,128}$")


class RequestContextMiddleware:
    """Give each request an id (``X-Request-ID``, echoed), refuse oversized JSON bodies with
    413 (uploads have their own cap), count and time it per route template, and log one
    structured line."""

    def __init__(self, app: ASGIApp, *, metrics: Metrics, max_json_bytes: int) -> None:
        self.app = app
        self.metrics = metrics
        self.max_json_bytes = max_json_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        given = headers.get("x-request-id", "")
        rid = given if _RID.match(given) else uuid.uuid4().hex
        scope.setdefault("state", {})["request_id"] = rid
        path, method = scope["path"], scope["method"]
        raw_rid = rid.encode()
        status = 500

        async def send_wrapper(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
                message.setdefault("headers", [])
                message["headers"] = [*message["headers"], (b"x-request-id", raw_rid)]
            await send(message)

        length = headers.get("content-length", "")
        is_upload = path == "/v1/inspections" and method == "POST"
        token = request_id_var.set(rid)
        t0 = time.perf_counter()
        self.metrics.in_flight.inc()
        try:
            if not is_upload and length.isdigit() and int(length) > self.max_json_bytes:
                await self._too_large(path, rid, send_wrapper)
            else:
                await self.app(scope, receive, send_wrapper)
        finally:
            dt = time.perf_counter() - t0
            self.metrics.in_flight.dec()
            template = getattr(scope.get("route"), "path", "unmatched")
            if (
                path.startswith("/v1/")
                and template.startswith("/")
                and not template.startswith("/v1")
            ):
                template = "/v1" + template  # routers are nested under the /v1 prefix
            self.metrics.requests.labels(method, template, str(status)).inc()
            self.metrics.latency.labels(method, template).observe(dt)
            state: Any = scope.get("state", {})
            _access.info(
                "request",
                extra={
                    "method": method,
                    "path": path,
                    "route": template,
                    "status": status,
                    "duration_ms": round(dt * 1000, 2),
                    "api_key_id": state.get("api_key_id") if isinstance(state, dict) else None,
                },
            )
            request_id_var.reset(token)

    async def _too_large(self, path: str, rid: str, send: Send) -> None:
        cap = self.max_json_bytes
        err = ProblemError(
            413,
            "payload-too-large",
            "Payload too large",
            f"request bodies are limited to {cap} bytes",
            limit=cap,
        )
        body = json.dumps(err.to_dict(instance=path) | {"request_id": rid}).encode()
        await send(
            {
                "type": "http.response.start",
                "status": 413,
                "headers": [
                    (b"content-type", PROBLEM_MEDIA_TYPE.encode()),
                    (b"content-length", str(len(body)).encode()),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})
