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
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from core.geometry import PartGeometry
from core.typed import Array, Side, Vec2

__all__ = [
    "ContactKinematics",
    "Regime",
    "Switch",
    "contact_edges",
    "contact_kinematics",
    "edge_abscissa",
    "normal_line_height",
    "switch_angles",
    "vertex_functions",
]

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


def _contact_edges_both(
    geom: PartGeometry, za: float, za2: float, theta: Array
) -> tuple[Array, Array]:
    """``contact_edges`` of A (right, height za) and A' (left, za2) at the same angles, from one
    evaluation of V and sin phi (row-wise identical to two ``contact_edges`` calls)."""
    th = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    vv = vertex_functions(geom, th)
    v0, v1 = vv, np.concatenate([vv[:, 1:], vv[:, :1]], axis=1)
    sphi = np.sin(geom.psi[None, :] + th[:, None])
    ok_r = (sphi > 0) & (v0 <= za) & (za <= v1)
    ok_l = (sphi < 0) & (v1 <= za2) & (za2 <= v0)
    i = np.where(ok_r.any(axis=1), ok_r.argmax(axis=1), -1)
    k = np.where(ok_l.any(axis=1), ok_l.argmax(axis=1), -1)
    return np.asarray(i, dtype=np.intp), np.asarray(k, dtype=np.intp)


def _in_range(th: Array, theta_f: float) -> Array:
    th = np.mod(th, 2 * math.pi)
    th = np.where(th > 2 * math.pi - 1e-13, th - 2 * math.pi, th)
    return th[(th >= 0.0) & (th <= theta_f)]


def switch_angles(geom: PartGeometry, z: float, theta_f: float) -> Array:
    """(s, 2) [theta*, j] with V_j(theta*) = z for every vertex j, theta* in [0, theta_f] (§2.3)."""
    rows: list[tuple[float, int]] = []
    for j in range(geom.n):
        r = float(geom.r[j])
        if r <= 0.0 or z > r:
            continue
        a = math.asin(min(1.0, z / r))
        for th in _in_range(np.array([a - geom.alpha[j], math.pi - a - geom.alpha[j]]), theta_f):
            rows.append((float(th), j))
    return np.array(sorted(rows), dtype=np.float64).reshape(-1, 2)


def _edge_zeros(geom: PartGeometry, edge: int, z: float, lo: float, hi: float) -> list[float]:
    """Angles in (lo, hi) where X_edge = 0 or h_edge = 0 at height z (regime boundaries, §3)."""
    out: list[float] = []
    d = float(geom.d[edge])
    for c in ((-d / z) if z > 0 else math.nan, (-z / d) if d > 0 else math.nan):
        if not (-1.0 <= c <= 1.0):
            continue
        a = math.acos(c)
        th = _in_range(np.array([a, -a]) - geom.psi[edge], geom.theta_f)
        out.extend(float(t) for t in th if lo + _MERGE < t < hi - _MERGE)
    return out


def _clean(cuts: list[float], theta_f: float) -> Array:
    inner = np.unique(np.array(cuts, dtype=np.float64))
    inner = inner[(inner > _MERGE) & (inner < theta_f - _MERGE)]
    if len(inner) > 1:
        inner = inner[np.concatenate([[True], np.diff(inner) > _MERGE])]
    return np.concatenate([[0.0], inner, [theta_f]])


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

    def translation(self, side: Side) -> Callable[[Array], Array]:
        """t_X(theta): (k,) rad -> (k,) mm, vectorised; NaN where the contact is lost (§3).

        t_R = x_A - X_i(theta, z_A), t_L = x_A' - X_k(theta, z_A'); t_X(theta_f) = 0 when the
        contact lies on the final-pose boundary.
        """
        geom = self.geom
        pt = self.a if side == "right" else self.a2
        x0, z0 = float(pt[0]), float(pt[1])
        # merge consecutive regimes with the same edge: only switches change t's formula
        los: list[float] = []
        eds: list[int] = []
        for r in self.regimes:
            e = r.i if side == "right" else r.k
            if not eds or eds[-1] != e:
                los.append(r.lo)
                eds.append(e)
        if len(eds) == 1 and eds[0] >= 0:
            psi, d = float(geom.psi[eds[0]]), float(geom.d[eds[0]])

            def t_one(theta: Array) -> Array:
                phi = np.asarray(theta, dtype=np.float64) + psi
                return np.asarray(x0 - (d + z0 * np.cos(phi)) / np.sin(phi))

            return t_one
        bps = np.array(los)
        edges = np.array(eds, dtype=np.intp)

        def t_of(theta: Array) -> Array:
            th = np.asarray(theta, dtype=np.float64)
            reg = np.clip(np.searchsorted(bps, th, side="right") - 1, 0, len(edges) - 1)
            e = edges[reg]
            safe = np.where(e >= 0, e, 0)
            phi = geom.psi[safe] + th
            with np.errstate(divide="ignore", invalid="ignore"):  # lost regimes are masked
                x = edge_abscissa(geom.d[safe], phi, z0)
            return np.asarray(np.where(e >= 0, x0 - x, np.nan))

        return t_of


