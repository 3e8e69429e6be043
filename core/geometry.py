"""Planar geometry of the part and the jaws used by the mechanics model (MECHANICS.md §1-§2).

All functions take mm and radians (internal module); frames as in DESIGN.md §2.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from core.typed import Array, Points2D, Vec2


def _next(a: Array) -> Array:
    """a shifted by one along axis 0 (a[1], ..., a[n-1], a[0]); cheaper than np.roll."""
    return np.concatenate((a[1:], a[:1]))


__all__ = [
    "PartGeometry",
    "cross2",
    "extreme_abscissa",
    "jam_margin",
    "jaw_extreme_abscissa",
    "part_geometry",
    "polygon_area",
    "rotate",
    "rotation",
]


def _ro(a: Array) -> Array:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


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

    @property
    def n(self) -> int:
        """Number of vertices."""
        return int(self.vertices.shape[0])

    def final_vertices(self) -> Points2D:
        """(n, 2) vertices at the final grasp in W, R(theta_f) v_j."""
        return rotate(self.vertices, self.theta_f)

    def edge_line(self, i: int, theta: float) -> tuple[Vec2, Vec2, Vec2]:
        """(v_i(theta), u_i(theta), n_i(theta)) of edge i in the semi-position (rotation about P)."""
        phi = float(self.psi[i]) + theta
        u = np.array([math.cos(phi), math.sin(phi)])
        n = np.array([-u[1], u[0]])
        return rotate(self.vertices[i : i + 1], theta)[0], u, n


def part_geometry(vertices: Points2D, com: Vec2, theta_f: float) -> PartGeometry:
    """Build PartGeometry from body-frame vertices (assumed valid, MECHANICS §1.1)."""
    v = np.asarray(vertices, dtype=np.float64)
    e = _next(v) - v
    length = np.hypot(e[:, 0], e[:, 1])
    psi = np.arctan2(e[:, 1], e[:, 0])
    u = e / length[:, None]
    d = cross2(v, u)
    r = np.hypot(v[:, 0], v[:, 1])
    alpha = np.arctan2(v[:, 1], v[:, 0])
    theta_land = math.pi - float(np.max(alpha[1:])) if len(v) > 1 else math.nan
    return PartGeometry(
        vertices=_ro(v),
        com=_ro(np.asarray(com, dtype=np.float64)),
        theta_f=float(theta_f),
        r=_ro(r),
        alpha=_ro(alpha),
        psi=_ro(psi),
        length=_ro(length),
        d=_ro(d),
        rho=float(r.max()),
        x2=float(v[1, 0]),
        theta_land=theta_land,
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


def _linspace(a: float, b: float, num: int) -> Array:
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


def _sorted_unique(a: Array) -> Array:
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
    pieces : convex pieces of J_X (core.design.module_polygons).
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
# candidate lies in Q, so the minimum over candidates is exact.
_PAIRS = np.array(list(itertools.combinations(range(6), 2)))  # (15, 2)
_TRIPLES = np.array(list(itertools.combinations(range(6), 3)))  # (20, 3)
_TETRA = np.array(list(itertools.combinations(range(6), 4)))  # (15, 4)
_TIDX = {tuple(t): a for a, t in enumerate(_TRIPLES.tolist())}
# barycentric numerators of the origin in tetra (a, b, c, d): T[bcd], -T[acd], T[abd], -T[abc]
_TET_TRI = np.array(
    [
        [_TIDX[(b, c, d)], _TIDX[(a, c, d)], _TIDX[(a, b, d)], _TIDX[(a, b, c)]]
        for a, b, c, d in _TETRA
    ]
)
_TET_SGN = np.array([1.0, -1.0, 1.0, -1.0])
_AX_OTHER = np.array([[1, 2], [0, 2], [0, 1]])


def jam_margin(w: Array) -> Array:
    """Closed-form m_jam = min over the simplex of ||sum_k lambda_k w_k||_1 (MECHANICS §5.3).

    Parameters
    ----------
    w : (p, 6, 3) wrenches (f_x, f_z, (r x f)/rho), ||f||_2 = 1.

    Returns
    -------
    (p,) m_jam >= 0 (0 iff 0 is in conv{w}); equal to the LP value (tests compare with HiGHS).
    """
    # coordinate-major layout (3, p, 6): every step below works on contiguous (p, k) planes
    wt = np.ascontiguousarray(np.asarray(w, dtype=np.float64).transpose(2, 0, 1))
    best = np.abs(wt).sum(axis=0).min(axis=1)  # vertices
    # segments crossing x_j = 0: s_j = a_j / (a_j - b_j), point a + s_j (b - a)
    wa, wb = wt[:, :, _PAIRS[:, 0]], wt[:, :, _PAIRS[:, 1]]  # (3, p, 15)
    dab = wb - wa
    ok = (wa * wb) <= 0.0
    sj = np.where(ok, wa / np.where(ok & (dab != 0.0), -dab, 1.0), 0.0)  # (3 planes, p, 15)
    l1 = np.abs(wa[None, :, :, :] + sj[:, None, :, :] * dab[None, :, :, :]).sum(axis=1)
    best = np.minimum(best, np.where(ok, l1, np.inf).min(axis=(0, 2)))
    # triangles meeting axis j (the other two coordinates q, r vanish), all three axes at once
    ta, tb, tc = wt[:, :, _TRIPLES[:, 0]], wt[:, :, _TRIPLES[:, 1]], wt[:, :, _TRIPLES[:, 2]]
    e1, e2 = tb - ta, tc - ta  # (3, p, 20)
    q, r = _AX_OTHER[:, 0], _AX_OTHER[:, 1]
    e1q, e1r, e2q, e2r, taq, tar = e1[q], e1[r], e2[q], e2[r], ta[q], ta[r]  # (3 axes, p, 20)
    det = e1q * e2r - e1r * e2q
    nz = det != 0.0
    dd = np.where(nz, det, 1.0)
    beta = (tar * e2q - taq * e2r) / dd
    gam = (e1r * taq - e1q * tar) / dd
    inside = nz & (beta >= 0.0) & (gam >= 0.0) & (beta + gam <= 1.0)
    xj = np.abs(ta + beta * e1 + gam * e2)  # component j of the crossing point on axis j
    best = np.minimum(best, np.where(inside, xj, np.inf).min(axis=(0, 2)))
    # origin inside a tetrahedron (Caratheodory): m_jam = 0
    tri = (
        ta[0] * (tb[1] * tc[2] - tb[2] * tc[1])
        - ta[1] * (tb[0] * tc[2] - tb[2] * tc[0])
        + ta[2] * (tb[0] * tc[1] - tb[1] * tc[0])
    )  # (p, 20)
    lam = tri[:, _TET_TRI] * _TET_SGN  # (p, 15, 4)
    lmin, lmax = lam.min(axis=2), lam.max(axis=2)  # all >= 0 / all <= 0 / not all zero
    inside0 = ((lmin >= 0.0) | (lmax <= 0.0)) & ((lmin != 0.0) | (lmax != 0.0))
    out: Array = np.where(inside0.any(axis=1), 0.0, best)
    return out
