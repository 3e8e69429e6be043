"""Kernel of J_max synthesis (core.mechanics.synthesis): candidate contacts and module trimming.

Private (imported only inside core.mechanics). Everything here is geometry of the part's swept
region in one jaw's frame (MECHANICS.md §3, §8.1): for a contact point c of jaw X on the part's
final-pose boundary, the part occupies ``P_X(theta) = R(theta) Part + (t_X(theta), 0)`` with
``t_X(theta) = x_c - X(theta, z_c)`` (X = right-/leftmost abscissa of the rotated part at height
z_c). A module on the final line of edge e occupies, at each height z of its band, the horizontal
interval between that line and the plate front, so it is clear of the part iff no part point at
any theta lies beyond the line (outward of the part) at a height of the band. The blocked heights
of a line at one theta are the z-range of the convex set {part beyond the line}, computed here for
every chain edge, every part edge and every sampled theta in one vectorised pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from core.mechanics.geometry import PartGeometry
from core.typed import Array, Side

__all__ = [
    "ChainEdge",
    "Trimmed",
    "chain_edges",
    "contact_ceiling",
    "rotated_part",
    "translation_samples",
    "trim_jaw",
]


@dataclass(frozen=True, slots=True)
class ChainEdge:
    """A part edge facing jaw ``side`` at theta_f (§2.1, §1 step 5).

    edge : index i of e_i = v_i -> v_{i+1}. p0 : (2,) final-pose v_i (W, mm). u : (2,) unit
    direction v_i -> v_{i+1} at theta_f (CCW order). n : (2,) inward normal. length : mm.
    lo, hi : usable arclength range along u (mm from p0) after the vertex clearance and the
    table clearance.
    """

    side: Side
    edge: int
    p0: Array
    u: Array
    n: Array
    length: float
    lo: float
    hi: float

    def point(self, s: float) -> Array:
        """W point at arclength s (mm) along the edge's final line."""
        out: Array = self.p0 + s * self.u
        return out

    def arclength(self, z: Array) -> Array:
        """Arclength (mm) of the line point at height z (the edge is never horizontal)."""
        out: Array = (np.asarray(z, dtype=np.float64) - self.p0[1]) / self.u[1]
        return out


@dataclass(frozen=True, slots=True)
class Trimmed:
    """The jaw a contact admits: free pieces of every chain edge (arclength pairs per edge).

    pieces : tuple of (edge index into the chain list, s_lo, s_hi) sorted along the chain.
    contact_piece : index into ``pieces`` of the piece that ends at the contact, or -1 when the
    contact cannot be an endpoint (the part crosses its line on both sides of it).
    x_reach : extreme abscissa the swept part reaches at any theta within the heights of the
    jaw's endpoints (mm, W), for the plate front.
    """

    pieces: tuple[tuple[int, float, float], ...]
    contact_piece: int
    x_reach: float


def chain_edges(
    geom: PartGeometry, side: Side, eps: float, table_clearance: float, sin_min: float
) -> list[ChainEdge]:
    """Edges on the chain facing ``side`` at theta_f (sin phi > sin_min for R, < -sin_min for L).

    The usable range keeps ``eps`` from both vertices (EPS_FINAL, §9; ``eps`` also stands for
    the moving clearance of the contact, §2.4) and stays ``table_clearance`` above the table
    (a jaw never reaches z = 0: its plate must end above it, §1.6).
    """
    vf = geom.final_vertices()
    n = geom.n
    out: list[ChainEdge] = []
    for i in range(n):
        phi = float(geom.psi[i]) + geom.theta_f
        s = math.sin(phi)
        if (side == "right" and s <= sin_min) or (side == "left" and s >= -sin_min):
            continue
        p0 = np.array(vf[i], dtype=np.float64)
        u = np.array([math.cos(phi), s])
        ln = float(geom.length[i])
        lo, hi = eps, ln - eps
        # heights below the table clearance are not usable (z is monotone along the edge)
        if s > 0:  # rising edge (jaw R): the low end is p0
            lo = max(lo, (table_clearance - float(p0[1])) / s)
        else:  # falling edge (jaw L): the low end is v_{i+1}
            hi = min(hi, (table_clearance - float(p0[1])) / s)
        if hi - lo <= 0.0:
            continue
        out.append(ChainEdge(side, i, p0, u, np.array([-u[1], u[0]]), ln, lo, hi))
    return out


