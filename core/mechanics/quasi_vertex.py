"""The paper's quasi-vertex test (MECHANICS.md §8.3): a diagnostic, not the clearance test.

Frame F_i at the final position of v_i, X along u_i(theta_f), Z along n_i(theta_f); the part
vertex q_k(theta) = R(theta) v_k + (t_X(theta), 0) (t_X of the jaw whose segments lie on e_i)
has coordinates Q_ik(theta). At every root of Q_ik,z the **signed** x_ik = Q_ik,x is reported;
"no x_ik inside a module segment on e_i" is necessary for clearance but **not sufficient**: it
ignores jaw vertices entering the part, horizontal/vertical module faces and the plate
(``core.mechanics.trajectory`` is the exact test).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from core.errors import GeometryError
from core.mechanics._roots import illinois
from core.mechanics._sweep import check_polygon, translation_regimes
from core.mechanics.trajectory import Translation
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D

__all__ = ["QuasiVertexCrossing", "QuasiVertexResult", "quasi_vertex_jaw", "quasi_vertex_test"]


@dataclass(frozen=True, slots=True)
class QuasiVertexCrossing:
    """One root of Q_ik,z: part vertex k crosses the final line of edge i.

    vertex, edge : 0-based indices; theta_deg : degrees; x_mm : signed coordinate
    along u_i(theta_f) from the final v_i (the paper's x_ik, signed);
    inside : x lies strictly inside a module segment on e_i.
    """

    edge: int
    vertex: int
    theta_deg: float
    x_mm: float
    inside: bool


@dataclass(frozen=True, slots=True)
class QuasiVertexResult:
    """The paper's quasi-vertex test on one edge (§8.3): necessary, not sufficient."""

    edge: int
    ok: bool
    crossings: tuple[QuasiVertexCrossing, ...]

    def to_dict(self) -> dict[str, Any]:
        """``{"edge": "e3", "ok", "crossings": [{"vertex": "v4", "theta_deg", "x_mm", "inside"}]}``."""
        return {
            "edge": f"e{self.edge + 1}",
            "ok": self.ok,
            "crossings": [
                {
                    "vertex": f"v{c.vertex + 1}",
                    "theta_deg": c.theta_deg,
                    "x_mm": c.x_mm,
                    "inside": c.inside,
                }
                for c in self.crossings
            ],
        }


def quasi_vertex_jaw(
    part_vertices: Points2D,
    theta_f_deg: float,
    segments: Sequence[tuple[int, Points2D]],
    translation: Translation,
    *,
    breakpoints_deg: Sequence[float] = (),
    tol: Tolerances = DEFAULT_TOL,
) -> tuple[QuasiVertexResult, ...]:
    """§8.3 on every edge that carries modules of one jaw (diagnostic).

    Parameters
    ----------
    segments : sequence of (edge index, (2, 2) snapped endpoints [p, q] in W)
        The jaw's segments with their 0-based part edge.
    translation : t_X of that jaw (theta in radians).

    Returns
    -------
    One QuasiVertexResult per edge, in edge order.
    """
    v = check_polygon(part_vertices, "part")
    n = len(v)
    th = math.radians(theta_f_deg)
    c, s = math.cos(th), math.sin(th)
    vf = v @ np.array([[c, s], [-s, c]])
    per_edge: dict[int, list[tuple[float, float]]] = {}
    for edge, pq in segments:
        pts = np.asarray(pq, dtype=np.float64).reshape(2, 2)
        e = vf[(edge + 1) % n] - vf[edge]
        u = e / np.linalg.norm(e)
        xs = sorted(float((p - vf[edge]) @ u) for p in pts)
        per_edge.setdefault(int(edge), []).append((xs[0], xs[1]))
    return _quasi_vertex_edges(
        v, theta_f_deg, sorted(per_edge.items()), translation, breakpoints_deg, tol
    )


def quasi_vertex_test(
    part_vertices: Points2D,
    theta_f_deg: float,
    edge: int,
    modules: Sequence[tuple[float, float]],
    translation: Translation,
    *,
    breakpoints_deg: Sequence[float] = (),
    tol: Tolerances = DEFAULT_TOL,
) -> QuasiVertexResult:
    """Quasi-vertex functions of the paper on edge e_i (MECHANICS.md §8.3).

    Q_ik(theta) = ((q_k(theta) - v_i^f) . u_i^f, (q_k(theta) - v_i^f) . n_i^f),
    q_k(theta) = R(theta) v_k + (t_X(theta), 0) with t_X of the jaw whose segments
    lie on e_i. At every root of Q_ik,z on [0, theta_f] (sign change on the grid,
    or |Q_z| <= tol_pen at an end) x_ik = Q_ik,x is reported; the test passes iff
    no x_ik lies strictly (by more than tol_pen) inside a module segment.

    This is **necessary but not sufficient** for §8.1: it ignores jaw vertices
    entering the part, the horizontal/vertical module faces and the plate
    (MECHANICS §8.3: the paper-label seed overlaps module [a3, a4] throughout, yet
    its only crossing, v4 at theta_f, x = 47.21 mm, is outside [0, 32.58]).

    Parameters
    ----------
    part_vertices : (n, 2) float, mm, body frame.
    theta_f_deg : float, degrees.
    edge : int
        0-based index i of e_i = v_i -> v_{i+1}.
    modules : sequence of (x_lo, x_hi), mm
        Module segments on e_i as along-edge coordinates from the final v_i.
    translation : callable, theta (rad) -> t (mm), as in ``trajectory_clearance``.
    """
    v = check_polygon(part_vertices, "part")
    n = len(v)
    if not 0 <= edge < n:
        raise GeometryError(f"edge index {edge} outside 0..{n - 1}")
    return _quasi_vertex_edges(
        v, theta_f_deg, [(edge, list(modules))], translation, breakpoints_deg, tol
    )[0]


def _quasi_vertex_edges(
    v: Array,
    theta_f_deg: float,
    edges: Sequence[tuple[int, Sequence[tuple[float, float]]]],
    translation: Translation,
    breakpoints_deg: Sequence[float],
    tol: Tolerances,
) -> tuple[QuasiVertexResult, ...]:
    """:func:`quasi_vertex_test` for several edges of one jaw at once: the part's motion in the
    jaw frame is sampled once per regime and projected on every edge's final frame, (G, n, E)."""
    n = len(v)
    theta_f = math.radians(theta_f_deg)
    c, s = math.cos(theta_f), math.sin(theta_f)
    vf = v @ np.array([[c, s], [-s, c]])
    idx = np.array([e for e, _ in edges], dtype=np.intp)
    o = vf[idx]  # (E, 2) final v_i
    d = vf[(idx + 1) % n] - o
    u = d / np.hypot(d[:, 0], d[:, 1])[:, None]  # (E, 2) u_i(theta_f)
    nn = np.column_stack([-u[:, 1], u[:, 0]])  # (E, 2) n_i(theta_f)
    g = max(int(tol.grid_per_regime), 2)
    xtol = math.radians(tol.root_xtol_deg)
    margin = 1e-9 * (1.0 + float(np.abs(v).max()))

    def q_of(theta: Array, k: NDArray[np.intp], e: NDArray[np.intp]) -> tuple[Array, Array]:
        """(Q_x, Q_z) of vertex k[j] on edge e[j] (positions in ``edges``) at theta[j]."""
        tt = np.asarray(translation(theta), dtype=np.float64)
        ct, st = np.cos(theta), np.sin(theta)
        qx = ct * v[k, 0] - st * v[k, 1] + tt - o[e, 0]
        qz = st * v[k, 0] + ct * v[k, 1] - o[e, 1]
        return qx * u[e, 0] + qz * u[e, 1], qx * nn[e, 0] + qz * nn[e, 1]

    k_l: list[NDArray[np.intp]] = []
    e_l: list[NDArray[np.intp]] = []
    t_l: list[Array] = []
    for a, b in translation_regimes(theta_f, breakpoints_deg):
        grid = np.linspace(a, b, g + 1)
        tt = np.asarray(translation(grid), dtype=np.float64)[:, None]  # (G, 1), t per theta
        ct, st = np.cos(grid)[:, None], np.sin(grid)[:, None]
        qx = ct * v[None, :, 0] - st * v[None, :, 1] + tt  # (G, n) part in the jaw frame
        qz = st * v[None, :, 0] + ct * v[None, :, 1]
        # vertex/edge pairs whose sampled Q_z can change sign: the box of a vertex's samples
        # straddles the edge's final line (Q_z is linear in the position; small margin for
        # rounding), then Q_z of those pairs on the grid, (G, C), as q_of evaluates it
        xlo, xhi, zlo, zhi = qx.min(axis=0), qx.max(axis=0), qz.min(axis=0), qz.max(axis=0)
        ax, az = (
            (xlo[:, None] - o[None, :, 0]) * nn[None, :, 0],
            (xhi[:, None] - o[None, :, 0]) * nn[None, :, 0],
        )
        bz, cz = (
            (zlo[:, None] - o[None, :, 1]) * nn[None, :, 1],
            (zhi[:, None] - o[None, :, 1]) * nn[None, :, 1],
        )
        lo_ke = np.minimum(ax, az) + np.minimum(bz, cz)  # (n, E)
        hi_ke = np.maximum(ax, az) + np.maximum(bz, cz)
        k_c, e_c = np.nonzero((lo_ke <= margin) & (hi_ke >= -margin))
        fz = (qx[:, k_c] - o[e_c, 0]) * nn[e_c, 0] + (qz[:, k_c] - o[e_c, 1]) * nn[e_c, 1]
        sg = np.sign(fz)
        cell, c_idx = np.nonzero(sg[:-1] != sg[1:])
        k_idx, e_idx = k_c[c_idx], e_c[c_idx]
        if len(cell):

            def fzx(x: Array, k_idx: Any = k_idx, e_idx: Any = e_idx) -> Array:
                return q_of(x, k_idx, e_idx)[1]

            r = illinois(
                fzx,
                grid[cell],
                grid[cell + 1],
                fz[cell, c_idx],
                fz[cell + 1, c_idx],
                xtol,
            )
            k_l.append(k_idx)
            e_l.append(e_idx)
            t_l.append(r)
    k_r = np.concatenate(k_l).astype(np.intp) if k_l else np.empty(0, dtype=np.intp)
    e_r = np.concatenate(e_l).astype(np.intp) if e_l else np.empty(0, dtype=np.intp)
    t_r = np.concatenate(t_l) if t_l else np.empty(0)
    ar_k = np.repeat(np.arange(n, dtype=np.intp), len(edges))
    ar_e = np.tile(np.arange(len(edges), dtype=np.intp), n)
    for th0 in (0.0, theta_f):  # a vertex on the final line at an end of the motion
        _, qz0 = q_of(np.full(len(ar_k), th0), ar_k, ar_e)
        at = np.abs(qz0) <= tol.tol_pen
        if at.any():
            near = np.abs(t_r - th0) <= 10 * xtol
            seen = set(zip(k_r[near].tolist(), e_r[near].tolist(), strict=True))
            new = [
                j for j in np.flatnonzero(at).tolist() if (int(ar_k[j]), int(ar_e[j])) not in seen
            ]
            k_r = np.concatenate([k_r, ar_k[new]])
            e_r = np.concatenate([e_r, ar_e[new]])
            t_r = np.concatenate([t_r, np.full(len(new), th0)])
    xs, _ = q_of(t_r, k_r, e_r)
    # per edge by theta; crossings chained within 10 xtol of each other (e.g. both ends of e_i
    # reaching its final line at theta_f) are one instant, listed by vertex so rounding never
    # reorders them
    by = np.lexsort((t_r, e_r))
    k_r, e_r, t_r, xs = k_r[by], e_r[by], t_r[by], xs[by]
    gap = np.ones(len(t_r), dtype=bool)
    gap[1:] = (np.diff(t_r) > 10 * xtol) | (e_r[1:] != e_r[:-1])
    instant = np.cumsum(gap)
    order = np.lexsort((k_r, instant))
    k_r, e_r, t_r, xs = k_r[order], e_r[order], t_r[order], xs[order]
    crossings: list[list[QuasiVertexCrossing]] = [[] for _ in edges]
    for k, e, th0, xv in zip(k_r.tolist(), e_r.tolist(), t_r.tolist(), xs.tolist(), strict=True):
        inside = any(lo + tol.tol_pen < xv < hi - tol.tol_pen for lo, hi in edges[e][1])
        crossings[e].append(QuasiVertexCrossing(int(idx[e]), k, math.degrees(th0), xv, inside))
    return tuple(
        QuasiVertexResult(
            edge=int(idx[e]), ok=not any(cr.inside for cr in out), crossings=tuple(out)
        )
        for e, out in enumerate(crossings)
    )
