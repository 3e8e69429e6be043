"""What a per-inspection report shows, gathered once: :class:`ReportContext`.

The CSV, PDF and QIF renderers (:mod:`service.reports.to_csv`, :mod:`service.reports.to_pdf`,
:mod:`service.reports.to_qif`) take one context and return bytes; the registry
:data:`REPORT_FORMATS` names them with their media type and file extension, and the routers
and ``jawqc inspect --format`` derive their lists from it.

A context is built offline from an ``InspectionResult`` and its class file
(:func:`offline_context`: part and design names are the class file's labels) or, in the
service, from the stored rows (part and design names from the service's records). It holds
the result JSON (``InspectionResult.to_dict()``, docs/formats.md), the overlay data and the
class judged against. Inspections stored before the disposition existed get theirs from
:func:`core.scan.disposition.dispose`, so every FAIL report carries one.
"""

from __future__ import annotations

import datetime as dt
import importlib.metadata
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.nominal import NominalJaw
    from core.scan.pipeline import InspectionResult

__all__ = [
    "DEFAULT_METHODS",
    "REPORT_FORMATS",
    "ReportContext",
    "ReportFormat",
    "characteristic_records",
    "jawqc_version",
    "method_of",
    "offline_context",
    "report_format",
]

#: The measurement method of each characteristic kind as defined today (docs/formats.md). A
#: characteristic row that names its own ``method`` keeps it; these name today's definitions so
#: that a later change of a definition gets a new name and statistics never mix two methods.
DEFAULT_METHODS: dict[str, str] = {
    "lambda": "lambda/fit-1",
    "vertex_position": "vertex/fit-1",
    "profile": "profile/fit-1",
    "admissibility": "admissibility/problem1-1",
    "defect": "defect/fit-1",
}


def method_of(characteristic: Mapping[str, Any]) -> str:
    """The characteristic's ``method``, else today's default for its kind (``<kind>/fit-1``)."""
    method = characteristic.get("method")
    if method:
        return str(method)
    kind = str(characteristic.get("kind", ""))
    return DEFAULT_METHODS.get(kind, f"{kind}/fit-1")


def _number(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) and not isinstance(x, bool) else None


def characteristic_records(result: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The result's characteristics as the rows stored beside it (``characteristics`` table):
    ``name, kind, feature, method, value, lower, upper, U, decision, reason`` with the method
    of :func:`method_of`, in the result's order (SPC reads these; the migration that created
    the table backfilled older results with the same names)."""
    out: list[dict[str, Any]] = []
    for c in result.get("characteristics") or []:
        out.append(
            {
                "name": str(c["name"]),
                "kind": str(c.get("kind") or ""),
                "feature": str(c.get("feature") or ""),
                "method": method_of(c),
                "value": _number(c.get("value")),
                "lower": _number(c.get("lower")),
                "upper": _number(c.get("upper")),
                "U": _number(c.get("U")),
                "decision": str(c.get("decision") or ""),
                "reason": str(c.get("reason") or ""),
            }
        )
    return out


def jawqc_version() -> str:
    """The installed jawqc version (``0.0.0`` when run from a tree that is not installed)."""
    try:
        return importlib.metadata.version("jawqc")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        return "0.0.0"


@dataclass(frozen=True)
class ReportContext:
    """Everything a per-inspection report prints (W frame, mm; times UTC).

    Attributes
    ----------
    result : the inspection result JSON (``InspectionResult.to_dict()``).
    overlay : ``InspectionResult.overlay_data()`` JSON, or None (no picture).
    tclass : the tolerance class judged against (``result["class_revision"]``).
    inspection_id : the service's id, None offline.
    serial, station, operator, lot : as given with the scan (None when not given).
    inspected_at : aware UTC time of the inspection.
    part_name, design_name : from the service's records, offline from the class file.
    version : jawqc version that renders the report.
    """

    result: Mapping[str, Any]
    overlay: Mapping[str, Any] | None
    tclass: ToleranceClass
    inspected_at: dt.datetime
    inspection_id: str | None = None
    serial: str | None = None
    station: str | None = None
    operator: str | None = None
    lot: str | None = None
    part_name: str | None = None
    design_name: str | None = None
    version: str = ""

    @property
    def verdict(self) -> str:
        """``pass``, ``fail`` or ``inconclusive``."""
        return str(self.result["verdict"])

    @property
    def side(self) -> str:
        return str(self.result["side"])

    @property
    def characteristics(self) -> list[Mapping[str, Any]]:
        return list(self.result.get("characteristics", []))

    @cached_property
    def nominal(self) -> NominalJaw:
        """The nominal jaw of the inspected side (J_max, roles and limits of the class)."""
        from core.scan.nominal import nominal_from_class

        return nominal_from_class(self.tclass, "right" if self.side == "right" else "left")

    @cached_property
    def disposition(self) -> dict[str, Any] | None:
        """The result's ``disposition`` (on a FAIL); computed for results stored without one."""
        stored = self.result.get("disposition")
        if stored is not None:
            return dict(stored)
        if self.verdict != "fail":
            return None
        from core.scan.disposition import dispose

        disp = dispose(self.result, self.nominal)
        return None if disp is None else disp.to_dict()

    def action_for(self, name: str) -> Mapping[str, Any] | None:
        """The disposition action of characteristic ``name`` (None when it has none)."""
        for a in (self.disposition or {}).get("actions", []):
            if a.get("characteristic") == name:
                return dict(a)
        return None

    @property
    def timestamp(self) -> str:
        """``YYYY-MM-DDTHH:MM:SSZ`` (UTC, seconds)."""
        return self.inspected_at.astimezone(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")

    @property
    def file_stem(self) -> str:
        """A safe download name: serial or inspection id, letters, digits, ``-_.`` only."""
        raw = self.serial or self.inspection_id or "inspection"
        safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in raw)
        return safe.strip(".") or "inspection"


