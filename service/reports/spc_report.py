"""SPC of a tolerance class or a design: the series, their statistics, the yields (data + JSON, CSV).

:func:`build_spc` turns the stored rows (``service.storage.repo.spc_values`` and
``spc_inspections``: plain tuples in time order) into an :class:`SpcReport`; the statistics
are :func:`core.spc.series_stats`. A *series* is one characteristic name measured by one
method under one class revision, in time order: series never mix methods (a new definition
gets a new method name) nor revisions (each revision has its own limits). For a design the
revisions of all its classes are reported side by side (``revision`` on every series, limits
per revision). ``admissibility`` is an attribute (0/1): its series gets decision counts but no
capability indices. Values that could not be measured (null) are counted in ``n_missing``.

JSON (``spc.json``) and CSV (``spc.csv``, one row per series) are rendered here, the PDF in
:mod:`service.reports.spc_pdf`. Documented in docs/formats.md ("SPC").
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import json
import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Any

import numpy as np

from core.spc import (
    DEFAULT_RULES,
    FORMULAS,
    SeriesStats,
    SpcRules,
    YieldRow,
    series_stats,
    yield_rows,
)

__all__ = [
    "ATTRIBUTE_KINDS",
    "SPC_CSV_COLUMNS",
    "RevisionInfo",
    "Series",
    "SpcReport",
    "build_spc",
    "spc_csv",
    "spc_document",
    "spc_json",
]

#: kinds whose value is a 0/1 attribute, not a measured quantity (no capability indices)
ATTRIBUTE_KINDS = frozenset({"admissibility"})

#: spc.csv columns, in order (docs/formats.md); new ones are only appended
SPC_CSV_COLUMNS: tuple[str, ...] = (
    "revision",
    "name",
    "kind",
    "feature",
    "method",
    "unit",
    "lower",
    "upper",
    "n",
    "n_missing",
    "conform",
    "nonconform",
    "inconclusive",
    "mean",
    "s",
    "min",
    "max",
    "sigma_within",
    "cp",
    "cpk",
    "cpu",
    "cpl",
    "pp",
    "ppk",
    "ppu",
    "ppl",
    "index_note",
    "i_lcl",
    "i_ucl",
    "mr_ucl",
    "provisional",
    "out_of_control",
    "first",
    "last",
)


@dataclass(frozen=True, slots=True)
class RevisionInfo:
    """A class revision reported on: its limits and when it was stored."""

    revision: str
    created_at: dt.datetime
    lambda_max: float | None
    t_vertex: float
    t_profile: float


@dataclass(frozen=True, slots=True)
class Series:
    """One series (module docstring) with its values in time order."""

    revision: str
    name: str
    kind: str
    feature: str
    method: str
    lower: float | None
    upper: float | None
    times: list[dt.datetime]
    values: list[float]
    inspections: list[str]
    n_missing: int
    decisions: dict[str, int]
    stats: SeriesStats | None

    @property
    def unit(self) -> str:
        return "1" if self.kind in ATTRIBUTE_KINDS else "mm"

    def to_dict(self, *, points: bool) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "revision": self.revision,
            "name": self.name,
            "kind": self.kind,
            "feature": self.feature,
            "method": self.method,
            "unit": self.unit,
            "lower": self.lower,
            "upper": self.upper,
            "n_missing": self.n_missing,
            "decisions": dict(self.decisions),
            "first": _iso(self.times[0]) if self.times else None,
            "last": _iso(self.times[-1]) if self.times else None,
            "stats": None if self.stats is None else self.stats.to_dict(),
        }
        if points:
            doc["points"] = {
                "created_at": [_iso(t) for t in self.times],
                "value": list(self.values),
                "inspection": list(self.inspections),
            }
        return doc


@dataclass(frozen=True, slots=True)
class SpcReport:
    """SPC of one scope: ``scope`` is ``{"kind": "class", "revision"}`` or ``{"kind": "design",
    "design_id"}`` plus the names printed (part, design)."""

    scope: dict[str, Any]
    filters: dict[str, Any]
    revisions: list[RevisionInfo]
    series: list[Series]
    yield_total: YieldRow
    yield_by_station: list[YieldRow]
    yield_by_day: list[YieldRow]
    rules: SpcRules
    generated_at: dt.datetime
    notes: list[str] = field(default_factory=list)

    @property
    def title(self) -> str:
        s = self.scope
        what = s.get("design_name") or s.get("design_id") or ""
        if s.get("kind") == "class":
            return f"SPC of class {str(s.get('revision', ''))[:12]} ({what})"
        return f"SPC of design {what} ({len(self.revisions)} class revisions)"


def _iso(t: dt.datetime) -> str:
    return t.astimezone(dt.UTC).isoformat().replace("+00:00", "Z")


def _mode(xs: Iterable[float | None]) -> float | None:
    """The most common limit of a series (it is one value within a class revision)."""
    common = Counter(xs).most_common(1)
    return common[0][0] if common else None


def build_spc(
    *,
    scope: Mapping[str, Any],
    filters: Mapping[str, Any],
    revisions: Sequence[RevisionInfo],
    values: Iterable[Sequence[Any]],
    inspections: Iterable[Sequence[Any]],
    rules: SpcRules = DEFAULT_RULES,
    now: dt.datetime | None = None,
) -> SpcReport:
    """The report from the stored rows (module docstring).

    ``values``: ``(inspection_id, class_revision, name, kind, feature, method, value, lower,
    upper, decision)`` in any order; ``inspections``: ``(id, created_at, station,
    class_revision, state, verdict)`` of the finished inspections in time order (their order
    is the series' order).
    """
    recs = list(inspections)
    rank = {r[0]: k for k, r in enumerate(recs)}
    order = {r.revision: i for i, r in enumerate(revisions)}
    rows = list(values)
    series: list[Series] = []
    if rows:
        # columns at C speed, then one integer code per series and numpy masks: 100 000 rows
        # cost a few tens of ms, not a Python loop over every row
        cols = [list(map(itemgetter(k), rows)) for k in range(10)]
        ident, rev_c, name_c, kind_c, feat_c, meth_c, val_c, lo_c, hi_c, dec_c = cols
        keys = list(zip(rev_c, name_c, meth_c, strict=True))
        code_of = {k: c for c, k in enumerate(dict.fromkeys(keys))}
        codes = np.array([code_of[k] for k in keys], dtype=np.int64)
        x = np.array(val_c, dtype=np.float64)  # (None -> nan)
        pos = np.array([rank.get(i, -1) for i in ident], dtype=np.int64)
        ids = np.array(ident, dtype=object)
        decs, los, his = (np.array(col, dtype=object) for col in (dec_c, lo_c, hi_c))
        by_code = np.argsort(codes, kind="stable")
        bounds = np.searchsorted(codes[by_code], np.arange(len(code_of) + 1))
        for (rev, name, method), c in sorted(
            code_of.items(), key=lambda kv: order.get(kv[0][0], 0)
        ):
            members = by_code[bounds[c] : bounds[c + 1]]
            first = int(members[0])
            # (a value of an inspection the second query did not see is left out: no time)
            ok = members[np.isfinite(x[members]) & (pos[members] >= 0)]
            ok = ok[np.argsort(pos[ok], kind="stable")]
            vals = x[ok].tolist()
            lower, upper = _mode(los[members].tolist()), _mode(his[members].tolist())
            kind = str(kind_c[first])
            stats = None
            if kind not in ATTRIBUTE_KINDS:
                stats = series_stats(vals, lower=lower, upper=upper, rules=rules)
            decisions = dict.fromkeys(("conform", "nonconform", "inconclusive"), 0)
            decisions.update(Counter(decs[members].tolist()))
            series.append(
                Series(
                    revision=rev,
                    name=name,
                    kind=kind,
                    feature=str(feat_c[first]),
                    method=method,
                    lower=lower,
                    upper=upper,
                    times=[recs[p][1] for p in pos[ok].tolist()],
                    values=vals,
                    inspections=ids[ok].tolist(),
                    n_missing=len(members) - len(ok),
                    decisions=decisions,
                    stats=stats,
                )
            )
    verdicts = [(r[5] if r[4] == "completed" else None) for r in recs]
    total = yield_rows(("all", v) for v in verdicts)
    notes = []
    if len({s.method for s in series if s.kind == "lambda"}) > 1:
        notes.append("lambda was measured by more than one method: one series per method")
    return SpcReport(
        scope=dict(scope),
        filters={k: (_iso(v) if isinstance(v, dt.datetime) else v) for k, v in filters.items()},
        revisions=list(revisions),
        series=series,
        yield_total=total[0] if total else YieldRow("all", 0, 0, 0, 0),
        yield_by_station=yield_rows(
            (r[2] or "(none)", v) for r, v in zip(recs, verdicts, strict=True)
        ),
        yield_by_day=yield_rows(
            (r[1].astimezone(dt.UTC).date().isoformat(), v)
            for r, v in zip(recs, verdicts, strict=True)
        ),
        rules=rules,
        generated_at=now or dt.datetime.now(dt.UTC),
        notes=notes,
    )


def spc_document(report: SpcReport, *, points: bool = False) -> dict[str, Any]:
    """The spc.json document (``points``: also every value with its time and inspection)."""
    return {
        "scope": report.scope,
        "filters": report.filters,
        "generated_at": _iso(report.generated_at),
        "revisions": [
            {
                "revision": r.revision,
                "created_at": _iso(r.created_at),
                "lambda_max": r.lambda_max,
                "t_vertex": r.t_vertex,
                "t_profile": r.t_profile,
            }
            for r in report.revisions
        ],
        "rules": {
            "min_n_index": report.rules.min_n_index,
            "min_n_limits": report.rules.min_n_limits,
        },
        "formulas": FORMULAS,
        "yield": {
            "total": report.yield_total.to_dict(),
            "by_station": [r.to_dict() for r in report.yield_by_station],
            "by_day": [r.to_dict() for r in report.yield_by_day],
        },
        "series": [s.to_dict(points=points) for s in report.series],
        "notes": report.notes,
    }


def spc_json(report: SpcReport, *, points: bool = False) -> bytes:
    """:func:`spc_document` as UTF-8 JSON."""
    return (json.dumps(spc_document(report, points=points), allow_nan=False) + "\n").encode()


def _num(x: float | None) -> str:
    return "" if x is None or not math.isfinite(x) else repr(float(x))


def spc_csv(report: SpcReport) -> bytes:
    """One row per series (:data:`SPC_CSV_COLUMNS`); RFC 4180, CRLF, UTF-8."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow(SPC_CSV_COLUMNS)
    for s in report.series:
        st = s.stats
        idx = {
            k: (None if st is None else getattr(st, k))
            for k in ("cp", "cpk", "cpu", "cpl", "pp", "ppk", "ppu", "ppl")
        }
        reasons = sorted(
            {
                i.reason
                for i in idx.values()
                if i is not None and i.value is None and i.reason and not i.reason.startswith("no ")
            }
        )
        note = "attribute (0/1): no index" if st is None else "; ".join(reasons)
        w.writerow(
            [
                s.revision,
                s.name,
                s.kind,
                s.feature,
                s.method,
                s.unit,
                _num(s.lower),
                _num(s.upper),
                len(s.values),
                s.n_missing,
                s.decisions.get("conform", 0),
                s.decisions.get("nonconform", 0),
                s.decisions.get("inconclusive", 0),
                *(
                    _num(None if st is None else getattr(st, k))
                    for k in ("mean", "s", "min", "max", "sigma_within")
                ),
                *(_num(None if i is None else i.value) for i in idx.values()),
                note,
                _num(None if st is None or st.individuals is None else st.individuals.lcl),
                _num(None if st is None or st.individuals is None else st.individuals.ucl),
                _num(None if st is None or st.moving_range is None else st.moving_range.ucl),
                "" if st is None else str(st.provisional).lower(),
                "" if st is None else len(st.out_of_control),
                _iso(s.times[0]) if s.times else "",
                _iso(s.times[-1]) if s.times else "",
            ]
        )
    return buf.getvalue().encode("utf-8")
