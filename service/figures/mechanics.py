"""Mechanics pictures as SVG: toppling graph, tolerance class, motion snapshots.

Presentation only (DESIGN.md §7): every number comes from ``core``
(``core.mechanics.admissibility.toppling_graph_data``, ``motion_snapshots``, a ``ToleranceClass`` and
``core.mechanics.design.module_polygons``). Drawn with matplotlib's object API (``Figure`` + the SVG/Agg
canvases, never pyplot, so no global state); text stays text in the SVG (``svg.fonttype =
none``) and the output is deterministic (fixed hash salt, no date).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as MplPolygon

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = [
    "FIGURE_FILES",
    "class_figure_svg",
    "motion_svg",
    "toppling_graph_svg",
    "write_class_figures",
]

#: file names written by ``jawqc tolerance --svg DIR``.
FIGURE_FILES = ("toppling-graph.svg", "tolerance-class.svg", "motion.svg")

_RC = {"svg.fonttype": "none", "svg.hashsalt": "jawqc", "font.size": 9.0}
_C_PART = "#4a4a4a"
_C_JMAX = "#1f77b4"
_C_JMIN = "#d62728"
_C_CONTACT = "#2ca02c"


def _new_figure(w: float = 7.0, h: float = 5.0) -> Figure:
    fig = Figure(figsize=(w, h), layout="constrained")
    FigureCanvasSVG(fig)
    return fig


def _svg(fig: Figure) -> str:
    buf = io.StringIO()
    with matplotlib.rc_context(_RC):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "jawqc"})
    return buf.getvalue()


def figure_png(svg_builder: Any, *args: Any, dpi: int = 150) -> bytes:
    """PNG bytes of a figure built by one of the ``_draw_*`` functions (Agg canvas)."""
    with matplotlib.rc_context(_RC):
        fig = svg_builder(*args)
        FigureCanvasAgg(fig)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _get(data: Mapping[str, Any], *names: str, default: Any = None) -> Any:
    for n in names:
        if n in data and data[n] is not None:
            return data[n]
    return default


def _arr(x: Any) -> np.ndarray:
    return np.asarray([math.nan if v is None else v for v in x], dtype=np.float64)


# --------------------------------------------------------------------------- toppling graph


def _band_arrays(bands: Any, k: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per-theta lists of [lo, hi] intervals -> one (lo, hi) pair of (k,) arrays per band index."""
    if isinstance(bands, Mapping):
        return [(_arr(bands.get("lo", [])), _arr(bands.get("hi", [])))]
    width = max((len(b) for b in bands if b is not None), default=0)
    out = []
    for j in range(width):
        lo = np.full(k, math.nan)
        hi = np.full(k, math.nan)
        for t, b in enumerate(bands[:k]):
            if b is not None and len(b) > j and b[j] is not None:
                lo[t], hi[t] = float(b[j][0]), float(b[j][1])
        out.append((lo, hi))
    return out


def _draw_toppling_graph(data: Mapping[str, Any]) -> Figure:
    fig = _new_figure()
    ax = fig.add_subplot()
    theta = _arr(_get(data, "theta_deg", "theta"))
    k = len(theta)
    curves = _get(data, "V", "vertex_functions", default=[])
    labels = list(_get(data, "vertex_labels", default=[]))
    if isinstance(curves, Mapping):
        items = [(str(n), _arr(c)) for n, c in curves.items()]
    else:
        arr = np.asarray(curves, dtype=np.float64)
        if arr.ndim == 2 and arr.shape[0] == k:
            arr = arr.T
        items = [(labels[j] if j < len(labels) else f"v{j + 1}", arr[j]) for j in range(len(arr))]
    for j, (name, c) in enumerate(items):
        ls = "-" if j % 2 == 0 else "--"
        ax.plot(theta, c, color="0.55", lw=0.9, ls=ls, label=f"V({name})", gid=f"V-{name}")
    for j, (lo, hi) in enumerate(
        _band_arrays(_get(data, "wedge_bands", "wedge_band", default=[]), k)
    ):
        ax.fill_between(
            theta,
            lo,
            hi,
            where=~(np.isnan(lo) | np.isnan(hi)),
            color="#ff7f0e",
            alpha=0.25,
            lw=0,
            label="wedge-feasible z (jamming)" if j == 0 else None,
            gid=f"wedge-band-{j}",
        )
    h = _get(data, "H", "toppling_function")
    if h is not None:
        ax.plot(theta, _arr(h), color="#9467bd", lw=1.6, label="H (toppling function)", gid="H")
    f = _get(data, "F", "force_threshold")
    if f is not None:
        ax.plot(
            theta, _arr(f), color="#8c564b", lw=1.6, ls="-.", label="F (force threshold)", gid="F"
        )
    maxv = _get(data, "max_V", "max_v")
    if maxv is not None:
        ax.plot(
            theta,
            _arr(maxv),
            color="k",
            lw=0.8,
            ls=":",
            label="max V (contact exists below)",
            gid="maxV",
        )
    z_a = _get(data, "z_A", "z_a")
    if z_a is not None:
        ax.axhline(
            float(z_a), color=_C_CONTACT, lw=2.0, label=f"z_A = {float(z_a):.2f} mm", gid="z_A"
        )
    ax.set_xlabel("θ (deg)")
    ax.set_ylabel("height z (mm)")
    title = "Toppling graph (MECHANICS.md §5)"
    edges = _get(data, "contact_edges")
    if edges:
        first, last = edges[0], edges[-1]
        title += f"; contact edges {'/'.join(map(str, first))} → {'/'.join(map(str, last))}"
    ax.set_title(str(_get(data, "title", default=title)))
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="lower right", fontsize=7, ncol=2)
    return fig


