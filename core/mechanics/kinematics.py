"""Kinematics of the toppling phase, MECHANICS.md §2-§3 (closed form, vectorised over theta).

Angles in radians (internal module), lengths in mm, frames of DESIGN.md §2. The part in jaw X's
frame is R(theta) p + (t_X(theta), 0); the contact vertex A (jaw R) at height z_A touches the
right-chain edge i(theta), A' (jaw L) the left-chain edge k(theta).

Closed forms (derivations in docs/mechanics.md §K):

* V_j(theta) = r_j sin(theta + alpha_j)                                 (vertex function)
* X_i(theta, z) = (d_i + z cos phi_i) / sin phi_i,  phi_i = psi_i + theta  (boundary abscissa)
* h = dt/dtheta = (z + d_i cos phi_i) / sin^2 phi_i                      (normal-line height)
* switch angles V_j(theta*) = z: theta* = asin(z / r_j) - alpha_j, pi - asin(z / r_j) - alpha_j
* X = 0  <=>  cos phi = -d / z;   h = 0  <=>  cos phi = -z / d

Regimes split [0, theta_f] at all of these, so inside a regime the contact edges, the slip signs
sigma_A = sign X_A, sigma_A' = -sign X_A' and the signs of h are constant.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from core.mechanics.geometry import PartGeometry
from core.typed import Array, Side, Vec2

__all__ = [
    "ContactKinematics",
    "EdgeTranslation",
    "Regime",
    "Switch",
    "contact_edges",
    "contact_kinematics",
    "edge_abscissa",
    "normal_line_height",
    "switch_angles",
    "translation_at",
    "vertex_functions",
]


@dataclass(frozen=True, slots=True, eq=False)
class EdgeTranslation:
    """t_X(theta) of one contact sliding on part edges (MECHANICS.md §3), vectorised.

    Attributes
    ----------
    x, z : float, mm
        The contact point in jaw X's frame (= W at the final grasp).
    starts : (r,) float, rad
        Start angle of each regime (ascending, ``starts[0]`` = 0); regime k covers
        [starts[k], starts[k + 1]) and the last one extends to theta_f and beyond.
    edges : (r,) int
        Contact edge of each regime (0-based), -1 where the contact is lost (t is NaN there).
    d, psi : (r,) float, mm and rad
        Line parameters of each regime's edge (0 where the edge is -1).
    """

    x: float
    z: float
    starts: Array
    edges: NDArray[np.intp]
    d: Array
    psi: Array
    _table: Array = field(init=False, repr=False)  # (5, r) rows of coefficients()

    def __post_init__(self) -> None:
        # a handful of regimes: the rows are built from Python floats in one array call
        r = len(self.edges)
        psi = self.psi.tolist()
        table = np.array(
            [
                [self.x] * r,
                self.d.tolist(),
                [self.z] * r,
                [math.cos(p) for p in psi],
                [math.sin(p) for p in psi],
            ]
        )
        if min(self.edges.tolist()) < 0:
            table[:, self.edges < 0] = np.nan
        object.__setattr__(self, "_table", table)

    def regime(self, theta: Array) -> NDArray[np.intp]:
        """(k,) regime index of each theta (rad); below 0 -> regime 0."""
        if len(self.starts) == 1:
            return np.zeros(np.shape(theta), dtype=np.intp)
        reg = np.searchsorted(self.starts, theta, side="right") - 1
        out: NDArray[np.intp] = np.clip(reg, 0, len(self.starts) - 1)
        return out

    def __call__(self, theta: Array) -> Array:
        """t_X(theta): (k,) rad -> (k,) mm; NaN where the contact is lost."""
        th = np.asarray(theta, dtype=np.float64)
        if len(self.edges) == 1 and self.edges[0] >= 0:
            phi = th + float(self.psi[0])
            return np.asarray(self.x - (float(self.d[0]) + self.z * np.cos(phi)) / np.sin(phi))
        reg = self.regime(th)
        phi = self.psi[reg] + th
        with np.errstate(divide="ignore", invalid="ignore"):  # lost regimes are masked
            x = (self.d[reg] + self.z * np.cos(phi)) / np.sin(phi)
        return np.asarray(np.where(self.edges[reg] >= 0, self.x - x, np.nan))

    def coefficients(self, reg: NDArray[np.intp]) -> Array:
        """(5, k) rows (x, d, z, cos psi, sin psi) of regimes ``reg`` for :func:`translation_at`
        (NaN columns where the contact is lost)."""
        out: Array = self._table[:, reg]
        return out


def translation_at(coef: Array, c: Array, s: Array) -> Array:
    """t = x - (d + z cos phi) / sin phi from cos/sin of theta (phi = theta + psi by the angle sum).

    Parameters
    ----------
    coef : (5, ...) rows (x, d, z, cos psi, sin psi) (``EdgeTranslation.coefficients``), each
        broadcastable with ``c``.
    c, s : arrays, cos and sin of theta.

    Returns
    -------
    t, mm, the broadcast shape.
    """
    cp, sp = coef[3], coef[4]
    out: Array = coef[0] - (coef[1] + coef[2] * (c * cp - s * sp)) / (s * cp + c * sp)
    return out


_PROBE = 1e-7  # rad: one-sided probe distance of a switch angle
_MERGE = 1e-10  # rad: breakpoints closer than this (also to 0, theta_f) are one (round-off)


def vertex_functions(geom: PartGeometry, theta: Array) -> Array:
    """(k, n) V_j(theta) = x_j sin theta + z_j cos theta (height of v_j, mm), §2."""
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    v = geom.vertices
    return np.asarray(np.sin(th)[:, None] * v[None, :, 0] + np.cos(th)[:, None] * v[None, :, 1])


def edge_abscissa(d: Array, phi: Array, z: float | Array) -> Array:
    """X_i(theta, z) = (d_i + z cos phi_i) / sin phi_i, mm (§3)."""
    return np.asarray((d + z * np.cos(phi)) / np.sin(phi))


def normal_line_height(d: Array, phi: Array, z: float | Array) -> Array:
    """h = (z + d cos phi) / sin^2 phi = dt/dtheta, mm/rad (§3)."""
    s = np.sin(phi)
    return np.asarray((z + d * np.cos(phi)) / (s * s))


def contact_edges(geom: PartGeometry, z: float, theta: Array, side: Side) -> Array:
    """(k,) int contact edge index at each theta (§2.2), -1 where there is no contact.

    Right chain (jaw R): sin phi_i > 0 and V_i <= z <= V_{i+1}; left chain: sin phi_k < 0 and
    V_{k+1} <= z <= V_k. At a switch the lower-index qualifying edge is returned.
    """
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    vv = vertex_functions(geom, th)
    v0, v1 = vv, np.concatenate([vv[:, 1:], vv[:, :1]], axis=1)  # v1[:, j] = V_{j+1}
    sphi = np.sin(geom.psi[None, :] + th[:, None])
    if side == "right":
        ok = (sphi > 0) & (v0 <= z) & (z <= v1)
    else:
        ok = (sphi < 0) & (v1 <= z) & (z <= v0)
    idx = np.where(ok.any(axis=1), ok.argmax(axis=1), -1)
    return np.asarray(idx, dtype=np.intp)


def _edges_at(
    v: tuple[list[float], list[float], list[float]], za: float, za2: float, t: float
) -> tuple[int, int]:
    """(i, k): contact edges of A (right chain, height za) and A' (left chain, za2) at one theta.

    Scalar twin of ``contact_edges`` (plain floats; n is small, one theta at a time): V_j and
    sin phi_j are the same IEEE operations as the vectorised form (sin t * x_j + cos t * z_j;
    numpy's float64 sin equals math.sin here, checked on 10^5 random angles), so the edges are
    the same, including the lower-index tie rule at a switch.
    """
    xs, zs, psi = v
    n = len(xs)
    st, ct = math.sin(t), math.cos(t)
    vv = [st * xj + ct * zj for xj, zj in zip(xs, zs, strict=True)]
    i = k = -1
    for j in range(n):
        v0, v1 = vv[j], vv[j + 1 if j + 1 < n else 0]
        if i < 0 or k < 0:
            sp = math.sin(psi[j] + t)
            if i < 0 and sp > 0 and v0 <= za <= v1:
                i = j
            if k < 0 and sp < 0 and v1 <= za2 <= v0:
                k = j
    return i, k


#: part vertex count above which ``_edges_batch`` evaluates the thetas in one numpy pass
_BATCH_MIN_N = 48


def _edges_batch(
    geom: PartGeometry,
    v: tuple[list[float], list[float], list[float]],
    za: float,
    za2: float,
    ts: list[float],
) -> list[tuple[int, int]]:
    """``_edges_at`` at every theta of ``ts``: the scalar loop on small parts, one vectorised
    pass (the same IEEE operations, hence the same edges) on large ones."""
    if geom.n <= _BATCH_MIN_N or len(ts) < 2:
        return [_edges_at(v, za, za2, t) for t in ts]
    t = np.asarray(ts, dtype=np.float64)[:, None]
    x, z = geom.vertices[None, :, 0], geom.vertices[None, :, 1]
    vv = np.sin(t) * x + np.cos(t) * z  # (k, n) V_j, as sin t * x_j + cos t * z_j
    v1 = np.concatenate([vv[:, 1:], vv[:, :1]], axis=1)
    sp = np.sin(geom.psi[None, :] + t)
    ri = (sp > 0) & (vv <= za) & (za <= v1)
    rk = (sp < 0) & (v1 <= za2) & (za2 <= vv)
    i = np.where(ri.any(axis=1), ri.argmax(axis=1), -1).tolist()
    k = np.where(rk.any(axis=1), rk.argmax(axis=1), -1).tolist()
    return list(zip(i, k, strict=True))


_TWO_PI = 2 * math.pi
_WRAP = 2 * math.pi - 1e-13


def _wrap(t: float) -> float:
    """t mod 2 pi, with values within 1e-13 below 2 pi mapped to just below 0 (round-off)."""
    t = t % _TWO_PI  # Python's float % equals np.mod (same fmod + sign rule)
    return t - _TWO_PI if t > _WRAP else t


def _switch_list(
    r: list[float], alpha: list[float], z: float, theta_f: float
) -> list[tuple[float, int]]:
    """Sorted [(theta*, j)] of ``switch_angles`` as plain floats (§2.3)."""
    rows: list[tuple[float, int]] = []
    for j, (rj, aj) in enumerate(zip(r, alpha, strict=True)):
        if rj <= 0.0 or z > rj:
            continue
        a = math.asin(min(1.0, z / rj))
        for th in (a - aj, math.pi - a - aj):
            th = _wrap(th)
            if 0.0 <= th <= theta_f:
                rows.append((th, j))
    rows.sort()
    return rows


def switch_angles(geom: PartGeometry, z: float, theta_f: float) -> Array:
    """(s, 2) [theta*, j] with V_j(theta*) = z for every vertex j, theta* in [0, theta_f] (§2.3)."""
    rows = _switch_list(geom.r.tolist(), geom.alpha.tolist(), z, theta_f)
    return np.array(rows, dtype=np.float64).reshape(-1, 2)


def _edge_zeros(
    psi: float, d: float, z: float, lo: float, hi: float, theta_f: float
) -> list[float]:
    """Angles in (lo, hi) where X = 0 or h = 0 of the edge (psi, d) at height z (§3)."""
    out: list[float] = []
    for c in ((-d / z) if z > 0 else math.nan, (-z / d) if d > 0 else math.nan):
        if not (-1.0 <= c <= 1.0):
            continue
        a = math.acos(c)
        for t in (a - psi, -a - psi):
            t = _wrap(t)
            if 0.0 <= t <= theta_f and lo + _MERGE < t < hi - _MERGE:
                out.append(t)
    return out


def _clean(cuts: list[float], theta_f: float) -> list[float]:
    """[0, sorted distinct inner cuts, theta_f]: cuts within _MERGE of 0, theta_f or of the
    previous cut are dropped (the same rule as np.unique + np.diff on the sorted cuts)."""
    inner = [t for t in sorted(set(cuts)) if _MERGE < t < theta_f - _MERGE]
    out = [0.0]
    out.extend(t for j, t in enumerate(inner) if j == 0 or t - inner[j - 1] > _MERGE)
    out.append(theta_f)
    return out


@dataclass(frozen=True, slots=True)
class Regime:
    """A theta interval [lo, hi] (rad) on which contact edges and signs are constant (§3).

    i, k : contact edges of A and A' (-1: contact lost). s_a, s_a2 : slip signs sigma_A,
    sigma_A' (+-1). sh_a, sh_a2 : signs of h_A, h_A' (+-1).
    """

    lo: float
    hi: float
    i: int
    k: int
    s_a: float
    s_a2: float
    sh_a: float
    sh_a2: float

    @property
    def lost(self) -> bool:
        """True when a contact does not exist on this regime (CONTACT_LOST)."""
        return self.i < 0 or self.k < 0


@dataclass(frozen=True, slots=True)
class Switch:
    """A contact-edge switch (§2.3): contact "toppling" (A) or "pushing" (A')."""

    contact: str
    vertex: int
    theta: float
    from_edge: int
    to_edge: int


def _sgn(x: float) -> float:
    return 1.0 if x > 0 else -1.0


@dataclass(frozen=True, slots=True, eq=False)
class ContactKinematics:
    """Kinematics of the contact pair (A, A') over [0, theta_f] (§2-§3)."""

    geom: PartGeometry
    a: Vec2
    a2: Vec2
    regimes: tuple[Regime, ...]
    switches: tuple[Switch, ...]

    @property
    def breakpoints(self) -> Array:
        """(r+1,) regime boundaries, rad."""
        return np.array([r.lo for r in self.regimes] + [self.regimes[-1].hi])

    def switch_angles_for(self, side: Side) -> tuple[float, ...]:
        """Switch angles (rad) of the contact of jaw ``side`` (where dt_X/dtheta jumps)."""
        name = "toppling" if side == "right" else "pushing"
        return tuple(s.theta for s in self.switches if s.contact == name)

    def translation(self, side: Side) -> EdgeTranslation:
        """t_X(theta): (k,) rad -> (k,) mm, vectorised; NaN where the contact is lost (§3).

        t_R = x_A - X_i(theta, z_A), t_L = x_A' - X_k(theta, z_A'); t_X(theta_f) = 0 when the
        contact lies on the final-pose boundary. Returned as data (``core.mechanics.kinematics``): the
        contact point and the contact edge of each run of regimes (consecutive regimes with the
        same edge merged: only switches change t's formula), callable like a function.
        """
        geom = self.geom
        pt = self.a if side == "right" else self.a2
        los: list[float] = []
        eds: list[int] = []
        for r in self.regimes:
            e = r.i if side == "right" else r.k
            if not eds or eds[-1] != e:
                los.append(r.lo)
                eds.append(e)
        d_all, psi_all = geom.d.tolist(), geom.psi.tolist()
        return EdgeTranslation(
            x=float(pt[0]),
            z=float(pt[1]),
            starts=np.array(los),
            edges=np.array(eds, dtype=np.intp),
            d=np.array([d_all[e] if e >= 0 else 0.0 for e in eds]),
            psi=np.array([psi_all[e] if e >= 0 else 0.0 for e in eds]),
        )


def contact_kinematics(geom: PartGeometry, a: Vec2, a2: Vec2) -> ContactKinematics:
    """Regimes and switches of the contact pair A (jaw R) and A' (jaw L), §2.2-§2.3, §3.

    Scalar work on plain floats (n vertices, a few breakpoints): the same operations as the
    vectorised forms ``switch_angles`` / ``contact_edges`` / ``edge_abscissa`` /
    ``normal_line_height``, hence the same regimes (docs/mechanics.md §K).
    """
    theta_f = geom.theta_f
    za, za2 = float(a[1]), float(a2[1])
    xs, zs = geom.vertices[:, 0].tolist(), geom.vertices[:, 1].tolist()
    psi, dd = geom.psi.tolist(), geom.d.tolist()
    r, alpha = geom.r.tolist(), geom.alpha.tolist()
    v = (xs, zs, psi)
    # pass 1: switch angles (edges constant between them); pass 2: zeros of X and h of the
    # edges actually in contact on each piece (signs constant between them)
    # keep only the switch angles where the contact edge really changes (or contact is lost)
    keep: list[float] = []
    sw = [
        (th, side)
        for z, side in ((za, 0), (za2, 1))
        for th, _ in _switch_list(r, alpha, z, theta_f)
    ]
    probes = [t for th, _ in sw for t in (max(th - _PROBE, 0.0), min(th + _PROBE, theta_f))]
    edges = _edges_batch(geom, v, za, za2, probes)
    for j, (th, side) in enumerate(sw):
        if edges[2 * j][side] != edges[2 * j + 1][side]:
            keep.append(th)
    b0 = _clean(keep, theta_f)
    cuts = b0[1:-1]
    at: dict[float, tuple[int, int]] = {}  # edges at the piece midpoints (this call only)
    mids = [0.5 * (lo + hi) for lo, hi in itertools.pairwise(b0)]
    for m, e in zip(mids, _edges_batch(geom, v, za, za2, mids), strict=True):
        at[m] = e
    for lo, hi in itertools.pairwise(b0):
        m = 0.5 * (lo + hi)
        i, k = at[m]
        if i >= 0:
            cuts += _edge_zeros(psi[i], dd[i], za, lo, hi, theta_f)
        if k >= 0:
            cuts += _edge_zeros(psi[k], dd[k], za2, lo, hi, theta_f)
    b = _clean(cuts, theta_f)
    regs: list[Regime] = []
    todo = [0.5 * (lo + hi) for lo, hi in itertools.pairwise(b)]
    todo = [m for m in todo if m not in at]
    for m, e in zip(todo, _edges_batch(geom, v, za, za2, todo), strict=True):
        at[m] = e
    for lo, hi in itertools.pairwise(b):
        m = 0.5 * (lo + hi)
        i, k = at[m]
        if i < 0 or k < 0:
            regs.append(Regime(lo, hi, i, k, 0.0, 0.0, 0.0, 0.0))
            continue
        pi_, pk = psi[i] + m, psi[k] + m
        si, ci, sk, ck = math.sin(pi_), math.cos(pi_), math.sin(pk), math.cos(pk)
        xa = (dd[i] + za * ci) / si  # edge_abscissa / normal_line_height of §3
        xa2 = (dd[k] + za2 * ck) / sk
        ha = (za + dd[i] * ci) / (si * si)
        ha2 = (za2 + dd[k] * ck) / (sk * sk)
        regs.append(Regime(lo, hi, i, k, _sgn(xa), -_sgn(xa2), _sgn(ha), _sgn(ha2)))
    switches: list[Switch] = []
    n = geom.n
    for r0, r1 in itertools.pairwise(regs):
        for name, e0, e1 in (("toppling", r0.i, r1.i), ("pushing", r0.k, r1.k)):
            if e0 != e1 and e0 >= 0 and e1 >= 0:
                vert = e1 if e1 == (e0 + 1) % n else (e0 if e0 == (e1 + 1) % n else -1)
                switches.append(Switch(name, vert, r0.hi, e0, e1))
    return ContactKinematics(
        geom, np.asarray(a, float), np.asarray(a2, float), tuple(regs), tuple(switches)
    )
