"""PDF report of one inspection: the A4 page a metrology engineer signs (reportlab).

Page 1 holds, top to bottom: the title and the verdict; the identification (part, design,
class revision, side, serial, station, operator, lot, UTC time, jawqc version, scanner sigma,
alignment mode) beside the overlay picture; the characteristics table (value, limits, U with
k = 2, decision; nonconforming rows marked and shaded); the verdict in words; the disposition
(on a FAIL); the notes; a printed sign-off block (no electronic approval). Continuation pages
follow when the content does not fit (the table header repeats); every page has a footer
"page i of n" with the serial and the inspection id.

The overlay is drawn as vector graphics with ``reportlab.graphics`` directly from
``InspectionResult.overlay_data()`` (the same data as :mod:`service.figures.overlay`): J_max,
J_min (dashed), the contact-face tolerance zones (drawn widened so they stay visible), the
measured profile points coloured by their signed residual from the nominal contact line, and
the measured vertices; failing features in red, inconclusive ones in orange.

Text is real text in the base-14 Helvetica/Courier fonts (WinAnsi encoding), so ``pdftotext``
extracts it; characters outside that encoding are spelled out (lambda, sigma, <=). Every
string from a user or a scan is escaped before it enters reportlab's paragraph markup. The
output is byte-for-byte reproducible (``invariant``): the same inspection gives the same PDF.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from reportlab.graphics import renderPDF
from reportlab.graphics.shapes import Circle, Drawing, Line, Polygon, String
from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle
from reportlab.lib.units import mm
from reportlab.pdfbase.pdfmetrics import stringWidth
from reportlab.platypus import (
    Flowable,
    KeepTogether,
    Paragraph,
    SimpleDocTemplate,
    Spacer,
    Table,
    TableStyle,
)

from service.reports.context import ReportContext
from service.reports.pdf_kit import DASH as _DASH
from service.reports.pdf_kit import ORANGE as _ORANGE
from service.reports.pdf_kit import RED as _RED
from service.reports.pdf_kit import VERDICT_COLOUR as _VERDICT_COLOUR
from service.reports.pdf_kit import clean as _clean
from service.reports.pdf_kit import esc as _esc
from service.reports.pdf_kit import num as _num
from service.reports.pdf_kit import numbered_canvas as _canvas_class
from service.reports.pdf_kit import styles as _styles

__all__ = ["OverlayFigure", "inspection_pdf", "overlay_figure"]

_NC_FILL, _INC_FILL = colors.HexColor("#fbe3e3"), colors.HexColor("#fff1df")
_CATEGORY = {
    "rework": "REWORK",
    "remachine_or_scrap": "RE-MACHINE OR SCRAP",
    "concession": "CONCESSION",
}
# --- the overlay picture ------------------------------------------------------------------


def _residual_rgb(t: float) -> tuple[float, float, float]:
    """Diverging blue - white - red for t in [-1, 1] (coolwarm-like)."""
    end = (0.23, 0.30, 0.75) if t < 0 else (0.71, 0.02, 0.15)
    a = abs(t)
    r, g, b = (0.87 + (e - 0.87) * a for e in end)
    return (r, g, b)


class OverlayFigure(Flowable):
    """The overlay picture as a flowable: outlines, zones and labels as ``reportlab.graphics``
    shapes, the (up to thousands of) profile points as one filled path of 1.2 pt squares per
    colour, written straight into the content stream (a shape per point would cost seconds)."""

    def __init__(self, back: Drawing, front: Drawing, dots: dict[tuple[float, ...], str]):
        super().__init__()
        self.back, self.front, self.dots = back, front, dots
        self.width, self.height = front.width, front.height

    def wrap(self, availWidth: float, availHeight: float) -> tuple[float, float]:
        return self.width, self.height

    def draw(self) -> None:
        renderPDF.draw(self.back, self.canv, 0, 0)
        self.canv.saveState()
        for (r, g, b), ops in self.dots.items():
            self.canv.addLiteral(f"{r:.3f} {g:.3f} {b:.3f} rg\n{ops}\nf")
        self.canv.restoreState()
        renderPDF.draw(self.front, self.canv, 0, 0)


_LEGEND_PT = 5.0


def _wrapped(lines: Sequence[str], width: float) -> list[str]:
    """The legend lines (cleaned for the PDF fonts) broken at spaces to fit ``width`` pt."""
    out: list[str] = []
    for text in lines:
        cur = ""
        for word in _clean(text).split(" "):
            trial = f"{cur} {word}".strip()
            if cur and stringWidth(trial, "Helvetica", _LEGEND_PT) > width:
                out.append(cur)
                cur = word
            else:
                cur = trial
        out.append(cur)
    return out


def overlay_figure(data: Mapping[str, Any], width: float, height: float) -> OverlayFigure:
    """The overlay (``InspectionResult.overlay_data()``) as a vector figure of ``width`` x
    ``height`` points (W frame: x right, z up)."""
    back, front = Drawing(width, height), Drawing(width, height)
    jmax = np.asarray(data["j_max"], dtype=float).reshape(-1, 2)
    pts = np.asarray(data.get("points") or [], dtype=float).reshape(-1, 2)
    res = np.array(
        [np.nan if r is None else float(r) for r in data.get("residuals") or []], dtype=float
    )
    allp = np.vstack([jmax, pts]) if len(pts) else jmax
    lo, hi = np.percentile(allp, [0.5, 99.5], axis=0)
    lo, hi = lo - 4.0, hi + 4.0
    half = float(data.get("t_profile", 0.1)) / 2
    legend = _wrapped(
        (
            f"blue: J_max, dashed: J_min, bands: profile zones +/-{half:.3g} mm (widened)",
            f"dots: residual from the nominal face, -{2 * half:.2g} (blue) .. +{2 * half:.2g} mm "
            "(red), grey off the faces",
        ),
        width - 8,
    )
    top, bottom = 12.0, 12.0 + 6.0 * len(legend)  # room for the title, scale bar and legend, pt
    s = min(width / (hi[0] - lo[0]), (height - top - bottom) / (hi[1] - lo[1]))
    ox = (width - s * (hi[0] - lo[0])) / 2 - s * lo[0]
    oz = bottom + (height - top - bottom - s * (hi[1] - lo[1])) / 2 - s * lo[1]

    def xy(p: Sequence[float]) -> tuple[float, float]:
        return ox + s * float(p[0]), oz + s * float(p[1])

    def flat(poly: np.ndarray) -> list[float]:
        return [c for p in poly for c in xy(p)]

    failing, unsure = set(data.get("failing") or []), set(data.get("inconclusive") or [])
    for z in data.get("zones") or []:  # zones t_profile wide: drawn as a wide pale band
        poly = np.asarray(z["polygon"], dtype=float)
        a, b = xy(0.5 * (poly[0] + poly[3])), xy(0.5 * (poly[1] + poly[2]))
        lab = z["label"]
        col = "#f4b6b6" if lab in failing else "#ffd8a8" if lab in unsure else "#b9e3b9"
        back.add(Line(*a, *b, strokeColor=colors.HexColor(col), strokeWidth=5, strokeLineCap=0))
    # the points: one path of small squares per colour (21 residual bins + grey off the faces)
    dots: dict[tuple[float, ...], list[str]] = {}
    if len(pts):
        px, pz = ox + s * pts[:, 0] - 0.6, oz + s * pts[:, 1] - 0.6
        scale = 2 * half
        for x, z, r in zip(px.tolist(), pz.tolist(), res.tolist(), strict=False):
            if np.isfinite(r):
                t = round(float(np.clip(r / scale, -1.0, 1.0)) * 10) / 10 if scale > 0 else 0.0
                key = _residual_rgb(t)
            else:
                key = (0.73, 0.73, 0.73)
            dots.setdefault(key, []).append(f"{x:.2f} {z:.2f} 1.2 1.2 re")
    back.add(
        Polygon(flat(jmax), strokeColor=colors.HexColor("#1f77b4"), fillColor=None, strokeWidth=0.8)
    )
    if data.get("j_min"):
        jmin = np.asarray(data["j_min"], dtype=float).reshape(-1, 2)
        back.add(
            Polygon(
                flat(jmin),
                strokeColor=colors.HexColor("#7f7f7f"),
                fillColor=None,
                strokeWidth=0.6,
                strokeDashArray=[2, 1.5],
            )
        )
    for v in data.get("vertices") or []:
        if v.get("point") is None:
            continue
        x, z = xy(v["point"])
        lab = str(v["label"])
        col = _RED if lab in failing else _ORANGE if lab in unsure else colors.black
        front.add(Circle(x, z, 1.6, fillColor=None, strokeColor=col, strokeWidth=0.6))
        front.add(
            String(x + 2.2, z + 1.8, _clean(lab), fontName="Helvetica", fontSize=5.5, fillColor=col)
        )
    for zone in data.get("zones") or []:
        lab = zone["label"]
        if lab in failing or lab in unsure:
            x, z = xy(np.asarray(zone["polygon"], dtype=float).mean(axis=0))
            col = _RED if lab in failing else _ORANGE
            front.add(
                String(
                    x + 3,
                    z - 6,
                    f"{_clean(lab)} profile",
                    fontName="Helvetica-Bold",
                    fontSize=6,
                    fillColor=col,
                )
            )
    # scale bar (10 mm) and legend
    bar = 4.0 + 6.0 * len(legend)
    front.add(Line(4, bar, 4 + 10 * s, bar, strokeColor=colors.black, strokeWidth=0.8))
    front.add(String(4, bar + 2, "10 mm", fontName="Helvetica", fontSize=5.5))
    for i, line in enumerate(legend):  # wrapped to the figure's width, top line first
        y = 2.0 + 6.0 * (len(legend) - 1 - i)
        front.add(String(4, y, line, fontName="Helvetica", fontSize=_LEGEND_PT))
    verdict = str(data.get("verdict", ""))
    front.add(
        String(
            width / 2,
            height - 9,
            f"jaw {data.get('side', '')}: {verdict.upper()}",
            fontName="Helvetica-Bold",
            fontSize=8,
            textAnchor="middle",
            fillColor=_VERDICT_COLOUR.get(verdict, colors.black),
        )
    )
    return OverlayFigure(back, front, {k: "\n".join(v) for k, v in dots.items()})


# --- page furniture -----------------------------------------------------------------------


# --- the report ---------------------------------------------------------------------------


def _identification(ctx: ReportContext, st: dict[str, ParagraphStyle], width: float) -> Table:
    res = ctx.result
    rows = [
        ("Part", ctx.part_name),
        ("Design", ctx.design_name),
        ("Side", f"{ctx.side} (jaw {'R' if ctx.side == 'right' else 'L'})"),
        ("Serial", ctx.serial),
        ("Station", ctx.station),
        ("Operator", ctx.operator),
        ("Lot", ctx.lot),
        ("Inspected (UTC)", ctx.timestamp.replace("T", " ").replace("Z", " UTC")),
        ("jawqc version", ctx.version),
        ("Scanner sigma", f"{ctx.tclass.scanner_sigma:g} mm (1 sigma)"),
        ("Alignment", res.get("alignment")),
        ("Points", f"{res.get('points_used', _DASH)} of {res.get('n_points', _DASH)} used"),
        ("Inspection id", ctx.inspection_id),
    ]
    data: list[list[Any]] = [
        [Paragraph(f"<b>{k}</b>", st["cell"]), Paragraph(_esc(v) if v else _DASH, st["cell"])]
        for k, v in rows
    ]
    data.insert(
        2,
        [
            Paragraph("<b>Class revision</b>", st["cell"]),
            Paragraph(_esc(res.get("class_revision", "")), st["mono"]),
        ],
    )
    t = Table(data, colWidths=[27 * mm, width - 27 * mm])
    t.setStyle(
        TableStyle(
            [
                ("VALIGN", (0, 0), (-1, -1), "TOP"),
                ("LINEBELOW", (0, 0), (-1, -1), 0.25, colors.HexColor("#dddddd")),
                ("TOPPADDING", (0, 0), (-1, -1), 1.5),
                ("BOTTOMPADDING", (0, 0), (-1, -1), 1.5),
                ("LEFTPADDING", (0, 0), (-1, -1), 2),
            ]
        )
    )
    return t


def _characteristics(ctx: ReportContext, st: dict[str, ParagraphStyle], width: float) -> Table:
    head = [
        "",
        "Characteristic",
        "Kind",
        "Value",
        "Lower",
        "Upper",
        "U (k=2)",
        "Decision",
        "Disposition",
    ]
    data: list[list[Any]] = [[Paragraph(f"<b>{h}</b>", st["cell"]) for h in head]]
    style: list[tuple[Any, ...]] = [
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#e8e8e8")),
        ("VALIGN", (0, 0), (-1, -1), "TOP"),
        ("GRID", (0, 0), (-1, -1), 0.25, colors.HexColor("#bbbbbb")),
        ("ALIGN", (3, 1), (6, -1), "RIGHT"),
        ("FONTSIZE", (0, 0), (-1, -1), 7.5),
        ("TOPPADDING", (0, 0), (-1, -1), 1.5),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1.5),
    ]
    for i, c in enumerate(ctx.characteristics, start=1):
        dec = str(c.get("decision", ""))
        act = ctx.action_for(str(c["name"])) or {}
        adm = c.get("kind") == "admissibility"
        value = c.get("value")
        shown = (
            (_DASH if value is None else ("admissible" if float(value) >= 1 else "not admissible"))
            if adm
            else _num(value)
        )
        mark = "X" if dec == "nonconform" else "?" if dec == "inconclusive" else ""
        decision = f"<b>{dec.upper()}</b>" if dec == "nonconform" else _esc(dec)
        if c.get("reason") and dec != "conform":
            decision += f"<br/><font size=6>{_esc(c['reason'])}</font>"
        data.append(
            [
                Paragraph(f"<b>{mark}</b>", st["cell"]),
                Paragraph(_esc(c["name"]), st["cell"]),
                Paragraph(_esc(str(c.get("kind", "")).replace("_", " ")), st["cell"]),
                shown if adm else _num(value),
                _DASH if adm else _num(c.get("lower")),
                _DASH if adm else _num(c.get("upper")),
                _DASH if adm else _num(c.get("U")),
                Paragraph(decision, st["cell"]),
                Paragraph(_esc(_CATEGORY.get(str(act.get("category")), "")), st["cell"]),
            ]
        )
        if dec == "nonconform":
            style += [
                ("BACKGROUND", (0, i), (-1, i), _NC_FILL),
                ("TEXTCOLOR", (0, i), (0, i), _RED),
            ]
        elif dec == "inconclusive":
            style.append(("BACKGROUND", (0, i), (-1, i), _INC_FILL))
    fixed = [5, 25, 24, 17, 14, 14, 14, 0, 28]
    cols = [w * mm for w in fixed]
    cols[7] = width - sum(cols)
    t = Table(data, colWidths=cols, repeatRows=1)
    t.setStyle(TableStyle(style))
    return t


def _verdict_text(ctx: ReportContext) -> str:
    chars = ctx.characteristics
    n_nc = sum(c.get("decision") == "nonconform" for c in chars)
    n_in = sum(c.get("decision") == "inconclusive" for c in chars)
    adm = ctx.result.get("admissible")
    fun = {True: "admissible", False: "not admissible", None: "not evaluated"}[adm]
    return (
        f"<b>Verdict: {ctx.verdict.upper()}.</b> {len(chars)} characteristics: "
        f"{len(chars) - n_nc - n_in} conform, {n_nc} nonconform, {n_in} inconclusive "
        f"(ISO 14253-1: conform inside the limits shrunk by U, nonconform outside the limits "
        f"widened by U). Problem (1) on the measured jaw: {fun}."
    )


def _disposition(ctx: ReportContext, st: dict[str, ParagraphStyle]) -> list[Any]:
    out: list[Any] = [Paragraph("Disposition", st["h"])]
    disp = ctx.disposition
    if disp is None:
        text = (
            "None: every characteristic conforms."
            if ctx.verdict == "pass"
            else "None required by a nonconformity; measure the inconclusive characteristics "
            "again (or with a smaller uncertainty) before release."
        )
        out.append(Paragraph(text, st["body"]))
        return out
    out.append(Paragraph(f"<b>{_esc(disp['summary'])}</b>", st["body"]))
    for a in disp.get("actions", []):
        cat = _CATEGORY.get(str(a.get("category")), str(a.get("category")))
        out.append(
            Paragraph(
                f"<b>{_esc(a['characteristic'])}</b> - <b>{cat}</b>: {_esc(a['instruction'])}",
                st["body"],
                bulletText="-",
            )
        )
    if disp.get("remeasure"):
        out.append(
            Paragraph(
                f"Re-measure (inconclusive): {_esc(', '.join(disp['remeasure']))}", st["body"]
            )
        )
    return out


def _sign_off(ctx: ReportContext, st: dict[str, ParagraphStyle], width: float) -> KeepTogether:
    rows = [
        ["Role", "Name", "Signature", "Date"],
        ["Inspected by (operator)", _clean(ctx.operator or ""), "", ""],
        ["Reviewed by (metrology engineer)", "", "", ""],
    ]
    if ctx.verdict == "fail":
        rows.append(["Disposition approved (quality / MRB)", "", "", ""])
    t = Table(
        rows,
        colWidths=[62 * mm, 46 * mm, 46 * mm, width - 154 * mm],
        rowHeights=[5 * mm] + [9 * mm] * (len(rows) - 1),
    )
    t.setStyle(
        TableStyle(
            [
                ("FONTNAME", (0, 0), (-1, 0), "Helvetica-Bold"),
                ("FONTSIZE", (0, 0), (-1, -1), 8),
                ("GRID", (0, 0), (-1, -1), 0.5, colors.black),
                ("VALIGN", (0, 1), (-1, -1), "BOTTOM"),
                ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#e8e8e8")),
            ]
        )
    )
    return KeepTogether(
        [
            Paragraph("Sign-off", st["h"]),
            t,
            Paragraph(
                "Printed sign-off: sign by hand. This report carries no electronic approval.",
                st["small"],
            ),
        ]
    )


def inspection_pdf(ctx: ReportContext) -> bytes:
    """The PDF report (bytes) of the inspection in ``ctx`` (module docstring)."""
    st = _styles()
    margin = 12 * mm
    width = A4[0] - 2 * margin
    buf = io.BytesIO()
    title = f"jawqc inspection {ctx.serial or ctx.inspection_id or ''}".strip()
    doc = SimpleDocTemplate(
        buf,
        pagesize=A4,
        leftMargin=margin,
        rightMargin=margin,
        topMargin=margin,
        bottomMargin=14 * mm,
        title=_clean(title),
        author=f"jawqc {ctx.version}",
        subject=f"{ctx.verdict.upper()} - {_clean(ctx.part_name or '')}",
        creator="jawqc",
        invariant=1,
    )
    verdict_colour = _VERDICT_COLOUR.get(ctx.verdict, colors.black).hexval()[2:]
    head = Table(
        [
            [
                [
                    Paragraph("Jaw inspection report", st["title"]),
                    Paragraph(
                        "Scan of a machined gripper jaw judged against its tolerance class "
                        "(DESIGN.md section 4); lengths in mm, W frame at the final grasp",
                        st["subtitle"],
                    ),
                ],
                Paragraph(
                    f'<font color="#{verdict_colour}">{ctx.verdict.upper()}</font>', st["verdict"]
                ),
            ]
        ],
        colWidths=[width - 50 * mm, 50 * mm],
    )
    head.setStyle(
        TableStyle(
            [
                ("VALIGN", (0, 0), (-1, -1), "MIDDLE"),
                ("LINEBELOW", (0, 0), (-1, 0), 1, colors.black),
            ]
        )
    )
    left_w, pic_w = 96 * mm, width - 96 * mm - 4 * mm
    if ctx.overlay is not None:
        picture: Any = overlay_figure(ctx.overlay, pic_w, 74 * mm)
    else:
        picture = Paragraph("(no overlay picture stored)", st["small"])
    ident = Table(
        [[_identification(ctx, st, left_w), picture]],
        colWidths=[left_w + 4 * mm, pic_w],
    )
    ident.setStyle(
        TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP"), ("LEFTPADDING", (0, 0), (-1, -1), 0)])
    )
    story: list[Any] = [
        head,
        Spacer(1, 3 * mm),
        ident,
        Paragraph("Characteristics", st["h"]),
        _characteristics(ctx, st, width),
        Spacer(1, 2 * mm),
        Paragraph(_verdict_text(ctx), st["body"]),
        *_disposition(ctx, st),
    ]
    notes = list(ctx.result.get("notes") or [])
    if notes:
        story.append(Paragraph("Notes", st["h"]))
        story += [Paragraph(_esc(n), st["small"], bulletText="-") for n in notes]
    story.append(_sign_off(ctx, st, width))
    footer = _clean(
        f"jawqc {ctx.version} - serial {ctx.serial or _DASH} - inspection "
        f"{ctx.inspection_id or 'offline'} - class {str(ctx.result.get('class_revision', ''))[:12]}"
    )
    doc.build(story, canvasmaker=_canvas_class(footer))
    return buf.getvalue()
