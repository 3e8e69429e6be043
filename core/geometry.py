"""Planar geometry of the part and the jaws used by the mechanics model (MECHANICS.md §1-§2).

All functions take mm and radians (internal module); frames as in DESIGN.md §2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.typed import Array, Points2D, Vec2

__all__ = [
    "PartGeometry",
    "cross2",
    "extreme_abscissa",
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
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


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
    e = np.roll(v, -1, axis=0) - v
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
    x = a[:, 0][None, :] + s * (b[:, 0] - a[:, 0])[None, :]
    xa = np.broadcast_to(a[:, 0][None, :], x.shape)
    xb = np.broadcast_to(b[:, 0][None, :], x.shape)
    if side == "right":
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
    return _extreme_edges(a, np.roll(a, -1, axis=0), z, side)


def jaw_extreme_abscissa(pieces: list[Points2D], z: Array, side: str) -> Array:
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
    b = np.concatenate([np.roll(np.asarray(p, dtype=np.float64), -1, axis=0) for p in pieces])
    other = "left" if side == "right" else "right"
    return _extreme_edges(a, b, z, other)
