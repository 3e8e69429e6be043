"""Batch reports in the service: the stored rows -> a :class:`BatchReport`.

The routes ``/v1/batches/{id}/report.*`` call :func:`batch_report` with the request's session
and render it with a format of :data:`service.reports.batch_report.BATCH_REPORT_FORMATS`.
Items keep their manifest order; an item's characteristics come from its stored result, its
problem from the refusal or the rejected inspection's problem document, the part and design
names from the class's records. Overlay data (for the PDF's thumbnails) is loaded only for the
failed items and only when ``thumbnails`` is asked for.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from service.problems import not_found
from service.reports.batch_report import BatchItemReport, BatchReport
from service.reports.context import jawqc_version
from service.storage import repo
from service.storage.models import BatchItemRow, InspectionRow

__all__ = ["batch_report", "problem_text"]


def problem_text(problem: dict[str, Any] | None) -> str | None:
    """A problem document in one line: ``<type slug>: <detail>``."""
    if not problem:
        return None
    slug = str(problem.get("type", "")).rsplit(":", 1)[-1]
    detail = problem.get("detail") or problem.get("title") or ""
    return f"{slug}: {detail}" if slug else str(detail)


def _item(it: BatchItemRow, row: InspectionRow | None, thumbnails: bool) -> BatchItemReport:
    if row is None:
        state = "refused" if it.problem is not None else "queued"
        return BatchItemReport(
            position=it.position,
            file=it.file,
            serial=it.serial,
            side=it.side,
            station=it.station,
            operator=it.operator,
            lot=it.lot,
            state=state,
            problem=problem_text(it.problem),
        )
    result = row.result or {}
    failed = row.state == "completed" and row.verdict == "fail"
    return BatchItemReport(
        position=it.position,
        file=it.file,
        serial=it.serial,
        side=it.side,
        station=it.station,
        operator=it.operator,
        lot=it.lot,
        inspection_id=row.id,
        created_at=row.created_at,
        state=row.state,
        verdict=row.verdict,
        problem=problem_text(row.problem),
        characteristics=list(result.get("characteristics") or []),
        disposition=result.get("disposition"),
        overlay=row.overlay if thumbnails and failed else None,
    )


def batch_report(*, session: Session, batch_id: str, thumbnails: bool = False) -> BatchReport:
    """The report of a batch as it stands (404 unknown); running items show their state."""
    batch = repo.get_batch(session=session, batch_id=batch_id)
    if batch is None:
        raise not_found("batch", batch_id)
    items = repo.batch_items(session=session, batch_id=batch_id)
    rows = repo.inspections_by_id(
        session=session, inspection_ids=[i.inspection_id for i in items if i.inspection_id]
    )
    tclass = repo.get_class(session=session, revision=batch.class_revision)
    design = (
        None if tclass is None else repo.get_design(session=session, design_id=tclass.design_id)
    )
    part = None if design is None else repo.get_part(session=session, part_id=design.part_id)
    return BatchReport(
        items=[_item(i, rows.get(i.inspection_id or ""), thumbnails) for i in items],
        class_revision=batch.class_revision,
        batch_id=batch.id,
        part_name=None if part is None else part.name,
        design_name=None if design is None else design.name,
        created_at=batch.created_at,
        source=batch.source,
        version=jawqc_version(),
    )
