"""Inspection overlay picture (SVG or PNG) from ``InspectionResult.overlay_data()``.

Draws, in the W frame (mm): the nominal J_max outline, J_min, the contact-face tolerance
zones (width t_profile, drawn exaggerated so they stay visible), the measured profile points
coloured by their signed residual from the nominal contact line, the measured vertices, and
marks failing (red) and inconclusive (orange) features. Presentation only: every number comes
from core. matplotlib object API (no pyplot), deterministic SVG.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as MplPolygon

__all__ = ["overlay_png", "overlay_svg", "write_overlay"]

_RC = {"svg.fonttype": "none", "svg.hashsalt": "jawqc", "font.size": 8.0}
_VERDICT_COLOUR = {"pass": "#2ca02c", "fail": "#d62728", "inconclusive": "#ff7f0e"}


def _figure(data: Mapping[str, Any]) -> Figure:
    fig = Figure(figsize=(6.4, 7.2))
    ax = fig.add_subplot(1, 1, 1)
    jmax = np.asarray(data["j_max"], dtype=float)
    ax.add_patch(
        MplPolygon(jmax, closed=True, fill=False, ec="#1f77b4", lw=1.0, label="nominal J_max")
    )
    if data.get("j_min"):
        jmin = np.asarray(data["j_min"], dtype=float)
        ax.add_patch(
            MplPolygon(jmin, closed=True, fill=False, ec="#7f7f7f", lw=0.8, ls="--", label="J_min")
        )
    half = float(data.get("t_profile", 0.1)) / 2
    for z in data.get("zones", []):
        poly = np.asarray(z["polygon"], dtype=float)
        ax.add_patch(MplPolygon(poly, closed=True, fc="#2ca02c", ec="none", alpha=0.35))
        # the zone is t_profile wide: draw its centre line thick so it stays visible
        c = 0.5 * (poly[0] + poly[3]), 0.5 * (poly[1] + poly[2])
        ax.plot(
            [c[0][0], c[1][0]],
            [c[0][1], c[1][1]],
            color="#2ca02c",
            lw=4.0,
            alpha=0.3,
            solid_capstyle="butt",
        )
    pts = np.asarray(data.get("points", []), dtype=float).reshape(-1, 2)
    res = np.array([np.nan if r is None else r for r in data.get("residuals", [])], dtype=float)
    if len(pts):
        other = ~np.isfinite(res)
        ax.scatter(pts[other, 0], pts[other, 1], s=0.3, c="#bbbbbb", linewidths=0, rasterized=False)
        on = np.isfinite(res)
        sc = ax.scatter(
            pts[on, 0],
            pts[on, 1],
            s=1.5,
            c=res[on],
            cmap="coolwarm",
            vmin=-2 * half,
            vmax=2 * half,
            linewidths=0,
        )
        cb = fig.colorbar(sc, ax=ax, shrink=0.6, pad=0.02)
        cb.set_label(f"residual from nominal contact line (mm), zone ±{half:.3g}")
    failing = set(data.get("failing", []))
    unsure = set(data.get("inconclusive", []))
    for v in data.get("vertices", []):
        if v["point"] is None:
            continue
        x, z = v["point"]
        col = "#d62728" if v["label"] in failing else "#ff7f0e" if v["label"] in unsure else "black"
        ax.plot([x], [z], marker="o", ms=4, mfc="none", mec=col, mew=1.2)
        ax.annotate(v["label"], (x, z), xytext=(4, 4), textcoords="offset points", color=col)
    for z in data.get("zones", []):
        lab = z["label"]
        if lab in failing or lab in unsure:
            poly = np.asarray(z["polygon"], dtype=float)
            mid = poly.mean(axis=0)
            col = "#d62728" if lab in failing else "#ff7f0e"
            ax.annotate(
                f"{lab} profile",
                mid,
                xytext=(-40, 0),
                textcoords="offset points",
                color=col,
                arrowprops={"arrowstyle": "->", "color": col},
            )
    allp = np.vstack([jmax, pts]) if len(pts) else jmax
    lo, hi = np.percentile(allp, [0.5, 99.5], axis=0)
    pad = 5.0
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm, W)")
    ax.set_ylabel("z (mm, W)")
    verdict = str(data.get("verdict", ""))
    ax.set_title(
        f"jaw {data.get('side', '')}: {verdict.upper()}",
        color=_VERDICT_COLOUR.get(verdict, "black"),
    )
    ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    return fig


def overlay_svg(data: Mapping[str, Any]) -> str:
    """SVG text of the overlay."""
    with matplotlib.rc_context(_RC):
        fig = _figure(data)
        buf = io.StringIO()
        FigureCanvasSVG(fig).print_svg(buf, metadata={"Date": None})
    return buf.getvalue()


def overlay_png(data: Mapping[str, Any], dpi: int = 120) -> bytes:
    """PNG bytes of the overlay (Agg)."""
    with matplotlib.rc_context(_RC):
        fig = _figure(data)
        fig.set_dpi(dpi)
        buf = io.BytesIO()
        FigureCanvasAgg(fig).print_png(buf)
    return buf.getvalue()


def write_overlay(data: Mapping[str, Any], path: str | Path) -> Path:
    """Write the overlay as SVG or PNG by the file extension."""
    p = Path(path)
    if p.suffix.lower() == ".png":
        p.write_bytes(overlay_png(data))
    else:
        p.write_text(overlay_svg(data), encoding="utf-8")
    return p
