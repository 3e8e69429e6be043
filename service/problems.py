"""RFC 9457 problem details (``application/problem+json``) and the error mapping.

Each error kind has one stable ``type`` URI ``urn:jawqc:problem:<slug>`` and one
HTTP status. Core errors map by class (most specific first); validation errors
list every offending field as ``errors: [{"field", "message", "pointer"}]``.
The catalogue is documented in docs/api.md.
"""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict
from starlette.exceptions import HTTPException as StarletteHTTPException

from core import errors as E
from service.storage import faults as F

__all__ = [
    "CORE_ERROR_MAP",
    "PROBLEM_MEDIA_TYPE",
    "STORAGE_FAULT_MAP",
    "Problem",
    "ProblemError",
    "install_handlers",
    "not_found",
    "problem_for_exception",
    "problem_type",
]

PROBLEM_MEDIA_TYPE = "application/problem+json"
_log = logging.getLogger("jawqc.service")


def problem_type(slug: str) -> str:
    """The stable type URI of an error kind."""
    return f"urn:jawqc:problem:{slug}"


class Problem(BaseModel):
    """RFC 9457 problem document (extension members allowed)."""

    model_config = ConfigDict(extra="allow")
    type: str
    title: str
    status: int
    detail: str | None = None
    instance: str | None = None


class ProblemError(Exception):
    """Raise anywhere in the service to answer with a problem document."""

    def __init__(
        self,
        status: int,
        slug: str,
        title: str,
        detail: str | None = None,
        *,
        headers: dict[str, str] | None = None,
        **extensions: Any,
    ) -> None:
        super().__init__(detail or title)
        self.status = status
        self.slug = slug
        self.title = title
        self.detail = detail
        self.headers = headers or {}
        self.extensions = extensions

    def to_dict(self, instance: str | None = None) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "type": problem_type(self.slug),
            "title": self.title,
            "status": self.status,
        }
        if self.detail is not None:
            doc["detail"] = self.detail
        if instance is not None:
            doc["instance"] = instance
        doc.update(self.extensions)
        return doc


def not_found(what: str, ident: str) -> ProblemError:
    """The 404 of a resource that does not exist (``what`` names its kind)."""
    return ProblemError(404, "not-found", "Not found", f"no {what} {ident!r}")


#: core error class -> (status, slug, title); looked up along the MRO (most specific first).
CORE_ERROR_MAP: dict[type[E.JawqcError], tuple[int, str, str]] = {
    E.ClassFileError: (422, "class-file-invalid", "Tolerance-class document is invalid"),
    E.DesignError: (422, "design-invalid", "Design document is invalid"),
    E.GeometryError: (422, "geometry-unsupported", "Geometry cannot be handled"),
    E.ScanFormatError: (422, "scan-format", "Scan file cannot be read"),
    E.ScanValueError: (422, "scan-non-finite", "Scan has non-finite coordinates"),
    E.InsufficientPointsError: (422, "scan-insufficient-points", "Scan has too few points"),
    E.ScanUnitsError: (422, "scan-units", "Scan is not in millimetres"),
    E.ScanExtentError: (422, "scan-extent", "Scan extents cannot be this jaw"),
    E.ScanSideError: (422, "scan-side", "Scan shows the other jaw side"),
    E.ScanError: (422, "scan-invalid", "Scan cannot be used"),
    E.AlignmentError: (422, "scan-alignment", "Scan could not be aligned to the nominal jaw"),
    E.FitError: (422, "fit-failed", "A required fit failed"),
    E.JawqcError: (422, "jawqc-error", "Computation refused its input"),
}


#: storage fault class -> (status, title, Retry-After seconds or None); the slug is its ``kind``.
STORAGE_FAULT_MAP: dict[type[F.StorageFault], tuple[int, str, int | None]] = {
    F.InsufficientStorage: (507, "Insufficient storage", None),
    F.StorageUnwritable: (503, "Storage cannot be written", 30),
    F.DatabaseLocked: (503, "Database is locked", 5),
    F.DatabaseMissing: (503, "Database is missing", 30),
    F.DatabaseUnavailable: (503, "Database is unavailable", 5),
}


def _storage_problem(fault: F.StorageFault) -> ProblemError:
    for klass in type(fault).__mro__:
        if klass in STORAGE_FAULT_MAP:
            status, title, retry = STORAGE_FAULT_MAP[klass]
            headers = {"Retry-After": str(retry)} if retry is not None else None
            return ProblemError(status, fault.kind, title, str(fault), headers=headers)
    return ProblemError(503, fault.kind, "Storage fault", str(fault), headers={"Retry-After": "30"})


