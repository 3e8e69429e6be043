"""Planar geometry of the part and the jaws used by the mechanics model (MECHANICS.md §1-§2).

All functions take mm and radians (internal module); frames as in DESIGN.md §2.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.typed import Array, Points2D, Vec2, readonly


def _next(a: Array) -> Array:
    """a shifted by one along axis 0 (a[1], ..., a[n-1], a[0]); cheaper than np.roll."""
    return np.concatenate((a[1:], a[:1]))


__all__ = [
    "PartGeometry",
    "cross2",
    "extreme_abscissa",
    "fast_linspace",
    "jam_margin",
    "jaw_extreme_abscissa",
    "part_geometry",
    "polygon_area",
    "rotate",
    "rotation",
    "sorted_unique",
]


def cross2(a: Array, b: Array) -> Array:
    """2D cross product a x b = a_x b_z - a_z b_x over the last axis."""
    return np.asarray(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], dtype=np.float64)


def rotation(theta: float) -> Array:
    """(2, 2) CCW rotation R(theta), theta in radians (MECHANICS §1)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def rotate(points: Points2D, theta: float) -> Points2D:
    """R(theta) p for (n, 2) points, theta in radians."""
    return np.asarray(points, dtype=np.float64) @ rotation(theta).T


def polygon_area(poly: Points2D) -> float:
    """Signed area (CCW positive) of a (n, 2) polygon, mm^2."""
    x, z = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, _next(z)) - np.dot(z, _next(x)))


@dataclass(frozen=True, slots=True)
class PartGeometry:
    """Derived quantities of a validated part (MECHANICS §2).

    vertices : (n, 2) mm, body frame. com : (2,) mm. theta_f : rad.
    r, alpha : (n,) |v_j| and atan2(z_j, x_j) (vertex functions V_j = r_j sin(theta + alpha_j)).
    psi : (n,) rad, body direction angle of edge e_i = v_i -> v_{i+1}.
    length : (n,) mm. d : (n,) mm, line offset d_i = v_i x u_i >= 0.
    rho : mm, max_j |v_j|. x2 : mm, abscissa of v_2. theta_land : rad.
    vertices_final : (n, 2) mm, R(theta_f) v_j in W at the final grasp (read-only, computed once
    by ``part_geometry``; None when built directly, then ``final_vertices`` computes it).
    """

    vertices: Points2D
    com: Vec2
    theta_f: float
    r: Array
    alpha: Array
    psi: Array
    length: Array
    d: Array
    rho: float
    x2: float
    theta_land: float
    vertices_final: Points2D | None = None

    @property
    def n(self) -> int:
        """Number of vertices."""
        return int(self.vertices.shape[0])

    def final_vertices(self) -> Points2D:
        """(n, 2) vertices at the final grasp in W, R(theta_f) v_j (read-only when precomputed)."""
        if self.vertices_final is not None:
            return self.vertices_final
        return rotate(self.vertices, self.theta_f)

    def edge_line(self, i: int, theta: float) -> tuple[Vec2, Vec2, Vec2]:
        """(v_i(theta), u_i(theta), n_i(theta)) of edge i in the semi-position (rotation about P)."""
        phi = float(self.psi[i]) + theta
        u = np.array([math.cos(phi), math.sin(phi)])
        n = np.array([-u[1], u[0]])
        return rotate(self.vertices[i : i + 1], theta)[0], u, n


def part_geometry(vertices: Points2D, com: Vec2, theta_f: float) -> PartGeometry:
    """Build PartGeometry from body-frame vertices (assumed valid, MECHANICS §1.1).

    The edge vectors and the vertices share one (2n, 2) array so that one ``hypot`` and one
    ``arctan2`` call give length, r and psi, alpha (numpy's vectorised results do not depend on
    the position in the array, so the values equal separate calls; the columns are strided views
    as before: the same ufunc loops). d_i = x_i (e_z / l_i) - z_i (e_x / l_i)
    (= ``cross2(v, e / l)``) and rho = max r are taken on Python floats: the same IEEE
    operations, fewer numpy calls (n ~ 10).
    """
    v = np.asarray(vertices, dtype=np.float64)
    n = len(v)
    ev = np.concatenate((v[1:], v[:1], v))
    ev[:n] -= v  # rows e_i = v_{i+1} - v_i, then the vertices
    evx, evz = ev[:, 0], ev[:, 1]
    h = np.hypot(evx, evz)
    ang = np.arctan2(evz, evx)
    h.setflags(write=False)  # the views below inherit it
    ang.setflags(write=False)
    length, r, psi, alpha = h[:n], h[n:], ang[:n], ang[n:]
    rows, hl, al = ev.tolist(), h.tolist(), ang.tolist()
    d = np.array(
        [
            x * (c / ln) - z * (a / ln)
            for (a, c), (x, z), ln in zip(rows[:n], rows[n:], hl, strict=False)
        ],
        dtype=np.float64,
    )
    d.setflags(write=False)
    theta_land = math.pi - max(al[n + 1 :]) if n > 1 else math.nan
    vf = v @ rotation(float(theta_f)).T  # = rotate(v, theta_f)
    vf.setflags(write=False)
    rho = max(hl[n:])  # = r.max() (no NaN)
    return PartGeometry(  # positional: vertices, com, theta_f, r, alpha, psi, length, d, rho, ...
        readonly(v, copy=False),
        readonly(np.asarray(com, dtype=np.float64), copy=False),
        float(theta_f),
        r,
        alpha,
        psi,
        length,
        d,
        rho,
        rows[n + 1][0],
        theta_land,
        vf,
    )


