"""Composition root: ``create_app(settings)`` builds the FastAPI app (no I/O at import)."""

from __future__ import annotations

import importlib.metadata
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from fastapi import APIRouter, FastAPI
from fastapi.openapi.utils import get_openapi
from fastapi.routing import APIRoute

from service.api.common import declare_storage_faults
from service.api.main import api_doc_router, api_router, root_router
from service.logs import setup_logging
from service.middleware import RequestContextMiddleware
from service.problems import Problem, install_handlers
from service.runtime import Runtime
from service.settings import Settings, get_settings

__all__ = ["create_app", "custom_generate_unique_id"]


def _version() -> str:
    try:
        return importlib.metadata.version("jawqc")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        return "0.0.0"


DESCRIPTION = """\
HTTP API of jawqc: parts, jaw designs, tolerance classes (Problem (2)), stateless admissibility
checks (Problem (1)) and scan inspections of machined gripper jaws.

Authenticate with an API key (`X-API-Key: <key>` or `Authorization: Bearer <key>`); roles
operator < engineer < admin. Errors are RFC 9457 `application/problem+json` with a stable
`type` (`urn:jawqc:problem:<kind>`); see docs/api.md for the catalogue.
"""


def custom_generate_unique_id(route: APIRoute) -> str:
    """Stable operation ids ``<tag>-<function name>`` (openapi.yaml is the contract)."""
    tag = route.tags[0] if route.tags else "root"
    return f"{tag}-{route.name}"


def create_app(settings: Settings | None = None) -> FastAPI:
    """The jawqc app for ``settings`` (default: the cached environment settings)."""
    settings = settings or get_settings()
    setup_logging(settings.log_level, settings.log_format)
    runtime = Runtime(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        runtime.start()
        try:
            yield
        finally:
            runtime.stop()

    app = FastAPI(
        title="jawqc",
        version=_version(),
        description=DESCRIPTION,
        lifespan=lifespan,
        generate_unique_id_function=custom_generate_unique_id,
        openapi_tags=[
            {"name": "parts", "description": "Parts (part numbers)."},
            {"name": "designs", "description": "Nominal jaw designs J_max of a part."},
            {
                "name": "tolerance-classes",
                "description": "Immutable tolerance classes [J_min, J_max].",
            },
            {"name": "admissibility", "description": "Stateless Problem (1) checks."},
            {"name": "inspections", "description": "Scan uploads and their verdicts."},
            {"name": "batches", "description": "Many scans in one upload, and their report."},
            {"name": "spc", "description": "Yield and process capability per class or design."},
            {"name": "jobs", "description": "Asynchronous work and its progress."},
            {"name": "webhooks", "description": "Signed MES push (Standard Webhooks; admin)."},
            {"name": "api-keys", "description": "API keys (admin)."},
            {"name": "operations", "description": "Health, readiness, metrics."},
        ],
    )
    app.state.runtime = runtime
    install_handlers(app)

    app.add_middleware(
        RequestContextMiddleware,
        metrics=runtime.metrics,
        max_json_bytes=settings.max_json_bytes,
        max_upload_bytes=settings.max_upload_bytes,
        max_batch_bytes=settings.max_batch_bytes,
        limiter=runtime.limiter,
        client_limit=runtime.limits.client,
    )

    # /v1 first: its reads are the hot path (routing tries candidates in order); the document
    # lists the routes in their documented order (root, then /v1 as api_doc_router has it)
    app.include_router(api_router, prefix="/v1")
    app.include_router(root_router)
    documented = APIRouter(generate_unique_id_function=custom_generate_unique_id)
    documented.include_router(root_router)
    documented.include_router(api_doc_router, prefix="/v1")

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title,
                version=app.version,
                description=app.description,
                routes=documented.routes,
                tags=app.openapi_tags,
            )
            schemas = schema.setdefault("components", {}).setdefault("schemas", {})
            schemas["Problem"] = Problem.model_json_schema()
            schemas.pop("HTTPValidationError", None)
            schemas.pop("ValidationError", None)
            declare_storage_faults(schema)
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app
