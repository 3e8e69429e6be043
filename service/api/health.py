"""Operations endpoints (no key): /healthz, /readyz, /metrics."""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel, Field

from service.deps import RuntimeDep
from service.storage.faults import StorageFault
from service.storage.health import probe_database

__all__ = ["router"]

router = APIRouter(tags=["operations"])


class Health(BaseModel):
    status: str


class Readiness(BaseModel):
    """Each check is ``ok`` or ``<problem kind>: <why>`` (the kinds of docs/api.md)."""

    status: Literal["ok", "unavailable"]
    database: str = Field(description="A real write (rolled back) and the database file check")
    data_dir: str = Field(description="Free space, and a block written, fsynced and removed")
    job_pool: str = Field(description="`ok`, `disabled` (no job threads here) or why not")
    free_bytes: int | None = Field(description="Bytes free in the data directory")


@router.get("/healthz", response_model=Health, summary="Process is alive")
def healthz() -> Health:
    return Health(status="ok")


def _check(probe: Callable[[], None]) -> str:
    try:
        probe()
        return "ok"
    except StorageFault as fault:
        return f"{fault.kind}: {fault}"
    except Exception as exc:  # a bug in a probe must not read as ready
        return f"error: {type(exc).__name__}: {exc}"


@router.get(
    "/readyz",
    response_model=Readiness,
    summary="A write would succeed: database, data directory and job pool",
    responses={503: {"model": Readiness, "description": "Not ready (`Retry-After`)"}},
)
def readyz(rt: RuntimeDep) -> JSONResponse:
    """Ready exactly when an upload would be stored: the database takes a real write (within
    min(busy timeout, 2 s) of lock wait) and is still the file opened, the data directory
    has `JAWQC_MIN_FREE_BYTES` free and takes a real write, and the job pool runs."""
    settings = rt.settings
    db_state = _check(
        lambda: probe_database(
            rt.db,
            wait=min(settings.database_busy_timeout_seconds, 2.0),
            min_free_bytes=settings.min_free_bytes,
        )
    )
    dir_state = _check(rt.blobs.probe)
    pool = rt.pool.health()
    pool_state = "disabled" if rt.pool.n == 0 else ("ok" if pool is None else f"error: {pool}")
    ok = db_state == "ok" and dir_state == "ok" and pool is None
    body = Readiness(
        status="ok" if ok else "unavailable",
        database=db_state,
        data_dir=dir_state,
        job_pool=pool_state,
        free_bytes=rt.blobs.free_bytes(),
    )
    headers = None if ok else {"Retry-After": "5"}
    return JSONResponse(body.model_dump(), status_code=200 if ok else 503, headers=headers)


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={200: {"content": {"text/plain": {}}, "description": "Prometheus text format"}},
)
def metrics(rt: RuntimeDep) -> Response:
    return Response(rt.metrics.render(), media_type="text/plain; version=0.0.4; charset=utf-8")
