"""Batch report as PDF (reportlab): the shift's summary, its failures, a line per item.

Page 1: the batch (class revision, part, design, time, items), the counts by state and by
verdict and the yield (pass / judged) with a bar chart. Then the failures: one block per
failed item (serial, side, file, station, lot) with each nonconforming characteristic
(value, limits, U), the disposition summary and a small overlay thumbnail (vector, the same
drawing as the per-inspection report; the first :data:`MAX_THUMBNAILS` failures), and the
items without a verdict (rejected or refused) with their problem. Then one line per item
(serial, side, station, lot, state, verdict, worst characteristic with value and limit). A
printed sign-off block closes the report. Text is real text (``pdftotext``).
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from typing import Any

from reportlab.lib import colors
from reportlab.lib.pagesizes import A4
from reportlab.lib.units import mm
from reportlab.platypus import KeepTogether, Paragraph, SimpleDocTemplate, Spacer, Table, TableStyle

from service.reports.batch_report import BatchItemReport, BatchReport, worst_characteristic
from service.reports.charts import bar_chart
from service.reports.pdf_kit import (
    DASH,
    RED,
    VERDICT_COLOUR,
    clean,
    esc,
    num,
    numbered_canvas,
    styles,
)
from service.reports.to_pdf import overlay_figure

__all__ = ["MAX_THUMBNAILS", "batch_pdf"]

#: failures drawn with an overlay thumbnail (the others are listed without one)
MAX_THUMBNAILS = 60
_MARGIN = 12 * mm
_WIDTH = A4[0] - 2 * _MARGIN
_GRID = TableStyle(
    [
        ("FONTNAME", (0, 0), (-1, 0), "Helvetica-Bold"),
        ("FONTSIZE", (0, 0), (-1, -1), 7),
        ("LEADING", (0, 0), (-1, -1), 8.5),
        ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#e8e8e8")),
        ("LINEBELOW", (0, 0), (-1, -1), 0.25, colors.HexColor("#cccccc")),
        ("TOPPADDING", (0, 0), (-1, -1), 1),
        ("BOTTOMPADDING", (0, 0), (-1, -1), 1),
        ("LEFTPADDING", (0, 0), (-1, -1), 2),
        ("RIGHTPADDING", (0, 0), (-1, -1), 2),
    ]
)


def _ts(report: BatchReport) -> str:
    t = report.created_at or report.generated_at
    return t.strftime("%Y-%m-%d %H:%M:%S UTC")


def _summary(report: BatchReport, st: dict[str, Any]) -> list[Any]:
    c = report.counts()
    ident = [
        ("Batch", report.batch_id or "offline (jawqc batch)"),
        ("Class revision", report.class_revision),
        ("Part", report.part_name),
        ("Design", report.design_name),
        ("Received", _ts(report)),
        ("Source", report.source),
        ("Items", str(len(report.items))),
        ("jawqc version", report.version),
    ]
    t = Table(
        [
            [
                Paragraph(f"<b>{k}</b>", st["cell"]),
                Paragraph(esc(v) if v else DASH, st["mono" if k == "Class revision" else "cell"]),
            ]
            for k, v in ident
        ],
        colWidths=[28 * mm, 80 * mm],
    )
    counts = [
        ["state", "items"],
        *[[k, v] for k, v in c["by_state"].items()],
        ["verdict", "items"],
        *[[k, v] for k, v in c["by_verdict"].items()],
    ]
    ct = Table(counts, colWidths=[26 * mm, 14 * mm])
    ct.setStyle(
        TableStyle(
            [
                *_GRID.getCommands(),
                ("FONTNAME", (0, 6), (-1, 6), "Helvetica-Bold"),
                ("BACKGROUND", (0, 6), (-1, 6), colors.HexColor("#e8e8e8")),
            ]
        )
    )
    verdicts = c["by_verdict"]
    judged = max(report.judged, 1)
    chart = bar_chart(
        _WIDTH - 150 * mm,
        46 * mm,
        title="Share of judged items",
        bars=[
            (
                k,
                verdicts[k] / judged if report.judged else None,
                VERDICT_COLOUR[k].hexval().replace("0x", "#"),
            )
            for k in ("pass", "fail", "inconclusive")
        ],
    )
    top = Table([[t, ct, chart]], colWidths=[110 * mm, 42 * mm, _WIDTH - 152 * mm])
    top.setStyle(
        TableStyle([("VALIGN", (0, 0), (-1, -1), "TOP"), ("LEFTPADDING", (0, 0), (-1, -1), 0)])
    )
    y = report.yield_
    unjudged = c["by_state"]["rejected"] + c["by_state"]["refused"]
    pending = c["by_state"]["queued"] + c["by_state"]["running"]
    text = (
        f"<b>Yield {DASH if y is None else f'{100 * y:.1f}%'}</b> (pass / judged): "
        f"{verdicts['pass']} pass, {verdicts['fail']} fail, {verdicts['inconclusive']} "
        f"inconclusive of {report.judged} judged; {unjudged} without a verdict "
        f"(rejected or refused scans)"
    )
    if pending:
        text += f"; <b>{pending} still being inspected</b> (this report is provisional)"
    return [top, Spacer(1, 2 * mm), Paragraph(text + ".", st["body"])]


def _limits(c: Mapping[str, Any]) -> str:
    lo, hi = c.get("lower"), c.get("upper")
    return f"[{num(lo)}, {num(hi)}]" if lo is not None else f"<= {num(hi)}"


def _failure(it: BatchItemReport, st: dict[str, Any], thumb: bool) -> Any:
    head = (
        f"<b>{esc(it.serial)}</b> jaw {esc(it.side)} - {esc(it.file)} - station "
        f"{esc(it.station or DASH)} - lot {esc(it.lot or DASH)} - inspection "
        f"{esc(it.inspection_id or 'offline')}"
    )
    lines: list[Any] = [Paragraph(head, st["body"])]
    rows = [["characteristic", "value", "limits", "U", "reason"]]
    for c in it.failing:
        rows.append(
            [
                clean(c.get("name")),
                num(c.get("value")),
                clean(_limits(c)),
                num(c.get("U")),
                Paragraph(esc(c.get("reason") or ""), st["cell"]),
            ]
        )
    ft = Table(rows, colWidths=[26 * mm, 16 * mm, 30 * mm, 13 * mm, 60 * mm])
    ft.setStyle(TableStyle([*_GRID.getCommands(), ("TEXTCOLOR", (0, 1), (0, -1), RED)]))
    lines.append(ft)
    if it.disposition:
        lines.append(
            Paragraph(f"Disposition: {esc(it.disposition.get('summary', ''))}", st["small"])
        )
    if thumb and it.overlay is not None:
        pic: Any = overlay_figure(it.overlay, 40 * mm, 34 * mm)
        block = Table([[lines, pic]], colWidths=[_WIDTH - 42 * mm, 42 * mm])
    else:
        block = Table([[lines]], colWidths=[_WIDTH])
    block.setStyle(
        TableStyle(
            [
                ("VALIGN", (0, 0), (-1, -1), "TOP"),
                ("LEFTPADDING", (0, 0), (-1, -1), 0),
                ("LINEBELOW", (0, 0), (-1, -1), 0.4, colors.HexColor("#bbbbbb")),
            ]
        )
    )
    return KeepTogether([block, Spacer(1, 1.5 * mm)])


def _item_lines(report: BatchReport, st: dict[str, Any]) -> Table:
    rows: list[list[Any]] = [
        [
            "#",
            "serial",
            "side",
            "station",
            "lot",
            "state",
            "verdict",
            "worst characteristic",
            "value",
            "limit",
            "problem",
        ]
    ]
    style = list(_GRID.getCommands())
    for i, it in enumerate(report.items, 1):
        worst = worst_characteristic(it.characteristics)
        verdict = it.verdict if it.state == "completed" else None
        rows.append(
            [
                it.position + 1,
                clean(it.serial),
                it.side,
                clean(it.station or ""),
                clean(it.lot or ""),
                it.state,
                (verdict or "").upper(),
                clean(worst[0].get("name")) if worst else "",
                num(worst[0].get("value")) if worst else "",
                num(worst[1]) if worst and worst[1] is not None else "",
                Paragraph(esc(it.problem or ""), st["cell"]),
            ]
        )
        if verdict in VERDICT_COLOUR:
            style.append(("TEXTCOLOR", (6, i), (6, i), VERDICT_COLOUR[verdict]))
    widths = [6, 22, 10, 15, 14, 16, 21, 25, 14, 14]
    cols = [w * mm for w in widths] + [_WIDTH - sum(widths) * mm]
    t = Table(rows, repeatRows=1, colWidths=cols)
    style.append(("VALIGN", (0, 0), (-1, -1), "TOP"))
    t.setStyle(TableStyle(style))
    return t


def batch_pdf(report: BatchReport) -> bytes:
    """The batch report (bytes) of ``report`` (module docstring)."""
    st = styles()
    buf = io.BytesIO()
    title = f"jawqc batch {report.batch_id or ''}".strip()
    doc = SimpleDocTemplate(
        buf,
        pagesize=A4,
        leftMargin=_MARGIN,
        rightMargin=_MARGIN,
        topMargin=_MARGIN,
        bottomMargin=14 * mm,
        title=clean(title),
        author=f"jawqc {report.version}",
        creator="jawqc",
        invariant=1,
    )
    story: list[Any] = [
        Paragraph("Batch inspection report", st["title"]),
        Paragraph(
            "Scans of machined gripper jaws judged against one tolerance class; lengths in mm",
            st["subtitle"],
        ),
        Spacer(1, 2 * mm),
    ]
    story += _summary(report, st)
    failed = [it for it in report.items if it.state == "completed" and it.verdict == "fail"]
    story.append(Paragraph(f"Failures ({len(failed)})", st["h"]))
    if not failed:
        story.append(Paragraph("None.", st["body"]))
    for k, it in enumerate(failed):
        story.append(_failure(it, st, thumb=k < MAX_THUMBNAILS))
    if len(failed) > MAX_THUMBNAILS:
        story.append(
            Paragraph(f"Thumbnails are drawn for the first {MAX_THUMBNAILS} failures.", st["small"])
        )
    unjudged = [it for it in report.items if it.state in ("rejected", "refused")]
    if unjudged:
        story.append(Paragraph(f"Without a verdict ({len(unjudged)})", st["h"]))
        for it in unjudged:
            story.append(
                Paragraph(
                    f"<b>{esc(it.serial)}</b> jaw {esc(it.side)} - {esc(it.file)}"
                    f" - {it.state}: {esc(it.problem or '')}",
                    st["body"],
                    bulletText="-",
                )
            )
    story += [Paragraph("Items", st["h"]), _item_lines(report, st)]
    sign = Table(
        [
            ["Role", "Name", "Signature", "Date"],
            ["Shift operator", "", "", ""],
            ["Quality / metrology engineer", "", "", ""],
        ],
        colWidths=[60 * mm, 46 * mm, 46 * mm, _WIDTH - 152 * mm],
        rowHeights=[5 * mm, 9 * mm, 9 * mm],
    )
    sign.setStyle(
        TableStyle(
            [
                ("FONTNAME", (0, 0), (-1, 0), "Helvetica-Bold"),
                ("FONTSIZE", (0, 0), (-1, -1), 8),
                ("GRID", (0, 0), (-1, -1), 0.5, colors.black),
                ("BACKGROUND", (0, 0), (-1, 0), colors.HexColor("#e8e8e8")),
            ]
        )
    )
    story.append(
        KeepTogether(
            [
                Paragraph("Sign-off", st["h"]),
                sign,
                Paragraph(
                    "Printed sign-off: sign by hand. This report carries no electronic approval.",
                    st["small"],
                ),
            ]
        )
    )
    footer = clean(
        f"jawqc {report.version} - batch {report.batch_id or 'offline'} - class "
        f"{report.class_revision[:12]}"
    )
    doc.build(story, canvasmaker=numbered_canvas(footer))
    return buf.getvalue()