def _extreme_edges(a: Array, b: Array, z: Array, side: str) -> Array:
    za, zb = a[:, 1][None, :], b[:, 1][None, :]
    zz = z[:, None]
    inside = (zz >= np.minimum(za, zb)) & (zz <= np.maximum(za, zb))
    dz = zb - za
    flat = dz == 0.0
    s = (zz - za) / np.where(flat, 1.0, dz)
    xa, xb = a[:, 0], b[:, 0]
    x = xa[None, :] + s * (xb - xa)[None, :]
    if side == "right":  # np.where broadcasts the (E,) flat-edge ends over the k heights
        x = np.where(flat, np.maximum(xa, xb), x)
        out = np.where(inside, x, -np.inf).max(axis=1)
    else:
        x = np.where(flat, np.minimum(xa, xb), x)
        out = np.where(inside, x, np.inf).min(axis=1)
    return np.asarray(np.where(np.isfinite(out), out, np.nan))


def extreme_abscissa(poly: Points2D, z: Array, side: str) -> Array:
    """Right- (side "right") or leftmost ("left") abscissa of a polygon at heights z.

    Parameters
    ----------
    poly : (n, 2) mm, polygon (convex for a single interval per height).
    z : (k,) mm.

    Returns
    -------
    (k,) mm; NaN where the horizontal line at z misses the polygon.
    """
    z = np.atleast_1d(np.asarray(z, dtype=np.float64))
    a = np.asarray(poly, dtype=np.float64)
    return _extreme_edges(a, _next(a), z, side)


def fast_linspace(a: float, b: float, num: int) -> Array:
    """``np.linspace(a, b, num)`` for float endpoints, num >= 2: the same operations (and values)
    without its argument handling (it runs a dozen times per check)."""
    a, b = float(a), float(b)
    div = num - 1
    delta = b - a
    step = delta / div
    y = np.arange(0, num, dtype=np.float64)
    if step == 0:  # denormal handling of np.linspace (gh-5437)
        y /= div
        y *= delta
    else:
        y *= step
    y += a
    y[-1] = b
    return y


def sorted_unique(a: Array) -> Array:
    """``np.unique`` of a 1-D float array without NaN (same values, less call overhead)."""
    s = np.sort(a)
    if len(s) < 2:
        return s
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    out: Array = s[keep]
    return out


def jaw_extreme_abscissa(pieces: Sequence[Points2D], z: Array, side: str) -> Array:
    """x_J(z): min x (jaw R) / max x (jaw L) of the jaw polygon J_X at heights z (§2.5).

    Parameters
    ----------
    pieces : convex pieces of J_X (core.mechanics.design.module_polygons).
    z : (k,) mm.

    Returns
    -------
    (k,) mm; NaN where no piece exists at z.
    """
    z = np.atleast_1d(np.asarray(z, dtype=np.float64))
    a = np.concatenate([np.asarray(p, dtype=np.float64) for p in pieces])
    b = np.concatenate([_next(np.asarray(p, dtype=np.float64)) for p in pieces])
    other = "left" if side == "right" else "right"
    return _extreme_edges(a, b, z, other)


# --------------------------------------------------------------------------- closed-form m_jam (§5.3)
# m_jam = min_{x in Q} ||x||_1, Q = conv{w_1..w_6} (a polytope in R^3). The minimum of the convex
# piecewise-linear ||.||_1 over Q is attained at a vertex of Q cut by the coordinate planes:
# a w_k, a point where a segment [w_a, w_b] crosses a plane x_j = 0, a point where a triangle
# (w_a, w_b, w_c) meets an axis, or the origin when 0 is in Q (docs/mechanics.md §J). Every
# candidate lies in Q, so the minimum over candidates is exact. All three kinds are written with
# the pair cross products C = w_a x w_b (docs/mechanics.md §J for the identities).
_PAIRS = np.array(list(itertools.combinations(range(6), 2)))  # (15, 2)
_TRIPLES = np.array(list(itertools.combinations(range(6), 3)))  # (20, 3)
_PIDX = {tuple(q): a for a, q in enumerate(_PAIRS.tolist())}
# pair ids of the edges (a, b), (b, c), (a, c) of every triangle a < b < c, concatenated (60,)
_TRI_EDGES = np.array(
    [_PIDX[(a, b)] for a, b, _ in _TRIPLES]
    + [_PIDX[(b, c)] for _, b, c in _TRIPLES]
    + [_PIDX[(a, c)] for a, _, c in _TRIPLES]
)
_CYC = np.array([0, 1, 2, 0, 1, 2, 0])[:, None]  # coordinates 0, 1, 2 repeated cyclically
_PA, _PB = _PAIRS[:, 0][None, :], _PAIRS[:, 1][None, :]
_TRI_A = (np.array([1, 2, 0])[:, None], _TRIPLES[:, 0][None, :])  # coords (1, 2, 0) of vertex a
# points per block: larger (3, 60, p) temporaries (> ~128 KB) are mmap-allocated and page-faulted
# on every call (130 points in one block: 0.29 ms, in two blocks: 0.16 ms)
_JAM_BLOCK = 65


