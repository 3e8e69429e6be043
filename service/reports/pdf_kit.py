"""What the PDF reports share (reportlab): text the base-14 fonts can show, paragraph styles,
verdict colours, and a canvas that numbers its pages "page i of n" under a footer line.

The per-inspection report (:mod:`service.reports.to_pdf`), the batch report
(:mod:`service.reports.batch_pdf`) and the SPC report (:mod:`service.reports.spc_pdf`) use
these, so the three look and spell alike (λ as ``lambda``, σ as ``sigma``: WinAnsi only, so
``pdftotext`` extracts exactly what was written).
"""

from __future__ import annotations

from typing import Any
from xml.sax.saxutils import escape

from reportlab.lib import colors
from reportlab.lib.enums import TA_RIGHT
from reportlab.lib.pagesizes import A4
from reportlab.lib.styles import ParagraphStyle, getSampleStyleSheet
from reportlab.lib.units import mm
from reportlab.pdfgen.canvas import Canvas

__all__ = [
    "DASH",
    "ORANGE",
    "RED",
    "VERDICT_COLOUR",
    "NumberedCanvas",
    "clean",
    "esc",
    "num",
    "numbered_canvas",
    "styles",
]

VERDICT_COLOUR = {
    "pass": colors.HexColor("#2ca02c"),
    "fail": colors.HexColor("#d62728"),
    "inconclusive": colors.HexColor("#ff7f0e"),
}
RED, ORANGE = colors.HexColor("#d62728"), colors.HexColor("#ff7f0e")
_SPELL = {
    "λ": "lambda",
    "σ": "sigma",
    "≤": "<=",
    "≥": ">=",
    "′": "'",
    "−": "-",
    "→": "->",
    "×": "x",
}
DASH = "—"  # shown for an absent value (in WinAnsi)


def clean(text: Any) -> str:
    """Text the base-14 fonts can show: spelled-out symbols, anything else outside cp1252 '?'."""
    s = "" if text is None else str(text)
    for a, b in _SPELL.items():
        s = s.replace(a, b)
    return s.encode("cp1252", errors="replace").decode("cp1252")


def esc(text: Any) -> str:
    """Cleaned and escaped for reportlab's paragraph markup."""
    return escape(clean(text))


def num(x: Any, digits: int = 4) -> str:
    """A number with ``digits`` decimals, or the dash when absent."""
    return DASH if x is None else f"{float(x):.{digits}f}"


def styles() -> dict[str, ParagraphStyle]:
    """The paragraph styles of the reports (title, subtitle, h, body, small, cell, mono, verdict)."""
    base = getSampleStyleSheet()
    body = ParagraphStyle(
        "body",
        parent=base["BodyText"],
        fontName="Helvetica",
        fontSize=8.5,
        leading=10.5,
        spaceAfter=2,
    )
    return {
        "title": ParagraphStyle(
            "title", parent=body, fontName="Helvetica-Bold", fontSize=15, leading=18
        ),
        "subtitle": ParagraphStyle("subtitle", parent=body, fontSize=8, textColor=colors.grey),
        "h": ParagraphStyle(
            "h",
            parent=body,
            fontName="Helvetica-Bold",
            fontSize=10.5,
            leading=13,
            spaceBefore=5,
            spaceAfter=2,
        ),
        "body": body,
        "small": ParagraphStyle("small", parent=body, fontSize=7, leading=8.5),
        "cell": ParagraphStyle("cell", parent=body, fontSize=7.5, leading=9, spaceAfter=0),
        "mono": ParagraphStyle(
            "mono", parent=body, fontName="Courier", fontSize=6.6, leading=8, spaceAfter=0
        ),
        "verdict": ParagraphStyle(
            "verdict",
            parent=body,
            fontName="Helvetica-Bold",
            fontSize=22,
            leading=26,
            alignment=TA_RIGHT,
        ),
    }


class NumberedCanvas(Canvas):
    """Canvas that writes the footer and "page i of n" once the page count is known."""

    footer = ""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._pages: list[dict[str, Any]] = []

    def showPage(self) -> None:
        self._pages.append(dict(self.__dict__))
        self._startPage()

    def save(self) -> None:
        n = len(self._pages)
        for state in self._pages:
            self.__dict__.update(state)
            self.setFont("Helvetica", 7)
            self.setFillColor(colors.grey)
            self.drawString(12 * mm, 7 * mm, self.footer)
            self.drawRightString(A4[0] - 12 * mm, 7 * mm, f"page {self._pageNumber} of {n}")
            super().showPage()
        super().save()


def numbered_canvas(footer: str) -> type[NumberedCanvas]:
    """A :class:`NumberedCanvas` class printing ``footer`` (for ``doc.build(canvasmaker=)``)."""
    return type("_FooterCanvas", (NumberedCanvas,), {"footer": footer})
