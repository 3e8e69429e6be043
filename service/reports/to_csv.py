"""CSV report of one inspection: one row per characteristic, stable columns (docs/formats.md).

RFC 4180 (comma, double quotes, CRLF), UTF-8, a header row. Numbers are written as Python's
shortest round-trip decimal (no rounding, so the CSV carries exactly the result's values);
absent values are empty cells. Text cells that a spreadsheet would run as a formula (starting
with ``=``, ``+``, ``@``, a tab or CR, or ``-`` when not a number) get a leading ``'``
(OWASP "CSV injection"): serials and reasons come from users and scans.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping
from typing import Any

from service.reports.context import ReportContext, method_of

__all__ = ["CSV_COLUMNS", "inspection_csv", "inspection_rows"]

#: The columns, in order (docs/formats.md "Inspection CSV"); new columns are only ever appended.
CSV_COLUMNS: tuple[str, ...] = (
    "inspection",
    "serial",
    "side",
    "class_revision",
    "verdict",
    "name",
    "kind",
    "feature",
    "method",
    "unit",
    "value",
    "lower",
    "upper",
    "U",
    "decision",
    "reason",
    "disposition",
    "disposition_action",
)

_FORMULA = ("=", "+", "@", "\t", "\r")


def _number(x: Any) -> str:
    if x is None:
        return ""
    v = float(x)
    return repr(v) if math.isfinite(v) else ""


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


def inspection_rows(ctx: ReportContext) -> list[dict[str, str]]:
    """The CSV rows as dicts keyed by :data:`CSV_COLUMNS` (one per characteristic)."""
    rows: list[dict[str, str]] = []
    for c in ctx.characteristics:
        act: Mapping[str, Any] = ctx.action_for(str(c["name"])) or {}
        rows.append(
            {
                "inspection": _text(ctx.inspection_id),
                "serial": _text(ctx.serial),
                "side": ctx.side,
                "class_revision": str(ctx.result.get("class_revision", "")),
                "verdict": ctx.verdict,
                "name": _text(c["name"]),
                "kind": _text(c.get("kind")),
                "feature": _text(c.get("feature")),
                "method": _text(method_of(c)),
                "unit": "1" if c.get("kind") == "admissibility" else "mm",
                "value": _number(c.get("value")),
                "lower": _number(c.get("lower")),
                "upper": _number(c.get("upper")),
                "U": _number(c.get("U")),
                "decision": str(c.get("decision", "")),
                "reason": _text(c.get("reason")),
                "disposition": str(act.get("category", "")),
                "disposition_action": _text(act.get("instruction")),
            }
        )
    return rows


def inspection_csv(ctx: ReportContext) -> bytes:
    """The CSV document (UTF-8 bytes, header row first)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(CSV_COLUMNS), lineterminator="\r\n")
    w.writeheader()
    w.writerows(inspection_rows(ctx))
    return buf.getvalue().encode("utf-8")