def jam_margin(w: Array) -> Array:
    """Closed-form m_jam = min over the simplex of ||sum_k lambda_k w_k||_1 (MECHANICS §5.3).

    Parameters
    ----------
    w : (p, 6, 3) wrenches (f_x, f_z, (r x f)/rho), ||f||_2 = 1. Evaluated in the layout
        (3, 6, p); a (p, 6, 3) view of a C-contiguous (3, 6, p) array is used without a copy.

    Returns
    -------
    (p,) m_jam >= 0 (0 iff 0 is in conv{w}); equal to the LP value (tests compare with HiGHS).

    Notes
    -----
    With C = w_a x w_b for the 15 pairs: the crossing of [w_a, w_b] with x_j = 0 (w_a,j w_b,j
    < 0; a touching end is a vertex candidate) has ||x||_1 = (|C_j+1| + |C_j+2|) / |w_a,j -
    w_b,j|. Axis j meets triangle (a, b, c) iff the j-components of C_ab, C_bc, C_ca are not of
    mixed sign and not all zero (the projected triangle contains the origin), at x_j = T / N_j
    with T = w_a . C_bc and N = C_ab + C_bc + C_ca = (w_b - w_a) x (w_c - w_a). The axis meets
    Q in [min x_j, max x_j] over those triangles (Q's boundary facets are among them), so 0 is
    in Q iff some axis has min x_j <= 0 <= max x_j, and otherwise the triangle candidates reduce
    to min(|min x_j|, |max x_j|).
    """
    w = np.asarray(w, dtype=np.float64)
    if w.shape[0] > _JAM_BLOCK + _JAM_BLOCK // 4:  # keep every temporary below ~100 KB
        parts = [jam_margin(w[j : j + _JAM_BLOCK]) for j in range(0, w.shape[0], _JAM_BLOCK)]
        return np.concatenate(parts)
    wt = np.ascontiguousarray(w.transpose(2, 1, 0))  # (3, 6, p)
    p = wt.shape[2]
    best: Array = np.abs(wt).sum(axis=0).min(axis=0)  # vertices
    wa, wb = wt[_CYC, _PA], wt[_CYC, _PB]  # (7, 15, p): coordinates 0, 1, 2, 0, 1, 2, 0
    c = wa[2:6] * wb[3:7]
    c -= wa[3:7] * wb[2:6]  # (4, 15, p): components 1, 2, 0, 1 of C = w_a x w_b
    # segments crossing x_j = 0, j = 0, 1, 2 (rows of a3, b3 and of num)
    a3, b3 = wa[:3], wb[:3]
    cross = a3 * b3 < 0.0
    ac = np.abs(c)
    num = ac[0:3] + ac[1:4]  # |C_j+1| + |C_j+2|
    den = a3 - b3
    np.abs(den, out=den)
    seg = np.empty((3, 15, p))
    seg.fill(np.inf)
    np.divide(num, den, out=seg, where=cross)
    np.minimum(best, seg.reshape(-1, p).min(axis=0), out=best)
    # triangles meeting the axes (rows: axes 1, 2, 0 with the components of c)
    g = c[:3, _TRI_EDGES]  # (3, 60, p): C_ab | C_bc | C_ac per triangle
    pos, neg = g > 0.0, g < 0.0
    anyp = pos[:, :20] | pos[:, 20:40]
    anyp |= neg[:, 40:]  # C_ca = -C_ac
    anyn = neg[:, :20] | neg[:, 20:40]
    anyn |= pos[:, 40:]
    inside = anyp ^ anyn  # some nonzero orientation and no sign mix
    y = g[:, 20:40]
    n = g[:, :20] + y
    n -= g[:, 40:]  # N = C_ab + C_bc + C_ca (nonzero where inside)
    ta = wt[_TRI_A]  # (3, 20, p)
    tt = (ta * y).sum(axis=0)  # T = w_a . (w_b x w_c)
    tq = np.empty((3, 20, p))
    tq.fill(np.nan)
    np.divide(tt, n, out=tq, where=inside)  # x_j of the crossing; NaN where the axis misses
    lo = np.fmin.reduce(tq, axis=1)
    hi = np.fmax.reduce(tq, axis=1)
    origin = ((lo <= 0.0) & (hi >= 0.0)).any(axis=0)
    np.abs(lo, out=lo)
    np.abs(hi, out=hi)
    np.minimum(best, np.fmin.reduce(np.fmin(lo, hi), axis=0, initial=np.inf), out=best)
    best[origin] = 0.0
    return best