def rotated_part(geom: PartGeometry, theta: Array) -> Array:
    """(T, n, 2) semi-position R(theta) v_j (rotation about P) at each theta (rad)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    x, z = geom.vertices[:, 0][None, :], geom.vertices[:, 1][None, :]
    return np.stack([c * x - s * z, s * x + c * z], axis=-1)


def _extreme_at(rot: Array, z: float, side: Side) -> Array:
    """(T,) right-/leftmost abscissa of each rotated part at height z (NaN if missed)."""
    a = rot
    b = np.roll(rot, -1, axis=1)
    za, zb = a[..., 1], b[..., 1]
    inside = (z >= np.minimum(za, zb)) & (z <= np.maximum(za, zb))
    dz = zb - za
    flat = dz == 0.0
    f = (z - za) / np.where(flat, 1.0, dz)
    x = a[..., 0] + f * (b[..., 0] - a[..., 0])
    if side == "right":
        x = np.where(flat, np.maximum(a[..., 0], b[..., 0]), x)
        out = np.where(inside, x, -np.inf).max(axis=1)
    else:
        x = np.where(flat, np.minimum(a[..., 0], b[..., 0]), x)
        out = np.where(inside, x, np.inf).min(axis=1)
    res: Array = np.where(np.isfinite(out), out, np.nan)
    return res


def contact_ceiling(rot: Array) -> float:
    """min over theta of the part's top height max_j V_j(theta) (mm): a contact above it is lost
    somewhere on [0, theta_f] (§2.2)."""
    return float(rot[..., 1].max(axis=1).min())


def translation_samples(rot: Array, contact: Array, side: Side) -> Array:
    """(T,) t_X(theta) = x_c - X(theta, z_c) (§3), NaN where the contact height is missed."""
    return float(contact[0]) - _extreme_at(rot, float(contact[1]), side)


def _blocked_ranges(pts: Array, chain: list[ChainEdge], thr: float) -> tuple[Array, Array]:
    """Per chain edge and theta the arclength range of {part beyond the edge's final line}.

    pts : (T, n, 2) part in the jaw frame. Returns (lo, hi), each (E, T); lo > hi = empty.
    """
    p0 = np.stack([c.p0 for c in chain])  # (E, 2)
    nrm = np.stack([c.n for c in chain])
    uz = np.array([c.u[1] for c in chain])
    rel = pts[None, :, :, :] - p0[:, None, None, :]  # (E, T, n, 2)
    s = -(rel[..., 0] * nrm[:, None, None, 0] + rel[..., 1] * nrm[:, None, None, 1]) - thr
    z = pts[None, :, :, 1]  # (1, T, n)
    s_b = np.roll(s, -1, axis=2)
    z_b = np.roll(z, -1, axis=2)
    beyond = s > 0.0
    z_in_lo = np.where(beyond, z, np.inf).min(axis=2)
    z_in_hi = np.where(beyond, z, -np.inf).max(axis=2)
    cross = (s > 0.0) != (s_b > 0.0)
    den = np.where(cross, s_b - s, 1.0)
    zc = z + (-s / den) * (z_b - z)
    z_lo = np.minimum(z_in_lo, np.where(cross, zc, np.inf).min(axis=2))
    z_hi = np.maximum(z_in_hi, np.where(cross, zc, -np.inf).max(axis=2))
    # heights -> arclength along each line (monotone; decreasing for falling edges)
    a = (z_lo - p0[:, 1][:, None]) / uz[:, None]
    b = (z_hi - p0[:, 1][:, None]) / uz[:, None]
    empty = ~np.isfinite(z_lo)
    lo = np.where(empty, np.inf, np.minimum(a, b))
    hi = np.where(empty, -np.inf, np.maximum(a, b))
    return lo, hi


def _merge(iv: list[tuple[float, float]]) -> list[tuple[float, float]]:
    iv = sorted(iv)
    out: list[tuple[float, float]] = []
    for a, b in iv:
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def trim_jaw(
    rot: Array,
    theta: Array,
    chain: list[ChainEdge],
    contact_edge: int,
    contact_s: float,
    side: Side,
    *,
    thr: float,
    dilation: float,
    min_piece: float,
) -> Trimmed | None:
    """Free pieces of the chain's edges when jaw ``side`` touches the part at the contact.

    Parameters
    ----------
    rot : (T, n, 2) rotated part (``rotated_part``) at ``theta`` (T,) rad, 0 and theta_f included.
    chain : the jaw's chain edges; contact_edge indexes it, contact_s is the contact's arclength.
    thr : mm, a part point counts as beyond a line when farther than this (the erosion, §8.1).
    dilation : mm, every blocked arclength interval is widened by this on each side (the theta
        sampling; the check of the assembled design decides), except across the contact itself.
    min_piece : mm, free pieces shorter than this are dropped.

    Returns
    -------
    Trimmed, or None when the contact is lost at some sampled theta.
    """
    ce = chain[contact_edge]
    c = ce.point(contact_s)
    t = translation_samples(rot, c, side)
    if not np.all(np.isfinite(t)):
        return None
    pts = rot.copy()
    pts[..., 0] += t[:, None]
    lo, hi = _blocked_ranges(pts, chain, thr)
    pieces: list[tuple[int, float, float]] = []
    contact_piece = -1
    contact_s_ok = False
    for e, edge in enumerate(chain):
        iv = [
            (float(a) - dilation, float(b) + dilation)
            for a, b in zip(lo[e], hi[e], strict=True)
            if a <= b and b >= edge.lo - dilation and a <= edge.hi + dilation
        ]
        blocked = _merge(iv)
        if e == contact_edge:
            # the part touches the contact at every theta, so the intervals next to it start at
            # the contact: clamp them there; one reaching well past it on both sides = no piece
            # can end at the contact
            fixed: list[tuple[float, float]] = []
            both = False
            for a, b in blocked:
                if a < contact_s < b:
                    below, above = contact_s - a, b - contact_s
                    if min(below, above) > 2.0 * dilation + 1e-9:
                        both = True
                    if above >= below:
                        fixed.append((contact_s, b))
                    else:
                        fixed.append((a, contact_s))
                else:
                    fixed.append((a, b))
            blocked = fixed if not both else blocked
            contact_s_ok = not both and edge.lo - 1e-9 <= contact_s <= edge.hi + 1e-9
        free: list[tuple[float, float]] = []
        cur = edge.lo
        for a, b in blocked:
            if a > cur:
                free.append((cur, min(a, edge.hi)))
            cur = max(cur, b)
            if cur >= edge.hi:
                break
        if cur < edge.hi:
            free.append((cur, edge.hi))
        for a, b in free:
            if b - a < min_piece:
                continue
            if (
                e == contact_edge
                and contact_s_ok
                and (abs(a - contact_s) <= 1e-9 or abs(b - contact_s) <= 1e-9)
            ):
                contact_piece = len(pieces)
            pieces.append((e, a, b))
    reach = _reach(pts, pieces, chain, side)
    return Trimmed(tuple(pieces), contact_piece, reach)


def _reach(
    pts: Array, pieces: list[tuple[int, float, float]], chain: list[ChainEdge], side: Side
) -> float:
    """Extreme abscissa of the swept part within the jaw's height band (for the plate front)."""
    if not pieces:
        return math.nan
    zs = [float(chain[e].point(s)[1]) for e, a, b in pieces for s in (a, b)]
    z_lo, z_hi = min(zs) - 5.0, max(zs) + 5.0  # the default plate's band (§1.6), generously
    z = pts[..., 1]
    x = pts[..., 0]
    inside = (z >= z_lo) & (z <= z_hi)
    if side == "right":
        return float(np.where(inside, x, -np.inf).max())
    return float(np.where(inside, x, np.inf).min())