def contact_kinematics(geom: PartGeometry, a: Vec2, a2: Vec2) -> ContactKinematics:
    """Regimes and switches of the contact pair A (jaw R) and A' (jaw L), §2.2-§2.3, §3."""
    theta_f = geom.theta_f
    za, za2 = float(a[1]), float(a2[1])
    sw_a, sw_a2 = switch_angles(geom, za, theta_f), switch_angles(geom, za2, theta_f)
    # pass 1: switch angles (edges constant between them); pass 2: zeros of X and h of the
    # edges actually in contact on each piece (signs constant between them)
    # keep only the switch angles where the contact edge really changes (or contact is lost)
    keep: list[float] = []
    probes: tuple[tuple[Array, float, Side], ...] = ((sw_a, za, "right"), (sw_a2, za2, "left"))
    for sw, z, side in probes:
        if len(sw):
            th = sw[:, 0]
            # one call for both one-sided probes (rows are independent)
            probe = np.concatenate([np.maximum(th - _PROBE, 0.0), np.minimum(th + _PROBE, theta_f)])
            ba = contact_edges(geom, z, probe, side)
            keep += th[ba[: len(th)] != ba[len(th) :]].tolist()
    b0 = _clean(keep, theta_f)
    m0 = 0.5 * (b0[:-1] + b0[1:])
    i0, k0 = _contact_edges_both(geom, za, za2, m0)
    cuts = list(b0[1:-1])
    for lo, hi, i, k in zip(b0[:-1], b0[1:], i0, k0, strict=True):
        if i >= 0:
            cuts += _edge_zeros(geom, int(i), za, lo, hi)
        if k >= 0:
            cuts += _edge_zeros(geom, int(k), za2, lo, hi)
    b = _clean(cuts, theta_f)
    mids = 0.5 * (b[:-1] + b[1:])
    ii, kk = _contact_edges_both(geom, za, za2, mids)
    regs: list[Regime] = []
    for lo, hi, m, i, k in zip(b[:-1], b[1:], mids, ii, kk, strict=True):
        if i < 0 or k < 0:
            regs.append(Regime(float(lo), float(hi), int(i), int(k), 0.0, 0.0, 0.0, 0.0))
            continue
        pi_, pk = geom.psi[i] + m, geom.psi[k] + m
        xa = float(edge_abscissa(geom.d[i], pi_, za))
        xa2 = float(edge_abscissa(geom.d[k], pk, za2))
        ha = float(normal_line_height(geom.d[i], pi_, za))
        ha2 = float(normal_line_height(geom.d[k], pk, za2))
        regs.append(
            Regime(float(lo), float(hi), int(i), int(k), _sgn(xa), -_sgn(xa2), _sgn(ha), _sgn(ha2))
        )
    switches: list[Switch] = []
    for r0, r1 in itertools.pairwise(regs):
        for name, e0, e1 in (("toppling", r0.i, r1.i), ("pushing", r0.k, r1.k)):
            if e0 != e1 and e0 >= 0 and e1 >= 0:
                n = geom.n
                vert = e1 if e1 == (e0 + 1) % n else (e0 if e0 == (e1 + 1) % n else -1)
                switches.append(Switch(name, vert, r0.hi, e0, e1))
    return ContactKinematics(
        geom, np.asarray(a, float), np.asarray(a2, float), tuple(regs), tuple(switches)
    )
