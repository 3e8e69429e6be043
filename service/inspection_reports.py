"""Per-inspection reports in the service: the stored rows -> a :class:`ReportContext`.

The routes of :mod:`service.api.reports` call :func:`report_context` with the request's
session and render it with a format of :data:`service.reports.context.REPORT_FORMATS`. Part and
design names come from the service's records (the class's design row and its part row), the
class from its stored document; the time printed is the upload time (when the scan was
taken in), UTC. A report exists only for a completed inspection (409 otherwise).
"""

from __future__ import annotations

from sqlalchemy.orm import Session

from service.api.common import not_found
from service.jobs.tasks import load_class_doc
from service.problems import ProblemError
from service.reports.context import ReportContext, jawqc_version
from service.storage import repo

__all__ = ["report_context"]


def report_context(*, session: Session, inspection_id: str) -> ReportContext:
    """The report context of a completed inspection (404 unknown, 409 not completed)."""
    rows = repo.report_rows(session=session, inspection_id=inspection_id)
    if rows is None:
        raise not_found("inspection", inspection_id)
    row = rows.inspection
    if row.state != "completed" or row.result is None:
        raise ProblemError(
            409,
            "inspection-not-completed",
            "No report",
            f"the inspection is {row.state}; a report exists only for a completed inspection",
        )
    tc_row = rows.tolerance_class
    return ReportContext(
        result=row.result,
        overlay=row.overlay,
        tclass=load_class_doc(tc_row.revision, tc_row.document),
        inspected_at=row.created_at,
        inspection_id=row.id,
        serial=row.serial,
        station=row.station,
        operator=row.operator,
        lot=getattr(row, "lot", None),  # the lot column comes with the storage of issue 13
        part_name=None if rows.part is None else rows.part.name,
        design_name=None if rows.design is None else rows.design.name,
        version=jawqc_version(),
    )
