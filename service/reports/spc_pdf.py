"""SPC report as PDF (reportlab): yields, capability table, run charts, I-MR charts, method.

Page 1: the scope (part, design, class revisions and their limits), the filters, the yield
(total, by station and by day, each with a bar chart), the capability table (one row per
series: n, mean, s, min, max, Cp, Cpk, Pp, Ppk; an absent index is a dash with its reason
below the table). Then run charts of lambda per tip and of the profile per face (one line per
tip or face, across every revision of the scope, specification limits drawn over each
revision's span), then for each measured series its individuals chart and moving-range chart
with centre line and control limits (points outside in red), then the method: the formulas
and the minimum n. Text is real text (``pdftotext``); the same report renders to the same
bytes apart from its ``generated_at``.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from typing import Any

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.units import mm
from reportlab.platypus import KeepTogether, Paragraph, SimpleDocTemplate, Spacer, Table, TableStyle

from core.spc import FORMULAS, Index, YieldRow
from service.reports.charts import HLine, Trace, bar_chart, line_chart
from service.reports.context import jawqc_version
from service.reports.pdf_kit import DASH, clean, esc, numbered_canvas, styles
from service.reports.spc_report import Series, SpcReport

__all__ = ["spc_pdf"]

_MARGIN = 12 * mm
_WIDTH = A4[0] - 2 * _MARGIN
_TABLE = TableStyle(
    [
        ("FONTNAME", (0, 0), (-1, 0), "Helvetica-Bold"),
        ("FONTSIZE", (0, 0), (-1, -1), 6.8),
        ("LEADING", (0, 0), (-1, -1), 8),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#e8e8e8")),
        ("LINEBELOW", (0, 0), (-1, -1), 0.25, colors.HexColor("#cccccc")),
        ("TOPPADDING", (0, 0), (-1, -1), 1),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1),
        ("LEFTPADDING", (0, 0), (-1, -1), 2),
        ("RIGHTPADDING", (0, 0), (-1, -1), 2),
    ]
)


def _f(x: float | None, digits: int = 4) -> str:
    return DASH if x is None else f"{x:.{digits}g}"


def _pct(x: float | None) -> str:
    return DASH if x is None else f"{100 * x:.1f}%"


def _yield_table(title: str, rows: Sequence[YieldRow]) -> Table:
    data: list[list[Any]] = [[title, "pass", "fail", "inconcl.", "rejected", "judged", "yield"]]
    data += [
        [clean(r.key), r.passed, r.failed, r.inconclusive, r.rejected, r.judged, _pct(r.yield_)]
        for r in rows
    ]
    t = Table(data, colWidths=[24 * mm] + [10.5 * mm] * 6, repeatRows=1)
    t.setStyle(_TABLE)
    return t


def _idx(i: Index, notes: dict[str, int]) -> str:
    if i.value is not None:
        return f"{i.value:.2f}"
    if not i.reason or i.reason.startswith("no ") or "one-sided" in i.reason:
        return DASH
    k = notes.setdefault(i.reason, len(notes) + 1)
    return f"{DASH} ({k})"


def _capability(report: SpcReport, st: dict[str, Any]) -> list[Any]:
    notes: dict[str, int] = {}
    short = len(report.revisions) > 1
    head = ["revision"] if short else []
    data: list[list[Any]] = [
        [
            *head,
            "characteristic",
            "method",
            "n",
            "miss",
            "mean",
            "s",
            "min",
            "max",
            "Cp",
            "Cpk",
            "Pp",
            "Ppk",
            "NC",
        ]
    ]
    for s in report.series:
        st_ = s.stats
        rev = [s.revision[:8]] if short else []
        if st_ is None:
            row = [
                *rev,
                s.name,
                s.method,
                len(s.values),
                s.n_missing,
                *([DASH] * 8),
                s.decisions.get("nonconform", 0),
            ]
        else:
            row = [
                *rev,
                s.name,
                s.method,
                st_.n,
                s.n_missing,
                _f(st_.mean),
                _f(st_.s),
                _f(st_.min),
                _f(st_.max),
                _idx(st_.cp, notes),
                _idx(st_.cpk, notes),
                _idx(st_.pp, notes),
                _idx(st_.ppk, notes),
                s.decisions.get("nonconform", 0),
            ]
        data.append([clean(c) if isinstance(c, str) else c for c in row])
    widths = ([14 * mm] if short else []) + [24 * mm, 29 * mm, 8 * mm, 8 * mm]
    widths += [13 * mm] * 4 + [11 * mm] * 4 + [7 * mm]
    t = Table(data, colWidths=widths, repeatRows=1)
    t.setStyle(_TABLE)
    out: list[Any] = [t]
    one_sided = any(
        s.stats is not None and s.stats.cp.value is None and "one-sided" in s.stats.cp.reason
        for s in report.series
    )
    legend = [
        "Cpk is Cpu where only an upper limit exists (profile, vertex position), Cp is "
        "then not defined (dash)."
        if one_sided
        else "",
        "NC = nonconforming decisions; miss = values that could not be measured; "
        "admissibility is an attribute (0/1): no index.",
    ]
    legend += [f"({k}) {reason}" for reason, k in notes.items()]
    out += [Paragraph(esc(x), st["small"]) for x in legend if x]
    return out


def _run_chart(report: SpcReport, kind: str, title: str) -> Any | None:
    """All series of one kind on one chart, across revisions, limits over each revision's span."""
    chosen = [s for s in report.series if s.kind == kind and s.values]
    if not chosen:
        return None
    merged = sorted({t for s in chosen for t in s.times})
    pos = {t: i for i, t in enumerate(merged)}
    by_name: dict[str, list[tuple[int, float, str]]] = {}
    for s in chosen:
        for t, v in zip(s.times, s.values, strict=True):
            by_name.setdefault(f"{s.name} [{s.method}]", []).append((pos[t], v, s.revision))
    palette = [
        "#1f77b4",
        "#ff7f0e",
        "#2ca02c",
        "#9467bd",
        "#8c564b",
        "#e377c2",
        "#17becf",
        "#bcbd22",
    ]
    traces = []
    for k, (name, pts) in enumerate(sorted(by_name.items())):
        pts.sort()
        traces.append(
            Trace(name, [p[0] for p in pts], [p[1] for p in pts], palette[k % len(palette)])
        )
    hlines: list[HLine] = []
    spans: dict[str, list[int]] = {}
    for s in chosen:
        idx = [pos[t] for t in s.times]
        lo, hi = spans.get(s.revision, [min(idx), max(idx)])
        spans[s.revision] = [min(lo, min(idx)), max(hi, max(idx))]
    for rev, (a, b) in spans.items():
        lims = {(s.lower, s.upper) for s in chosen if s.revision == rev}
        for lower, upper in lims:
            tag = f" {rev[:6]}" if len(spans) > 1 else ""
            if upper is not None:
                hlines.append(HLine(upper, f"USL{tag}", "#d62728", False, a, b))
            if lower is not None:
                hlines.append(HLine(lower, f"LSL{tag}", "#d62728", False, a, b))
    labels = _time_labels(merged)
    return line_chart(_WIDTH, 62 * mm, title=title, traces=traces, hlines=hlines, x_labels=labels)


