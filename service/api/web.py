"""The operator page at ``/`` (static HTML; it asks for an API key before calling the API).

The file picker's filter (``{{scan_extensions}}`` in ``service/web/index.html``) is filled in
from the scan-format registry, so a new format shows up without editing the page.
"""

from __future__ import annotations

from importlib.resources import files

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

from core.scan.formats import file_extensions

__all__ = ["router"]

router = APIRouter(tags=["operations"], include_in_schema=False)


def _page() -> str:
    html = files("service.web").joinpath("index.html").read_text(encoding="utf-8")
    return html.replace("{{scan_extensions}}", ",".join(file_extensions()))


@router.get("/", response_class=HTMLResponse)
def operator_page() -> HTMLResponse:
    return HTMLResponse(_page(), headers={"Cache-Control": "no-cache"})