def problem_for_exception(exc: BaseException) -> ProblemError:
    """Translate a core error (or anything else) to a ProblemError."""
    if isinstance(exc, ProblemError):
        return exc
    if isinstance(exc, F.StorageFault):
        return _storage_problem(exc)
    if isinstance(exc, E.JawqcError):
        for klass in type(exc).__mro__:
            if klass in CORE_ERROR_MAP:
                status, slug, title = CORE_ERROR_MAP[klass]
                ext: dict[str, Any] = {"error": type(exc).__name__}
                if isinstance(exc, E.DesignError) and exc.path:
                    ext["pointer"] = exc.path
                return ProblemError(status, slug, title, str(exc), **ext)
    return ProblemError(500, "internal", "Internal server error", "unexpected error; see logs")


def _response(request: Request, err: ProblemError) -> JSONResponse:
    rid = getattr(request.state, "request_id", None)
    doc = err.to_dict(instance=str(request.url.path))
    if rid:
        doc["request_id"] = rid
    return JSONResponse(
        doc, status_code=err.status, media_type=PROBLEM_MEDIA_TYPE, headers=err.headers
    )


def _field(loc: tuple[Any, ...]) -> tuple[str, str]:
    parts = [str(p) for p in loc]
    where = parts[0] if parts else ""
    rest = parts[1:] if where in ("body", "query", "path", "header", "form") else parts
    field = ".".join(rest) or where
    pointer = "/" + "/".join(p.replace("~", "~0").replace("/", "~1") for p in rest)
    return field, pointer


_STATUS_SLUGS = {
    400: ("bad-request", "Bad request"),
    401: ("unauthenticated", "Authentication required"),
    403: ("forbidden", "Forbidden"),
    404: ("not-found", "Not found"),
    405: ("method-not-allowed", "Method not allowed"),
    406: ("not-acceptable", "Not acceptable"),
    409: ("conflict", "Conflict"),
    413: ("payload-too-large", "Payload too large"),
    415: ("unsupported-media-type", "Unsupported media type"),
}


def install_handlers(app: FastAPI) -> None:
    """Register the problem+json handlers on ``app``."""

    @app.exception_handler(ProblemError)
    async def _problem(request: Request, exc: ProblemError) -> JSONResponse:
        return _response(request, exc)

    @app.exception_handler(F.StorageFault)
    async def _storage(request: Request, exc: F.StorageFault) -> JSONResponse:
        _log.warning("storage fault", extra={"path": request.url.path, "fault": exc.kind,
                                             "detail": str(exc)})  # fmt: skip
        return _response(request, _storage_problem(exc))

    @app.exception_handler(E.JawqcError)
    async def _core(request: Request, exc: E.JawqcError) -> JSONResponse:
        return _response(request, problem_for_exception(exc))

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        raw = list(exc.errors())
        ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
        body_errors = [e for e in raw if tuple(e.get("loc", ()))[:1] == ("body",)]
        if body_errors and ctype and ctype != "application/json" and not ctype.endswith("+json"):
            return _response(
                request,
                ProblemError(415, "unsupported-media-type", "Unsupported media type",
                             f"this operation takes application/json, not {ctype}"),
            )  # fmt: skip
        bad_json = [e for e in raw if e.get("type") == "json_invalid"]
        if bad_json:
            ctx = bad_json[0].get("ctx") or {}
            return _response(
                request,
                ProblemError(400, "malformed-json", "Malformed JSON",
                             f"the body is not valid JSON ({ctx.get('error', 'decode error')})"),
            )  # fmt: skip
        errs = []
        for e in raw:
            field, pointer = _field(tuple(e.get("loc", ())))
            errs.append({"field": field, "pointer": pointer, "message": e.get("msg", "")})
        names = ", ".join(sorted({e["field"] for e in errs}))
        return _response(
            request,
            ProblemError(
                422, "validation", "Request validation failed", f"invalid: {names}", errors=errs
            ),
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        slug, title = _STATUS_SLUGS.get(exc.status_code, ("http-error", "HTTP error"))
        detail = exc.detail if isinstance(exc.detail, str) else None
        headers = dict(exc.headers) if exc.headers else None
        return _response(
            request, ProblemError(exc.status_code, slug, title, detail, headers=headers)
        )

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        _log.exception("unhandled error", extra={"path": request.url.path})
        return _response(request, problem_for_exception(exc))
