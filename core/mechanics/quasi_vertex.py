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
    return tuple(
        quasi_vertex_test(
            v, theta_f_deg, edge, mods, translation, breakpoints_deg=breakpoints_deg, tol=tol
        )
        for edge, mods in sorted(per_edge.items())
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
    theta_f = math.radians(theta_f_deg)
    c, s = math.cos(theta_f), math.sin(theta_f)
    vf = v @ np.array([[c, s], [-s, c]])
    e = vf[(edge + 1) % n] - vf[edge]
    u = e / np.linalg.norm(e)
    nn = np.array([-u[1], u[0]])
    g = max(int(tol.grid_per_regime), 2)
    xtol = math.radians(tol.root_xtol_deg)

    def q_of(theta: Array, k: NDArray[np.intp]) -> tuple[Array, Array]:
        tt = np.asarray(translation(theta), dtype=np.float64)
        ct, st = np.cos(theta), np.sin(theta)
        qx = ct * v[k, 0] - st * v[k, 1] + tt - vf[edge, 0]
        qz = st * v[k, 0] + ct * v[k, 1] - vf[edge, 1]
        return qx * u[0] + qz * u[1], qx * nn[0] + qz * nn[1]

    roots: list[tuple[int, float]] = []
    for a, b in translation_regimes(theta_f, breakpoints_deg):
        grid = np.linspace(a, b, g + 1)
        th = np.repeat(grid, n)
        kk = np.tile(np.arange(n), len(grid))
        _, qz = q_of(th, kk)
        qz = qz.reshape(len(grid), n)
        cell, k_idx = np.nonzero(np.sign(qz[:-1]) != np.sign(qz[1:]))
        if len(cell):

            def fz(x: Array, k_idx: Any = k_idx) -> Array:
                return q_of(x, k_idx)[1]

            r = illinois(fz, grid[cell], grid[cell + 1], qz[cell, k_idx], qz[cell + 1, k_idx], xtol)
            roots.extend(zip(k_idx.tolist(), r.tolist(), strict=True))
    for th0 in (0.0, theta_f):
        _, qz0 = q_of(np.full(n, th0), np.arange(n))
        for k0 in np.nonzero(np.abs(qz0) <= tol.tol_pen)[0].tolist():
            if not any(kk == k0 and abs(tr - th0) <= 10 * xtol for kk, tr in roots):
                roots.append((int(k0), th0))
    # by theta; crossings within 10 xtol of each other (e.g. both ends of e_i reaching its final
    # line at theta_f) are one instant, listed by vertex so rounding never reorders them
    ordered: list[tuple[int, float]] = []
    for root in sorted(roots, key=lambda r: r[1]):
        group_start = len(ordered)
        while group_start > 0 and root[1] - ordered[group_start - 1][1] <= 10 * xtol:
            group_start -= 1
        ordered.insert(
            group_start + sum(1 for kk, _ in ordered[group_start:] if kk < root[0]), root
        )
    out: list[QuasiVertexCrossing] = []
    for k, th0 in ordered:
        x, _ = q_of(np.array([th0]), np.array([k], dtype=np.intp))
        xv = float(x[0])
        inside = any(lo + tol.tol_pen < xv < hi - tol.tol_pen for lo, hi in modules)
        out.append(QuasiVertexCrossing(edge, k, math.degrees(th0), xv, inside))
    return QuasiVertexResult(edge=edge, ok=not any(cr.inside for cr in out), crossings=tuple(out))
