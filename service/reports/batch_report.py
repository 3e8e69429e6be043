"""Batch report: one row per item (CSV, JSON) and the shift's PDF, from one :class:`BatchReport`.

The service builds the report from its records (service/batch_report.py), ``jawqc batch``
from the inspections it ran; both render with the registry :data:`BATCH_REPORT_FORMATS`
(``csv``, ``pdf``, ``json``), so the columns are the same. Columns (docs/formats.md "Batch
CSV"; new ones are only appended): :data:`FIXED_COLUMNS`, then one column per λ
characteristic (``lambda:R1.p``, …) and per profile (``profile:R1``, …) of the batch, in the
order the results list them (both jaw sides when the batch holds both), then the worst
characteristic (:func:`worst_characteristic`) as ``worst``, ``worst_value``, ``worst_limit``.
Text cells that a spreadsheet would run as a formula get a leading ``'`` (as in the
inspection CSV).
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "BATCH_REPORT_FORMATS",
    "FIXED_COLUMNS",
    "WORST_COLUMNS",
    "BatchItemReport",
    "BatchReport",
    "BatchReportFormat",
    "batch_csv",
    "batch_document",
    "batch_json",
    "batch_report_format",
    "batch_rows",
    "worst_characteristic",
]

#: the first columns of the batch CSV, in order (issue 13)
FIXED_COLUMNS: tuple[str, ...] = (
    "batch",
    "inspection",
    "file",
    "serial",
    "side",
    "station",
    "operator",
    "lot",
    "created_at",
    "state",
    "verdict",
    "problem",
)
WORST_COLUMNS: tuple[str, ...] = ("worst", "worst_value", "worst_limit")
_FORMULA = ("=", "+", "@", "\t", "\r")
_RANK = {"nonconform": 0, "inconclusive": 1, "conform": 2}


@dataclass(frozen=True, slots=True)
class BatchItemReport:
    """One item: its manifest row, its inspection's state and verdict, the result's
    characteristics (docs/formats.md) or the problem that kept it from a verdict.

    ``state``: ``queued``, ``running``, ``completed``, ``rejected`` (accepted but not
    inspectable) or ``refused`` (the scan was not accepted, e.g. unreadable).
    """

    position: int
    file: str
    serial: str
    side: str
    station: str | None = None
    operator: str | None = None
    lot: str | None = None
    inspection_id: str | None = None
    created_at: dt.datetime | None = None
    state: str = "queued"
    verdict: str | None = None
    problem: str | None = None
    characteristics: Sequence[Mapping[str, Any]] = ()
    disposition: Mapping[str, Any] | None = None
    overlay: Mapping[str, Any] | None = None

    @property
    def failing(self) -> list[Mapping[str, Any]]:
        """The nonconforming characteristics."""
        return [c for c in self.characteristics if c.get("decision") == "nonconform"]

    @property
    def passed(self) -> bool:
        return self.state == "completed" and self.verdict == "pass"


@dataclass(frozen=True, slots=True)
class BatchReport:
    """A batch and its items (``batch_id`` None offline)."""

    items: Sequence[BatchItemReport]
    class_revision: str
    batch_id: str | None = None
    part_name: str | None = None
    design_name: str | None = None
    created_at: dt.datetime | None = None
    source: str | None = None
    version: str = ""
    generated_at: dt.datetime = field(default_factory=lambda: dt.datetime.now(dt.UTC))

    def counts(self) -> dict[str, dict[str, int]]:
        """Items by state and by verdict (every key present)."""
        by_state = dict.fromkeys(("queued", "running", "completed", "rejected", "refused"), 0)
        by_verdict = dict.fromkeys(("pass", "fail", "inconclusive"), 0)
        for it in self.items:
            by_state[it.state] = by_state.get(it.state, 0) + 1
            if it.state == "completed" and it.verdict in by_verdict:
                by_verdict[it.verdict] += 1
        return {"by_state": by_state, "by_verdict": by_verdict}

    @property
    def judged(self) -> int:
        return sum(self.counts()["by_verdict"].values())

    @property
    def yield_(self) -> float | None:
        """pass / judged (rejected and refused scans have no verdict)."""
        judged = self.judged
        return None if judged == 0 else self.counts()["by_verdict"]["pass"] / judged

    @property
    def all_passed(self) -> bool:
        """True when every item passed (the exit code 0 of ``jawqc batch``)."""
        return bool(self.items) and all(it.passed for it in self.items)

    def value_columns(self) -> list[str]:
        """The λ and profile characteristic names of the batch, λ first, in result order."""
        names: dict[str, list[str]] = {"lambda": [], "profile": []}
        for it in self.items:
            for c in it.characteristics:
                kind, name = str(c.get("kind")), str(c.get("name"))
                if kind in names and name not in names[kind]:
                    names[kind].append(name)
        return names["lambda"] + names["profile"]


def _margin(c: Mapping[str, Any]) -> tuple[float, float | None]:
    """(margin to the nearest limit relative to the tolerance, that limit); negative = beyond."""
    v, lo, hi = c.get("value"), c.get("lower"), c.get("upper")
    if v is None:
        return math.inf, hi if hi is not None else lo
    v = float(v)
    if c.get("kind") == "admissibility":
        return (-1.0 if c.get("decision") == "nonconform" else math.inf), lo
    if lo is not None and hi is not None:
        width = max(float(hi) - float(lo), 1e-12)
        to_lo, to_hi = (v - float(lo)) / width, (float(hi) - v) / width
        return (to_lo, float(lo)) if to_lo < to_hi else (to_hi, float(hi))
    if hi is not None:
        return (float(hi) - v) / max(abs(float(hi)), 1e-12), float(hi)
    if lo is not None:
        return (v - float(lo)) / max(abs(float(lo)), 1e-12), float(lo)
    return math.inf, None


def worst_characteristic(
    characteristics: Sequence[Mapping[str, Any]],
) -> tuple[Mapping[str, Any], float | None] | None:
    """The characteristic nearest to (or furthest beyond) its limit, with that limit.

    Order: nonconforming before inconclusive before conforming; within a decision the
    smallest margin to the nearest limit relative to the tolerance (λ: of [0, λ_max];
    one-sided limits: of the limit); an unmeasured inconclusive one comes after the measured
    inconclusive ones. None when there are no characteristics.
    """
    best: tuple[tuple[int, float], Mapping[str, Any], float | None] | None = None
    for c in characteristics:
        margin, limit = _margin(c)
        if c.get("value") is None and c.get("decision") == "conform":
            continue
        key = (_RANK.get(str(c.get("decision")), 3), margin)
        if best is None or key < best[0]:
            best = (key, c, limit)
    return None if best is None else (best[1], best[2])


def _text(x: Any) -> str:
    s = "" if x is None else str(x)
    if s.startswith(_FORMULA) or (s.startswith("-") and not _is_number(s)):
        return "'" + s
    return s


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _number(x: Any) -> str:
    if x is None:
        return ""
    v = float(x)
    return repr(v) if math.isfinite(v) else ""


def _iso(t: dt.datetime | None) -> str:
    return "" if t is None else t.astimezone(dt.UTC).isoformat().replace("+00:00", "Z")


def batch_rows(report: BatchReport) -> tuple[list[str], list[dict[str, str]]]:
    """The CSV header and rows (one per item, manifest order)."""
    cols = report.value_columns()
    header = [*FIXED_COLUMNS, *cols, *WORST_COLUMNS]
    rows = []
    for it in report.items:
        by_name = {str(c.get("name")): c for c in it.characteristics}
        worst = worst_characteristic(it.characteristics)
        row = {
            "batch": report.batch_id or "",
            "inspection": it.inspection_id or "",
            "file": _text(it.file),
            "serial": _text(it.serial),
            "side": it.side,
            "station": _text(it.station),
            "operator": _text(it.operator),
            "lot": _text(it.lot),
            "created_at": _iso(it.created_at),
            "state": it.state,
            "verdict": (it.verdict or "") if it.state == "completed" else "",
            "problem": _text(it.problem),
        }
        for name in cols:
            row[name] = _number(by_name[name].get("value")) if name in by_name else ""
        row["worst"] = "" if worst is None else _text(worst[0].get("name"))
        row["worst_value"] = "" if worst is None else _number(worst[0].get("value"))
        row["worst_limit"] = "" if worst is None else _number(worst[1])
        rows.append(row)
    return header, rows


def batch_csv(report: BatchReport) -> bytes:
    """The batch CSV (UTF-8, RFC 4180, CRLF, header row)."""
    header, rows = batch_rows(report)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=header, lineterminator="\r\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue().encode("utf-8")


def batch_document(report: BatchReport) -> dict[str, Any]:
    """The batch JSON: the summary, the CSV's columns per item, and each item's
    characteristics and disposition."""
    _, rows = batch_rows(report)
    items = []
    for it, row in zip(report.items, rows, strict=True):
        worst = worst_characteristic(it.characteristics)
        items.append(
            {
                "position": it.position,
                "file": it.file,
                "serial": it.serial,
                "side": it.side,
                "station": it.station,
                "operator": it.operator,
                "lot": it.lot,
                "inspection": it.inspection_id,
                "created_at": _iso(it.created_at) or None,
                "state": it.state,
                "verdict": it.verdict if it.state == "completed" else None,
                "problem": it.problem,
                "values": {
                    k: json.loads(v) if v else None
                    for k, v in row.items()
                    if k in report.value_columns()
                },
                "worst": None
                if worst is None
                else {
                    "name": worst[0].get("name"),
                    "value": worst[0].get("value"),
                    "limit": worst[1],
                    "decision": worst[0].get("decision"),
                },
                "characteristics": [dict(c) for c in it.characteristics],
                "disposition": None if it.disposition is None else dict(it.disposition),
            }
        )
    return {
        "batch": report.batch_id,
        "class_revision": report.class_revision,
        "part_name": report.part_name,
        "design_name": report.design_name,
        "created_at": _iso(report.created_at) or None,
        "source": report.source,
        "counts": report.counts(),
        "judged": report.judged,
        "yield": report.yield_,
        "all_passed": report.all_passed,
        "items": items,
    }


def batch_json(report: BatchReport) -> bytes:
    return (json.dumps(batch_document(report), indent=2, allow_nan=False) + "\n").encode()


@dataclass(frozen=True, slots=True)
class BatchReportFormat:
    """One batch report format; ``thumbnails``: the renderer draws the failures' overlays."""

    name: str
    media_type: str
    extension: str
    description: str
    render: Callable[[BatchReport], bytes]
    thumbnails: bool = False


def _pdf(report: BatchReport) -> bytes:
    from service.reports.batch_pdf import batch_pdf

    return batch_pdf(report)


#: the batch report formats (routes ``/v1/batches/{id}/report.<ext>``, ``jawqc batch -o``)
BATCH_REPORT_FORMATS: tuple[BatchReportFormat, ...] = (
    BatchReportFormat(
        "csv", "text/csv", "csv", "one row per item (CSV, docs/formats.md)", batch_csv
    ),
    BatchReportFormat(
        "pdf",
        "application/pdf",
        "pdf",
        "summary with yield chart, failures with overlay thumbnails, one line per item (PDF)",
        _pdf,
        thumbnails=True,
    ),
    BatchReportFormat(
        "json",
        "application/json",
        "json",
        "the batch with every item's values and characteristics (JSON)",
        batch_json,
    ),
)


def batch_report_format(name: str) -> BatchReportFormat:
    """The registered format called ``name`` (KeyError naming the known ones otherwise)."""
    for f in BATCH_REPORT_FORMATS:
        if f.name == name:
            return f
    known = [f.name for f in BATCH_REPORT_FORMATS]
    raise KeyError(f"unknown batch report format {name!r}; known: {known}")
