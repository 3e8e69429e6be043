"""The operator page at ``/`` (static HTML; it asks for an API key before calling the API)."""

from __future__ import annotations

from importlib.resources import files

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

__all__ = ["router"]

router = APIRouter(tags=["operations"], include_in_schema=False)


@router.get("/", response_class=HTMLResponse)
def operator_page() -> HTMLResponse:
    html = files("service.web").joinpath("index.html").read_text(encoding="utf-8")
    return HTMLResponse(html, headers={"Cache-Control": "no-cache"})
