"""Pure-ASGI request middleware: request id, client rate limit, body caps, metrics, access log."""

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
from service.ratelimit import Policy, RateLimiter, client_address, rate_limited

__all__ = ["RequestContextMiddleware"]

_access = logging.getLogger("jawqc.access")
_RID = re.compile(r"^[A-Za-z0-9._:-]{1,128}$")


#: operations endpoints are never rate-limited (probes and scrapes must always answer)
_UNLIMITED = frozenset({"/healthz", "/readyz", "/metrics"})


class RequestContextMiddleware:
    """Give each request an id (``X-Request-ID``, echoed), apply the per-client rate limit
    (429), cap request bodies (413), count and time each request per route template, and log
    one structured line.

    The body cap is ``max_upload_bytes`` for the scan upload, ``max_batch_bytes`` for a batch
    upload and ``max_json_bytes`` for every other route. A ``Content-Length`` above it is
    refused before the app runs; otherwise the bytes are counted as the app reads them (chunked
    bodies included), and the moment the count passes the cap the 413 is sent, the app sees
    ``http.disconnect`` and anything it sends afterwards is dropped.
    """

    def __init__(
        self,
        app: ASGIApp,
        *,
        metrics: Metrics,
        max_json_bytes: int,
        max_upload_bytes: int | None = None,
        max_batch_bytes: int | None = None,
        limiter: RateLimiter | None = None,
        client_limit: Policy | None = None,
    ) -> None:
        self.app = app
        self.metrics = metrics
        self.max_json_bytes = max_json_bytes
        self.max_upload_bytes = max_upload_bytes or max_json_bytes
        self.max_batch_bytes = max_batch_bytes or self.max_upload_bytes
        self.limiter = limiter
        self.client_limit = client_limit if limiter is not None else None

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
        started = False
        answered = False  # this middleware sent the response; the app's messages are dropped
        is_upload = method == "POST" and path in ("/v1/inspections", "/v1/batches")
        if not is_upload:
            cap = self.max_json_bytes
        else:
            cap = self.max_upload_bytes if path == "/v1/inspections" else self.max_batch_bytes
        seen = 0

        async def send_wrapper(message: Message) -> None:
            nonlocal status, started
            if message["type"] == "http.response.start":
                status = int(message["status"])
                started = True
                message.setdefault("headers", [])
                message["headers"] = [*message["headers"], (b"x-request-id", raw_rid)]
            await send(message)

        async def app_send(message: Message) -> None:
            if not answered:
                await send_wrapper(message)

        async def counting_receive() -> Message:
            nonlocal seen, answered
            if answered:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > cap:
                    if not started:
                        await self._problem(_too_large(cap, is_upload), path, rid, send_wrapper)
                    answered = True
                    return {"type": "http.disconnect"}
            return message

        length = headers.get("content-length", "")
        token = request_id_var.set(rid)
        t0 = time.perf_counter()
        self.metrics.in_flight.inc()
        try:
            refusal = None
            if self.client_limit is not None and path not in _UNLIMITED:
                assert self.limiter is not None
                decision = await self.limiter.hit(self.client_limit, client_address(scope))
                if not decision.allowed:
                    refusal = rate_limited(self.client_limit, decision)
            if refusal is None and length.isdigit() and int(length) > cap:
                refusal = _too_large(cap, is_upload)
            if refusal is not None:
                await self._problem(refusal, path, rid, send_wrapper)
            else:
                try:
                    await self.app(scope, counting_receive, app_send)
                except Exception:
                    if not answered:
                        raise  # after our 413 the app's reaction to the disconnect is noise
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

    @staticmethod
    async def _problem(err: ProblemError, path: str, rid: str, send: Send) -> None:
        """Answer ``err`` as problem+json; the connection is closed afterwards (the rest of
        the body is never read)."""
        body = json.dumps(err.to_dict(instance=path) | {"request_id": rid}).encode()
        headers = [
            (b"content-type", PROBLEM_MEDIA_TYPE.encode()),
            (b"content-length", str(len(body)).encode()),
            (b"connection", b"close"),
        ]
        headers += [
            (k.lower().encode("latin-1"), v.encode("latin-1")) for k, v in err.headers.items()
        ]
        await send({"type": "http.response.start", "status": err.status, "headers": headers})
        await send({"type": "http.response.body", "body": body})


def _too_large(cap: int, upload: bool) -> ProblemError:
    what = "uploads" if upload else "request bodies"
    return ProblemError(
        413,
        "payload-too-large",
        "Payload too large",
        f"{what} are limited to {cap} bytes",
        limit=cap,
    )