def toppling_graph_svg(data: Mapping[str, Any]) -> str:
    """The toppling graph like the paper's Figure 5.

    Parameters
    ----------
    data : mapping from ``core.mechanics.admissibility.toppling_graph_data``
        ``theta_deg`` (k,), ``V`` (k, n) vertex functions with ``vertex_labels``, ``H`` (k,)
        toppling function on A's contact-edge line, ``F`` (k,) force threshold,
        ``wedge_bands`` (per theta a list of [z_lo, z_hi]), ``z_A`` (mm), ``max_V`` (k,),
        ``contact_edges`` (per theta [edge of A, edge of A']), optional ``title``.
        Missing entries are simply not drawn.
    """
    return _svg(_draw_toppling_graph(data))


# --------------------------------------------------------------------------- class figure


def _poly(ax: Any, pts: Any, **kw: Any) -> None:
    ax.add_patch(MplPolygon(np.asarray(pts, dtype=float), closed=True, **kw))


def build_jaw_pieces(design: Any) -> dict[str, list[np.ndarray]]:
    from core.mechanics.design import module_polygons, resolve_plate

    out: dict[str, list[np.ndarray]] = {}
    for side, js in (("right", design.right), ("left", design.left)):
        try:
            out[side] = module_polygons(js.segments, resolve_plate(design, side), side)
        except Exception:  # a jaw without segments has no plate defaults: nothing to draw
            out[side] = []
    return out


def _draw_class(tclass: ToleranceClass) -> Figure:
    from core.mechanics.design import final_part_vertices

    fig = _new_figure(7.0, 6.0)
    ax = fig.add_subplot()
    part = final_part_vertices(tclass.design.part)
    _poly(ax, part, fill=True, fc="#dddddd", ec=_C_PART, lw=1.2, label="part at θ_f", gid="part")
    for side, pieces in build_jaw_pieces(tclass.design).items():
        for k, pc in enumerate(pieces):
            _poly(
                ax,
                pc,
                fill=True,
                fc=_C_JMAX,
                alpha=0.18,
                ec=_C_JMAX,
                lw=1.0,
                label="J_max" if (side == "right" and k == 0) else None,
                gid=f"jmax-{side}-{k}",
            )
    if tclass.j_min is not None:
        for side, pieces in build_jaw_pieces(tclass.j_min).items():
            for k, pc in enumerate(pieces[:-1]):  # modules only; the plate is J_max's
                _poly(
                    ax,
                    pc,
                    fill=False,
                    ec=_C_JMIN,
                    lw=1.4,
                    ls="--",
                    label="J_min" if (side == "right" and k == 0) else None,
                    gid=f"jmin-{side}-{k}",
                )
    for seg in tclass.segments:
        for pt, role, end in ((seg.p, seg.roles[0], "p"), (seg.q, seg.roles[1], "q")):
            if role == "tip":
                ax.plot([pt[0]], [pt[1]], "o", ms=3, color=_C_JMAX, gid=f"tip-{seg.label}-{end}")
        mid = 0.5 * (seg.p + seg.q)
        ax.annotate(
            seg.label, mid, textcoords="offset points", xytext=(4, 4), fontsize=8, color=_C_JMAX
        )
    for name, pt in (("A", tclass.toppling_vertex), ("A′", tclass.pushing_vertex)):
        if pt is not None:
            ax.plot(
                [pt[0]],
                [pt[1]],
                "s",
                ms=6,
                color=_C_CONTACT,
                gid=f"contact-{'A' if name == 'A' else 'A2'}",
            )
            ax.annotate(
                name,
                (pt[0], pt[1]),
                textcoords="offset points",
                xytext=(6, -10),
                color=_C_CONTACT,
                fontsize=10,
            )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (mm, W)")
    ax.set_ylabel("z (mm, W)")
    if tclass.lambda_max is not None:
        title = f"Tolerance class: λ_max = {tclass.lambda_max:.4f} mm (binding {tclass.binding})"
    else:
        title = "Tolerance class empty: J_max not admissible"
        if tclass.lambda_fc_length_diagnostic is not None:
            title += f" (FC+length diagnostic {tclass.lambda_fc_length_diagnostic:.3f} mm)"
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    return fig


