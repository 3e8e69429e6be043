"""SPC use cases (reads only): a tolerance class's or a design's statistics from storage.

The router passes the request's session and the filters; this module resolves the scope
(404 for an unknown class or design), reads the characteristic values and the finished
inspections (``service.storage.repo.spc_values``, ``spc_inspections``: one query each) and
hands them to :func:`service.reports.spc_report.build_spc`. Rendering is the caller's.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import gc
from collections.abc import Iterator
from typing import Any

from sqlalchemy.orm import Session

from service.problems import not_found
from service.reports.spc_report import RevisionInfo, SpcReport, build_spc
from service.storage import repo
from service.storage.models import ToleranceClassRow

__all__ = ["class_spc", "design_spc", "utc"]


def _info(row: ToleranceClassRow) -> RevisionInfo:
    return RevisionInfo(row.revision, row.created_at, row.lambda_max, row.t_vertex, row.t_profile)


def _names(session: Session, design_id: str) -> dict[str, Any]:
    design = repo.get_design(session=session, design_id=design_id)
    part = None if design is None else repo.get_part(session=session, part_id=design.part_id)
    return {"design_id": design_id, "design_name": None if design is None else design.name,
            "part_name": None if part is None else part.name}  # fmt: skip


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while the rows are fetched and grouped.

    100 000 rows are about a million new objects (no cycles among them); the collector's
    passes over them took about 40 % of the time of an SPC request (measured on the bench_spc
    database). Reference counting still frees everything; the collector runs again afterwards
    (unless it was off before).
    """
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _report(
    session: Session, scope: dict[str, Any], rows: list[ToleranceClassRow], where: repo.SpcFilter
) -> SpcReport:
    revisions = [r.revision for r in rows]
    filters = {"created_after": where.created_after, "created_before": where.created_before,
               "station": where.station, "lot": where.lot}  # fmt: skip
    with _gc_paused():
        values = repo.spc_values(session=session, revisions=revisions, where=where)
        finished = repo.spc_inspections(session=session, revisions=revisions, where=where)
        return build_spc(
            scope=scope,
            filters=filters,
            revisions=[_info(r) for r in rows],
            values=values,
            inspections=finished,
        )


def class_spc(*, session: Session, revision: str, where: repo.SpcFilter) -> SpcReport:
    """SPC of one class revision (404 when there is none)."""
    row = repo.get_class(session=session, revision=revision)
    if row is None:
        raise not_found("tolerance class", revision)
    scope = {"kind": "class", "revision": revision, **_names(session, row.design_id)}
    return _report(session, scope, [row], where)


def design_spc(*, session: Session, design_id: str, where: repo.SpcFilter) -> SpcReport:
    """SPC of every class revision of a design (404 for an unknown design)."""
    if repo.get_design(session=session, design_id=design_id) is None:
        raise not_found("design", design_id)
    rows = repo.class_revisions_of_design(session=session, design_id=design_id)
    return _report(session, {"kind": "design", **_names(session, design_id)}, rows, where)


def utc(t: dt.datetime | None) -> dt.datetime | None:
    """A filter time as aware UTC (a time without offset is UTC)."""
    return None if t is None else (t.replace(tzinfo=dt.UTC) if t.tzinfo is None else t)