def offline_context(
    result: InspectionResult,
    tclass: ToleranceClass,
    *,
    serial: str | None = None,
    station: str | None = None,
    operator: str | None = None,
    lot: str | None = None,
    inspected_at: dt.datetime | None = None,
) -> ReportContext:
    """The context of an inspection run here and now (``jawqc inspect``): names from the class."""
    return ReportContext(
        result=result.to_dict(),
        overlay=result.overlay_data(tclass),
        tclass=tclass,
        inspected_at=inspected_at or dt.datetime.now(dt.UTC),
        serial=serial,
        station=station,
        operator=operator,
        lot=lot,
        part_name=tclass.part_name,
        design_name=tclass.design_name,
        version=jawqc_version(),
    )


@dataclass(frozen=True, slots=True)
class ReportFormat:
    """One per-inspection report format: ``name`` (``csv``), media type, file extension and
    the renderer ``render(context) -> bytes``."""

    name: str
    media_type: str
    extension: str
    description: str
    render: Callable[[ReportContext], bytes]


def _csv(ctx: ReportContext) -> bytes:
    from service.reports.to_csv import inspection_csv

    return inspection_csv(ctx)


def _pdf(ctx: ReportContext) -> bytes:
    from service.reports.to_pdf import inspection_pdf

    return inspection_pdf(ctx)


def _qif(ctx: ReportContext) -> bytes:
    from service.reports.to_qif import inspection_qif

    return inspection_qif(ctx)


#: The per-inspection report formats (routes ``report.<name>``, ``jawqc inspect --format``).
REPORT_FORMATS: tuple[ReportFormat, ...] = (
    ReportFormat(
        name="pdf",
        media_type="application/pdf",
        extension="pdf",
        description="one-page A4 report with sign-off block (PDF)",
        render=_pdf,
    ),
    ReportFormat(
        name="csv",
        media_type="text/csv",
        extension="csv",
        description="one row per characteristic (CSV, docs/formats.md)",
        render=_csv,
    ),
    ReportFormat(
        name="qif",
        media_type="application/xml",
        extension="qif",
        description="QIF 3.0 Results document (ISO 23952), valid against the official schema",
        render=_qif,
    ),
)


def report_format(name: str) -> ReportFormat:
    """The registered format called ``name`` (KeyError naming the known ones otherwise)."""
    for f in REPORT_FORMATS:
        if f.name == name:
            return f
    raise KeyError(f"unknown report format {name!r}; known: {[f.name for f in REPORT_FORMATS]}")
