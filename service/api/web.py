"""The operator page at ``/`` and its static ES modules and style sheet under ``/web/``.

The page (``service/web/index.html``, plain HTML and ES modules, no build step) asks for an
API key before calling the API. The file picker's filter (``{{scan_extensions}}``) is filled
in from the scan-format registry, so a new format shows up without editing the page. Only
the files shipped in the ``service.web`` package are served, looked up by name in that fixed
set: a request never becomes a path.
"""

from __future__ import annotations

from functools import lru_cache
from importlib.resources import files

from fastapi import APIRouter
from fastapi.responses import HTMLResponse, Response

from core.scan.formats import file_extensions
from service.problems import not_found

__all__ = ["router"]

router = APIRouter(tags=["operations"], include_in_schema=False)

_MEDIA = {".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8"}


def _page() -> str:
    html = files("service.web").joinpath("index.html").read_text(encoding="utf-8")
    return html.replace("{{scan_extensions}}", ",".join(file_extensions()))


@lru_cache(maxsize=1)
def _assets() -> dict[str, tuple[bytes, str]]:
    """name -> (content, media type) of every .js/.css file of the package."""
    out: dict[str, tuple[bytes, str]] = {}
    for entry in files("service.web").iterdir():
        suffix = "." + entry.name.rsplit(".", 1)[-1] if "." in entry.name else ""
        if entry.is_file() and suffix in _MEDIA:
            out[entry.name] = (entry.read_bytes(), _MEDIA[suffix])
    return out


@router.get("/", response_class=HTMLResponse)
def operator_page() -> HTMLResponse:
    return HTMLResponse(_page(), headers={"Cache-Control": "no-cache"})


@router.get("/web/{name}")
def operator_asset(name: str) -> Response:
    found = _assets().get(name)
    if found is None:
        raise not_found("page asset", name)
    content, media = found
    return Response(content, media_type=media, headers={"Cache-Control": "no-cache"})
