"""Per-inspection reports: ``GET /v1/inspections/{id}/report.pdf|report.csv|report.qif``.

HTTP only: one route per format of :data:`service.reports.context.REPORT_FORMATS` (media
type and extension from the registry), the context from
:func:`service.inspection_reports.report_context` (404 unknown inspection, 409 until it is
completed), the bytes from the format's renderer. Rendering is CPU work in a ``def`` route
(thread pool); the request session is closed before it starts.
"""

from __future__ import annotations

from collections.abc import Callable

from fastapi import APIRouter, Request, Response

from service.api.common import OPERATOR, problems
from service.api.downloads import download, download_content
from service.deps import SessionDep
from service.inspection_reports import report_context
from service.reports.context import REPORT_FORMATS, ReportFormat

__all__ = ["router"]

router = APIRouter(prefix="/inspections", tags=["inspections"])


def _endpoint(fmt: ReportFormat) -> Callable[[str, Request, SessionDep], Response]:
    def endpoint(inspection_id: str, request: Request, session: SessionDep) -> Response:
        ctx = report_context(session=session, inspection_id=inspection_id)
        session.close()  # rendering is CPU work: no transaction stays open meanwhile
        body = fmt.render(ctx)
        name = f"{ctx.file_stem}.{fmt.extension}"
        return download(
            request,
            body,
            fmt.media_type,
            {"Content-Disposition": f'attachment; filename="{name}"'},
        )

    endpoint.__name__ = f"get_report_{fmt.name}"
    endpoint.__doc__ = (
        f"The inspection's report as {fmt.description} (409 until the inspection is completed)."
    )
    return endpoint


for _fmt in REPORT_FORMATS:
    router.add_api_route(
        f"/{{inspection_id}}/report.{_fmt.extension}",
        _endpoint(_fmt),
        methods=["GET"],
        name=f"get_report_{_fmt.name}",
        response_class=Response,
        dependencies=OPERATOR,
        responses={
            **problems(404, 409),
            **download_content(_fmt.media_type, _fmt.description),
        },
    )