def _time_labels(times: Sequence[Any], n: int = 6) -> list[tuple[float, str]]:
    if not times:
        return []
    step = max(1, len(times) // n)
    return [(float(i), times[i].strftime("%Y-%m-%d")) for i in range(0, len(times), step)]


def _imr(s: Series) -> list[Any]:
    """The individuals chart and the moving-range chart of one series."""
    st = s.stats
    assert st is not None
    if st.individuals is None or st.moving_range is None:
        return []
    x = [float(i) for i in range(len(s.values))]
    rev = f" (class {s.revision[:8]})"
    prov = ", provisional limits" if st.provisional else ""
    ind = st.individuals
    h = [
        HLine(ind.center, "CL", "#555555", False),
        HLine(ind.ucl, "UCL", "#555555"),
        HLine(ind.lcl if ind.lcl is not None else ind.center, "LCL", "#555555"),
    ]
    band = max(ind.ucl - (ind.lcl if ind.lcl is not None else ind.center), 1e-9)
    lo, hi = min(min(s.values), ind.lcl or ind.center), max(max(s.values), ind.ucl)
    off: list[str] = []
    for lim, name in ((s.upper, "USL"), (s.lower, "LSL")):
        if lim is None:
            continue
        if lo - band <= lim <= hi + band:  # drawn when near; else named in the title
            h.append(HLine(lim, name, "#d62728", False))
        else:
            off.append(f"{name} {lim:.4g} off scale")
    if off:
        prov += "; " + ", ".join(off)
    labels = _time_labels(s.times)
    i_chart = line_chart(
        _WIDTH,
        48 * mm,
        title=f"Individuals: {s.name} [{s.method}]{rev}{prov}",
        traces=[Trace(s.name, x, s.values, flagged=frozenset(st.out_of_control))],
        hlines=h,
        x_labels=labels,
    )
    mr = [abs(s.values[i] - s.values[i - 1]) for i in range(1, len(s.values))]
    mrc = st.moving_range
    m_chart = line_chart(
        _WIDTH,
        34 * mm,
        title=f"Moving range: {s.name}",
        traces=[Trace("MR", x[1:], mr, "#7f7f7f", frozenset(i - 1 for i in st.mr_out_of_control))],
        hlines=[HLine(mrc.center, "CL", "#555555", False), HLine(mrc.ucl, "UCL", "#555555")],
        x_labels=labels,
    )
    return [KeepTogether([i_chart, m_chart, Spacer(1, 2 * mm)])]


def spc_pdf(report: SpcReport) -> bytes:
    """The SPC report (bytes) of ``report`` (module docstring)."""
    st = styles()
    buf = io.BytesIO()
    doc = SimpleDocTemplate(
        buf,
        pagesize=A4,
        leftMargin=_MARGIN,
        rightMargin=_MARGIN,
        topMargin=_MARGIN,
        bottomMargin=14 * mm,
        title=clean(report.title),
        author=f"jawqc {jawqc_version()}",
        creator="jawqc",
        invariant=1,
    )
    sc = report.scope
    story: list[Any] = [
        Paragraph("SPC report", st["title"]),
        Paragraph(esc(report.title), st["subtitle"]),
    ]
    ident = [
        ("Part", sc.get("part_name")),
        ("Design", sc.get("design_name")),
        (
            "Scope",
            "one class revision"
            if sc.get("kind") == "class"
            else f"every class revision of the design ({len(report.revisions)})",
        ),
        ("Filters", ", ".join(f"{k} = {v}" for k, v in report.filters.items() if v) or "none"),
        ("Generated (UTC)", report.generated_at.strftime("%Y-%m-%d %H:%M:%S")),
        ("jawqc version", jawqc_version()),
    ]
    t = Table(
        [
            [Paragraph(f"<b>{k}</b>", st["cell"]), Paragraph(esc(v or DASH), st["cell"])]
            for k, v in ident
        ],
        colWidths=[30 * mm, _WIDTH - 30 * mm],
    )
    story += [t, Spacer(1, 2 * mm)]
    revs = [["class revision", "stored (UTC)", "lambda_max", "t_vertex", "t_profile"]]
    revs += [
        [
            r.revision,
            r.created_at.strftime("%Y-%m-%d %H:%M"),
            _f(r.lambda_max, 6),
            _f(r.t_vertex),
            _f(r.t_profile),
        ]
        for r in report.revisions
    ]
    rt = Table(revs, colWidths=[95 * mm, 28 * mm, 20 * mm, 20 * mm, 20 * mm])
    rt.setStyle(_TABLE)
    story += [rt, Paragraph("Yield", st["h"])]
    tot = report.yield_total
    story.append(
        Paragraph(
            esc(
                f"{tot.judged} inspections judged: {tot.passed} pass, {tot.failed} fail, "
                f"{tot.inconclusive} inconclusive; yield {_pct(tot.yield_)} (pass / judged). "
                f"{tot.rejected} scans rejected (no verdict)."
            ),
            st["body"],
        )
    )
    green = "#2ca02c"
    charts = Table(
        [
            [
                bar_chart(
                    _WIDTH / 2 - 4,
                    38 * mm,
                    title="Yield by station",
                    bars=[(r.key, r.yield_, green) for r in report.yield_by_station],
                ),
                bar_chart(
                    _WIDTH / 2 - 4,
                    38 * mm,
                    title="Yield by day",
                    bars=[(r.key[5:], r.yield_, green) for r in report.yield_by_day],
                ),
            ]
        ],
        colWidths=[_WIDTH / 2] * 2,
    )
    tables = Table(
        [
            [
                _yield_table("station", report.yield_by_station),
                _yield_table("day (UTC)", report.yield_by_day),
            ]
        ],
        colWidths=[_WIDTH / 2] * 2,
    )
    tables.setStyle(TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP")]))
    story += [charts, tables, Paragraph("Capability per characteristic", st["h"])]
    story += _capability(report, st)
    story.append(Paragraph("Run charts", st["h"]))
    for kind, title in (
        ("lambda", "lambda per tip (mm), in time order"),
        ("profile", "profile per contact face (mm), in time order"),
    ):
        chart = _run_chart(report, kind, title)
        if chart is not None:
            story += [chart, Spacer(1, 2 * mm)]
    story.append(Paragraph("Individuals and moving-range charts", st["h"]))
    for s in report.series:
        if s.stats is not None:
            story += _imr(s)
    story.append(Paragraph("Method", st["h"]))
    story.append(
        Paragraph(
            esc(
                f"A series is one characteristic measured by one method under one class revision, in "
                f"time order; series never mix methods or revisions. Capability and performance indices "
                f"are stated from n >= {report.rules.min_n_index} values (below, absent with the "
                f"reason); control limits from fewer than {report.rules.min_n_limits} values are "
                f"provisional. Points outside the control limits are red (Western Electric rule 1)."
            ),
            st["body"],
        )
    )
    story += [Paragraph(esc(f), st["mono"]) for f in FORMULAS.values()]
    story += [Paragraph(esc(n), st["small"]) for n in report.notes]
    footer = clean(f"jawqc {jawqc_version()} - {report.title}")
    doc.build(story, canvasmaker=numbered_canvas(footer))
    return buf.getvalue()
