"""Small vector charts for the PDF reports (reportlab.graphics): run and control charts, bars.

Each function returns a ``Drawing`` of the given size in points. Values are drawn in the
order given (sample order, the SPC convention for individuals charts); long series are
thinned for drawing only — each of at most ``max_points / 2`` buckets keeps its minimum and
maximum, and every flagged point is kept — so a chart of 100 000 values stays a few hundred
path segments and still shows every extreme; past :data:`DOT_LIMIT` drawn values the line has
no dot per value (flagged points keep theirs).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from reportlab.graphics.shapes import Circle, Drawing, Line, PolyLine, Rect, String
from reportlab.lib import colors

from service.reports.pdf_kit import clean

__all__ = ["DOT_LIMIT", "PALETTE", "HLine", "Trace", "bar_chart", "line_chart", "thin"]

#: series longer than this (after thinning) are drawn as a line without a dot per value
DOT_LIMIT = 250
PALETTE = [
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#17becf",
    "#bcbd22",
    "#7f7f7f",
    "#d62728",
]


@dataclass(frozen=True, slots=True)
class Trace:
    """A line of values at sample positions ``x`` (floats; gaps where absent)."""

    label: str
    x: Sequence[float]
    y: Sequence[float]
    colour: str = "#1f77b4"
    flagged: frozenset[int] = field(default_factory=frozenset)  # positions drawn in red


@dataclass(frozen=True, slots=True)
class HLine:
    """A horizontal line over ``[x0, x1]`` (the whole chart when None)."""

    y: float
    label: str
    colour: str = "#7f7f7f"
    dashed: bool = True
    x0: float | None = None
    x1: float | None = None


def thin(n: int, y: Sequence[float], keep: frozenset[int], max_points: int) -> list[int]:
    """Indices to draw of a series of ``n`` values: all when ``n <= max_points``, else the
    min and max of each bucket plus ``keep``, in order (module docstring)."""
    if n <= max_points:
        return list(range(n))
    buckets = max(1, max_points // 2)
    out: set[int] = set(keep)
    for b in range(buckets):
        lo, hi = b * n // buckets, (b + 1) * n // buckets
        if hi <= lo:
            continue
        seg = range(lo, hi)
        out.add(min(seg, key=lambda i: y[i]))
        out.add(max(seg, key=lambda i: y[i]))
    return sorted(out)


def _nice_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    start = math.ceil(lo / step) * step
    return [start + i * step for i in range(int((hi - start) / step) + 1)]


def line_chart(
    width: float,
    height: float,
    *,
    title: str,
    traces: Sequence[Trace],
    hlines: Sequence[HLine] = (),
    x_labels: Sequence[tuple[float, str]] = (),
    y_unit: str = "mm",
    max_points: int = 800,
) -> Drawing:
    """A chart of ``traces`` (lines with dots) and ``hlines`` (limits), titled, with y ticks."""
    d = Drawing(width, height)
    left, right, top, bottom = 38.0, 58.0, 12.0, 16.0
    pw, ph = width - left - right, height - top - bottom
    xs = [float(v) for t in traces for v in t.x]
    ys = [float(v) for t in traces for v in t.y] + [h.y for h in hlines]
    d.add(String(left, height - 9, clean(title), fontName="Helvetica-Bold", fontSize=7))
    if not xs:
        d.add(String(left, height / 2, "no values", fontName="Helvetica", fontSize=7))
        return d
    x0, x1 = min(xs), max(xs)
    if x1 <= x0:
        x0, x1 = x0 - 1, x1 + 1
    y0, y1 = min(ys), max(ys)
    pad = (y1 - y0) * 0.08 or max(abs(y0) * 0.1, 1e-3)
    y0, y1 = y0 - pad, y1 + pad

    def px(x: float) -> float:
        return left + (x - x0) / (x1 - x0) * pw

    def py(y: float) -> float:
        return bottom + (y - y0) / (y1 - y0) * ph

    d.add(
        Rect(
            left,
            bottom,
            pw,
            ph,
            strokeColor=colors.HexColor("#999999"),
            fillColor=None,
            strokeWidth=0.4,
        )
    )
    for t in _nice_ticks(y0, y1):
        d.add(Line(left - 2, py(t), left, py(t), strokeWidth=0.4))
        d.add(
            String(
                left - 3,
                py(t) - 2,
                f"{t:.4g}",
                fontName="Helvetica",
                fontSize=5.5,
                textAnchor="end",
            )
        )
    d.add(String(3, bottom + ph + 2, clean(y_unit), fontName="Helvetica", fontSize=5.5))
    for x, lab in x_labels:
        d.add(
            String(
                px(x),
                bottom - 8,
                clean(lab),
                fontName="Helvetica",
                fontSize=5.2,
                textAnchor="middle",
            )
        )
    for h in hlines:
        a = px(h.x0) if h.x0 is not None else left
        b = px(h.x1) if h.x1 is not None else left + pw
        d.add(
            Line(
                a,
                py(h.y),
                b,
                py(h.y),
                strokeColor=colors.HexColor(h.colour),
                strokeWidth=0.7,
                strokeDashArray=[3, 2] if h.dashed else None,
            )
        )
        spanned = h.x0 is not None or h.x1 is not None  # a limit over part of the axis
        lx, ly = (a + 1, py(h.y) + 1.5) if spanned else (b + 2, py(h.y) - 2)
        d.add(
            String(
                lx,
                ly,
                clean(f"{h.label} {h.y:.4g}"),
                fontName="Helvetica",
                fontSize=5.2,
                fillColor=colors.HexColor(h.colour),
            )
        )
    for tr in traces:
        idx = thin(len(tr.y), tr.y, tr.flagged, max_points)
        pts = [c for i in idx for c in (px(tr.x[i]), py(tr.y[i]))]
        col = colors.HexColor(tr.colour)
        if len(idx) > 1:
            d.add(PolyLine(pts, strokeColor=col, strokeWidth=0.6))
        dots = len(idx) <= DOT_LIMIT  # a dot per value on short series, else the line only
        red = colors.HexColor("#d62728")
        for i in idx if dots else sorted(tr.flagged):
            bad = i in tr.flagged
            d.add(
                Circle(
                    px(tr.x[i]),
                    py(tr.y[i]),
                    1.3 * (1.5 if bad else 1),
                    fillColor=red if bad else col,
                    strokeColor=None,
                )
            )
    if len(traces) > 1:
        for k, tr in enumerate(traces[:10]):
            yy = height - 10 - 7 * k
            d.add(
                Line(
                    width - right + 20,
                    yy + 2,
                    width - right + 28,
                    yy + 2,
                    strokeColor=colors.HexColor(tr.colour),
                    strokeWidth=1.2,
                )
            )
            d.add(
                String(width - right + 30, yy, clean(tr.label), fontName="Helvetica", fontSize=5.2)
            )
    return d


def bar_chart(
    width: float,
    height: float,
    *,
    title: str,
    bars: Sequence[tuple[str, float | None, str]],
    y_max: float = 1.0,
    percent: bool = True,
) -> Drawing:
    """Vertical bars ``(label, value, colour)``; an absent value is drawn as a gap."""
    d = Drawing(width, height)
    left, bottom, top = 30.0, 22.0, 12.0
    pw, ph = width - left - 6, height - bottom - top
    d.add(String(left, height - 9, clean(title), fontName="Helvetica-Bold", fontSize=7))
    d.add(Line(left, bottom, left + pw, bottom, strokeWidth=0.5))
    for t in (0.0, 0.5, 1.0):
        y = bottom + t * ph
        d.add(
            Line(left - 2, y, left + pw, y, strokeColor=colors.HexColor("#dddddd"), strokeWidth=0.3)
        )
        lab = f"{t * y_max * 100:.0f}%" if percent else f"{t * y_max:.3g}"
        d.add(String(left - 3, y - 2, lab, fontName="Helvetica", fontSize=5.5, textAnchor="end"))
    n = max(len(bars), 1)
    slot = pw / n
    for i, (label, value, colour) in enumerate(bars):
        x = left + i * slot + slot * 0.15
        if value is not None:
            hgt = max(0.0, min(value / y_max, 1.0)) * ph
            d.add(
                Rect(
                    x, bottom, slot * 0.7, hgt, fillColor=colors.HexColor(colour), strokeColor=None
                )
            )
            txt = f"{value * 100:.0f}%" if percent else f"{value:.3g}"
            d.add(
                String(
                    x + slot * 0.35,
                    bottom + hgt + 1.5,
                    txt,
                    fontName="Helvetica",
                    fontSize=5,
                    textAnchor="middle",
                )
            )
        if n <= 31 or i % max(1, n // 15) == 0:
            d.add(
                String(
                    x + slot * 0.35,
                    bottom - 8,
                    clean(label)[:12],
                    fontName="Helvetica",
                    fontSize=5,
                    textAnchor="middle",
                )
            )
    return d
