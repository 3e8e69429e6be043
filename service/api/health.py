"""Operations endpoints (no key): /healthz, /readyz, /metrics."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel

from service.deps import RuntimeDep

__all__ = ["router"]

router = APIRouter(tags=["operations"])


class Health(BaseModel):
    status: str


class Readiness(BaseModel):
    status: str
    database: str
    data_dir: str


@router.get("/healthz", response_model=Health, summary="Process is alive")
def healthz() -> Health:
    return Health(status="ok")


@router.get(
    "/readyz",
    response_model=Readiness,
    summary="Database answers and the data directory is writable",
    responses={503: {"model": Readiness, "description": "Not ready"}},
)
def readyz(rt: RuntimeDep) -> JSONResponse:
    try:
        rt.db.ping()
        db_state = "ok"
    except Exception as exc:
        db_state = f"error: {type(exc).__name__}"
    dir_state = "ok" if rt.blobs.writable() else "error: not writable"
    ok = db_state == "ok" and dir_state == "ok"
    body = Readiness(status="ok" if ok else "unavailable", database=db_state, data_dir=dir_state)
    return JSONResponse(body.model_dump(), status_code=200 if ok else 503)


@router.get(
    "/metrics",
    summary="Prometheus metrics",
    response_class=Response,
    responses={200: {"content": {"text/plain": {}}, "description": "Prometheus text format"}},
)
def metrics(rt: RuntimeDep) -> Response:
    return Response(rt.metrics.render(), media_type="text/plain; version=0.0.4; charset=utf-8")