def class_figure_svg(tclass: ToleranceClass) -> str:
    """J_max (filled) and J_min (dashed) over the part at theta_f, with A, A' and tips (Figs. 1, 8)."""
    return _svg(_draw_class(tclass))


# --------------------------------------------------------------------------- motion


def _draw_motion(snapshots: Sequence[Mapping[str, Any]]) -> Figure:
    n = max(len(snapshots), 1)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = _new_figure(3.2 * cols, 3.0 * rows)
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_axis_off()
    for idx, (ax, snap) in enumerate(zip(axes.flat, snapshots, strict=False)):
        part = _get(snap, "part", "part_polygon")
        if part is not None:
            _poly(ax, part, fill=True, fc="#dddddd", ec=_C_PART, lw=1.0, gid=f"part-{idx}")
        jaws = _get(snap, "jaws", default={})
        for side, pieces in jaws.items() if isinstance(jaws, Mapping) else []:
            for k, pc in enumerate(pieces):
                _poly(
                    ax,
                    pc,
                    fill=True,
                    fc=_C_JMAX,
                    alpha=0.25,
                    ec=_C_JMAX,
                    lw=0.8,
                    gid=f"jaw-{idx}-{side}-{k}",
                )
        contacts = _get(snap, "contacts", default={})
        for side, pt in contacts.items() if isinstance(contacts, Mapping) else []:
            if pt is not None:
                ax.plot([pt[0]], [pt[1]], "s", ms=4, color=_C_CONTACT, gid=f"contact-{idx}-{side}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_aspect("equal")
        ax.autoscale_view()
        th = _get(snap, "theta_deg", "theta", default=math.nan)
        ax.set_title(f"θ = {float(th):.1f}°")
        ax.tick_params(labelsize=7)
    fig.suptitle("Motion of the part through the jaws (P at the origin; jaws shifted by −t_X)")
    return fig


def motion_svg(snapshots: Sequence[Mapping[str, Any]]) -> str:
    """A few snapshots of the toppling motion like the paper's Figure 6.

    Parameters
    ----------
    snapshots : from ``core.mechanics.admissibility.motion_snapshots``; each ``{"theta_deg",
        "part": (n, 2) polygon, "jaws": {"right": [polygons], "left": [polygons]},
        "contacts": {side: [x, z]}}`` in the semi-position frame (P at the origin).
    """
    return _svg(_draw_motion(snapshots))


# --------------------------------------------------------------------------- files


def write_class_figures(
    tclass: ToleranceClass,
    directory: Path,
    *,
    snapshots_deg: Sequence[float] | None = None,
    skipped: list[tuple[str, str]] | None = None,
) -> list[Path]:
    """Write ``FIGURE_FILES`` for a class into ``directory``; returns the paths written.

    The toppling graph and the motion need Problem (1)'s data functions on J_max with its
    used contacts; when those are undefined (invalid design, contact lost) the figure is
    skipped and ``(file name, reason)`` is appended to ``skipped``.
    """
    from core.errors import JawqcError
    from core.mechanics import admissibility

    directory = Path(directory)
    figs: list[tuple[str, str]] = [("tolerance-class.svg", class_figure_svg(tclass))]
    theta_f = float(tclass.design.part.theta_f_deg)
    thetas = (
        list(snapshots_deg) if snapshots_deg is not None else [theta_f * k / 5 for k in range(6)]
    )
    makers = (
        (
            "toppling-graph.svg",
            lambda: toppling_graph_svg(admissibility.toppling_graph_data(tclass.design)),
        ),
        ("motion.svg", lambda: motion_svg(admissibility.motion_snapshots(tclass.design, thetas))),
    )
    for name, make in makers:
        if tclass.toppling_vertex is None or tclass.pushing_vertex is None:
            if skipped is not None:
                skipped.append((name, "the toppling/pushing vertices are undefined"))
            continue
        try:
            figs.append((name, make()))
        except (JawqcError, ValueError) as exc:
            if skipped is not None:
                skipped.append((name, str(exc)))
    out: list[Path] = []
    for name, svg in figs:
        path = directory / name
        path.write_text(svg, encoding="utf-8")
        out.append(path)
    return out
