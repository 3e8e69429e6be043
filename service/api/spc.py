"""SPC: ``GET /v1/tolerance-classes/{revision}/spc.{json,csv,pdf}`` and
``GET /v1/designs/{design_id}/spc.{json,csv,pdf}`` (every class revision of the design).

HTTP only: the filters are the list filters' names (``created_after`` inclusive,
``created_before`` exclusive, ``station``, ``lot``); :mod:`service.spc` reads the series and
computes the statistics (:mod:`core.spc`), the renderers in ``service/reports`` write them.
Rendering is CPU work in a ``def`` route; the session is closed before it starts.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import APIRouter, Query, Request, Response

from service import spc
from service.api.common import OPERATOR, problems
from service.api.downloads import download, download_content
from service.deps import SessionDep
from service.reports.spc_pdf import spc_pdf
from service.reports.spc_report import SpcReport, spc_csv, spc_json
from service.storage.repo import SpcFilter

__all__ = ["router"]

router = APIRouter(tags=["spc"])

After = Annotated[dt.datetime | None, Query(description="Inclusive, ISO 8601 (UTC if no offset)")]
Before = Annotated[dt.datetime | None, Query(description="Exclusive, ISO 8601 (UTC if no offset)")]
Station = Annotated[str | None, Query(description="Only inspections of this QC station")]
Lot = Annotated[str | None, Query(description="Only inspections of this production lot")]

_FORMATS: dict[str, tuple[str, str]] = {
    "json": (
        "application/json",
        "statistics, yields, formulas (JSON; `points=true` adds every value)",
    ),
    "csv": ("text/csv", "one row per series: n, mean, s, min, max, indices, limits (CSV)"),
    "pdf": ("application/pdf", "yields, capability table, run charts and I-MR charts (PDF)"),
}


def _render(fmt: str, report: SpcReport, points: bool) -> bytes:
    if fmt == "json":
        return spc_json(report, points=points)
    if fmt == "csv":
        return spc_csv(report)
    return spc_pdf(report)


def _answer(request: Request, fmt: str, report: SpcReport, points: bool, stem: str) -> Response:
    media, _ = _FORMATS[fmt]
    headers = (
        {} if fmt == "json" else {"Content-Disposition": f'attachment; filename="{stem}.{fmt}"'}
    )
    return download(request, _render(fmt, report, points), media, headers)


def _class_endpoint(fmt: str) -> Callable[..., Response]:
    def endpoint(
        revision: str,
        request: Request,
        session: SessionDep,
        created_after: After = None,
        created_before: Before = None,
        station: Station = None,
        lot: Lot = None,
        points: Annotated[bool, Query(description="JSON: include every value")] = False,
    ) -> Response:
        where = SpcFilter(spc.utc(created_after), spc.utc(created_before), station, lot)
        report = spc.class_spc(session=session, revision=revision, where=where)
        session.close()
        return _answer(request, fmt, report, points, f"spc-{revision[:12]}")

    endpoint.__name__ = f"get_class_spc_{fmt}"
    endpoint.__doc__ = f"SPC of one tolerance-class revision: {_FORMATS[fmt][1]}."
    return endpoint


def _design_endpoint(fmt: str) -> Callable[..., Response]:
    def endpoint(
        design_id: str,
        request: Request,
        session: SessionDep,
        created_after: After = None,
        created_before: Before = None,
        station: Station = None,
        lot: Lot = None,
        points: Annotated[bool, Query(description="JSON: include every value")] = False,
    ) -> Response:
        where = SpcFilter(spc.utc(created_after), spc.utc(created_before), station, lot)
        report = spc.design_spc(session=session, design_id=design_id, where=where)
        session.close()
        return _answer(request, fmt, report, points, f"spc-design-{design_id[:8]}")

    endpoint.__name__ = f"get_design_spc_{fmt}"
    endpoint.__doc__ = (
        f"SPC of every class revision of a design (a series and limits per revision): "
        f"{_FORMATS[fmt][1]}."
    )
    return endpoint


for _fmt, (_media, _what) in _FORMATS.items():
    _responses: dict[int | str, dict[str, Any]] = {
        **problems(404),
        **download_content(_media, _what),
    }
    router.add_api_route(
        f"/tolerance-classes/{{revision}}/spc.{_fmt}",
        _class_endpoint(_fmt),
        methods=["GET"],
        name=f"get_class_spc_{_fmt}",
        response_class=Response,
        dependencies=OPERATOR,
        responses=_responses,
    )
    router.add_api_route(
        f"/designs/{{design_id}}/spc.{_fmt}",
        _design_endpoint(_fmt),
        methods=["GET"],
        name=f"get_design_spc_{_fmt}",
        response_class=Response,
        dependencies=OPERATOR,
        responses=_responses,
    )
