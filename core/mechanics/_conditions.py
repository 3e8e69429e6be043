"""Condition functions of the toppling phase on theta points (MECHANICS.md §2.2, §2.4, §5.1-§5.4, §6).

The evaluation kernel of ``core.mechanics.toppling``: for theta points with their contact edges and slip
signs (one regime, or per point), the vertex functions V_j, the toppling function u_L, the
normal forces of the intended motion at the friction corners, the closed-form jam margin and
the contact/clearance conditions, all vectorised over theta. ``core.mechanics.toppling`` brackets their
sign changes, finds roots and margins; ``core.mechanics.admissibility`` draws the toppling graph from
them. See ``core.mechanics.toppling`` for the condition functions and docs/mechanics.md §F, §J, §E.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.mechanics.design import FrictionRange
from core.mechanics.geometry import PartGeometry, jam_margin
from core.mechanics.kinematics import Regime
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array

__all__ = [
    "ALL_PARTS",
    "NROWS",
    "R_G",
    "R_MJAM",
    "R_N",
    "ToppleInputs",
    "evaluate",
    "evaluate_conditions",
    "evaluate_grids",
    "evaluate_regime",
    "friction_corners",
    "regime_points",
]

ALL_PARTS = frozenset({"forces", "jam", "eps", "contact"})  # "corners": per-corner N on request


# --------------------------------------------------------------------------- evaluation


@dataclass(frozen=True, slots=True)
class ToppleInputs:
    """Everything the toppling conditions depend on (independent of the tips, §10)."""

    geom: PartGeometry
    z_a: float
    z_a2: float
    mu_g: FrictionRange
    mu_s: FrictionRange
    eps: float


def friction_corners(inp: ToppleInputs) -> tuple[Array, Array, Array, Array]:
    g, s = inp.mu_g, inp.mu_s
    rows = list(itertools.product((g.lo, g.hi), (g.lo, g.hi), (s.lo, s.hi), (1.0, -1.0)))
    c = np.array(rows)
    return c[:, 0], c[:, 1], c[:, 2], c[:, 3]


def evaluate_conditions(
    inp: ToppleInputs,
    theta: Array,
    i: Array,
    k: Array,
    s_a: Array,
    s_a2: Array,
    sh_a: Array,
    sh_a2: Array,
    z_a: Array | None = None,
    tol: Tolerances = DEFAULT_TOL,
    need: frozenset[str] | None = None,
) -> dict[str, Array]:
    """All condition functions and margins at points (theta, edges, signs), MECHANICS §5.

    Parameters
    ----------
    theta : (p,) rad. i, k : (p,) int contact edges of A, A' (>= 0).
    s_a, s_a2 : (p,) slip signs sigma_A, sigma_A'. sh_a, sh_a2 : (p,) signs of h_A, h_A'
        (the table slip sign sigma_P ranges over these, mode any).
    z_a : optional (p,) heights of A (toppling graph scans); default inp.z_a.
    need : parts to compute, a subset of ``ALL_PARTS`` = {"forces", "jam", "eps", "contact"}
        (kinematics always; "corners" adds the per-corner forces); default all.

    Returns
    -------
    dict of (p,) arrays: u_L, h_A, h_A', X_A, X_A', N_A, N_A', N_P (min over corners, W),
    m_jam, eps_dist (mm), contact (mm) and the condition functions g_<CODE>.
    """
    th = np.asarray(theta, dtype=np.float64)
    rows, valid = _point_rows(inp, th, i, k, s_a, s_a2, sh_a, sh_a2)
    za = inp.z_a if z_a is None else np.asarray(z_a, dtype=np.float64)
    return _conditions(inp, th, rows, valid, za, tol, ALL_PARTS if need is None else need)


def _point_rows(
    inp: ToppleInputs,
    th: Array,
    i: Array,
    k: Array,
    s_a: Array,
    s_a2: Array,
    sh_a: Array,
    sh_a2: Array,
) -> tuple[tuple[Array, Array, Array], NDArray[np.bool_]]:
    """(psi, d, sigma) rows, each (2, p), and the (4, p) corner applicability of per-point
    edges and signs (the arguments of ``evaluate_conditions``)."""
    geom = inp.geom
    ii, kk = np.asarray(i, dtype=np.intp), np.asarray(k, dtype=np.intp)
    rows = (
        np.array([geom.psi[ii], geom.psi[kk]]),
        np.array([geom.d[ii], geom.d[kk]]),
        np.array([np.asarray(s_a, dtype=np.float64), np.asarray(s_a2, dtype=np.float64)]),
    )
    sh1, sh2 = np.asarray(sh_a, dtype=np.float64), np.asarray(sh_a2, dtype=np.float64)
    valid = (_SIGP4[:, None] == sh1[None, :]) | (_SIGP4[:, None] == sh2[None, :])  # (4, p)
    return rows, valid


def evaluate_regime(
    inp: ToppleInputs,
    reg: Regime,
    theta: Array,
    tol: Tolerances,
    need: frozenset[str],
    buf: Array | None = None,
) -> dict[str, Array]:
    """``evaluate_conditions`` on points of one live regime (edges and signs are scalars there).

    Same values as ``evaluate_conditions(inp, *regime_points(reg, theta), ...)``: the per-point
    rows become (2, 1) columns broadcast over theta, and the friction corners whose sigma_P is
    not in {sign h_A, sign h_A'} are left out instead of being masked by +inf. ``buf`` : optional
    (``NROWS``, p) array that receives the stacked rows (``_conditions``).
    """
    geom = inp.geom
    psi, d = geom.psi, geom.d
    rr = np.array((psi[reg.i], psi[reg.k], d[reg.i], d[reg.k], reg.s_a, reg.s_a2)).reshape(3, 2, 1)
    rows = (rr[0], rr[1], rr[2])  # (2, 1) each
    sel = _SEL.get((reg.sh_a, reg.sh_a2))
    if sel is None:  # no applicable corner (not a live regime): every corner masked, as before
        valid = np.zeros((4, len(theta)), dtype=bool)
        return _conditions(inp, theta, rows, valid, inp.z_a, tol, need, None, buf)
    return _conditions(inp, theta, rows, None, inp.z_a, tol, need, sel, buf)


#: sigma_P of the (mu_s, sigma_P) corner pairs q = (lo, +1), (lo, -1), (hi, +1), (hi, -1)
_SIGP4 = np.array([1.0, -1.0, 1.0, -1.0])
_ALL4 = np.arange(4)
#: applicable q for (sign h_A, sign h_A') of a live regime (sigma_P in {sign h_A, sign h_A'})
_SEL = {
    (a, b): np.array([j for j in range(4) if _SIGP4[j] in (a, b)], dtype=np.intp)
    for a in (1.0, -1.0)
    for b in (1.0, -1.0)
}
_TRIG_PARTS = frozenset({"forces", "jam", "eps", "contact"})

#: Rows of the stacked (NROWS, p) result array of ``_conditions``: the condition functions g in
#: the order of ``core.mechanics.toppling.TOPPLING_CODES`` (CONTACT_LOST, EPS_MOVING, TOPPLE_KIN,
#: SEPARATION, LIFTOFF, JAM), so that ``buf[:6]`` is the (codes, theta) array of the fail tests;
#: then N_A, N_A', N_P (min over the applicable corners, W), the corner minima of
#: min(Delta_A Delta, Delta_A' Delta), Delta_P Delta, Delta Delta_ref and |Delta|, and m_jam.
#: Rows of parts that were not computed are left unset. The dict entries are views of these rows.
R_G = 0
R_N = 6
R_MJAM = 13
NROWS = 14


def _conditions(
    inp: ToppleInputs,
    th: Array,
    rows: tuple[Array, Array, Array],
    valid: NDArray[np.bool_] | None,
    za: float | Array,
    tol: Tolerances,
    want: frozenset[str],
    sel: NDArray[np.intp] | None = None,
    buf: Array | None = None,
) -> dict[str, Array]:
    """Kernel of ``evaluate_conditions`` (MECHANICS §5, docs/mechanics.md §F, §J).

    rows = (psi, d, sigma) of the two contacts, each (2, p) (row 0: A on edge i, row 1: A' on
    edge k) or (2, 1) (one regime, broadcast over theta). Friction corners are indexed
    (ia, ib, q): mu_A, mu_A' in (lo, hi) and q over (mu_s, sigma_P) = (lo, +1), (lo, -1),
    (hi, +1), (hi, -1), i.e. corner 8 ia + 4 ib + q of ``friction_corners``. valid : (4, p)
    applicability of q per point, or None with ``sel`` = the applicable q. Corners that repeat
    another (mu range lo = hi) are evaluated once. Every value is produced by the same IEEE
    operations as the per-corner formulas of §F, so mins, signs and margins equal those of
    the 16-column evaluation. buf : (NROWS, p) float64 receiving the stacked rows (see
    ``NROWS``; allocated here when None); the returned arrays are views of its rows.
    """
    geom = inp.geom
    psi2, d2, sig2 = rows
    p = th.shape[0]
    if buf is None:
        buf = np.empty((NROWS, p))
    if isinstance(za, float):
        z2 = np.array([[za], [inp.z_a2]])
    else:
        z2 = np.array([za, np.full(p, inp.z_a2)])
    full = not want.isdisjoint(_TRIG_PARTS)
    if full:  # one sin/cos call for phi_i, phi_k and theta
        ang = np.empty((3, p))
        np.add(psi2, th, out=ang[:2])
        ang[2] = th
        sn, cs = np.sin(ang), np.cos(ang)
        s, c, sth, cth = sn[:2], cs[:2], sn[2], cs[2]
    else:
        phi = psi2 + th  # (2, p): phi_i, phi_k
        s, c = np.sin(phi), np.cos(phi)
    xx = (d2 + z2 * c) / s  # X_A, X_A' (§3)
    hh = (z2 + d2 * c) / (s * s)  # h_A, h_A'
    u_l = np.subtract(hh[0], hh[1], out=buf[R_G + 2])
    out: dict[str, Array] = {
        "u_L": u_l,
        "h_A": hh[0],
        "h_A'": hh[1],
        "X_A": xx[0],
        "X_A'": xx[1],
        "g_TOPPLE_KIN": u_l,
    }
    if not full:
        return out
    if "forces" in want or "jam" in want:
        g, ms = inp.mu_g, inp.mu_s
        # bo[0] = (-sin phi, cos phi, sin phi h), bo[1] = (cos phi, sin phi, d) of A, A' (2, p):
        # the force columns are bo[0] - sigma mu bo[1] (§F), the wrenches bo[0] +- mu bo[1] (§J);
        # sin phi h = r x n (§K)
        bo = np.empty((2, 3, 2, p))
        np.negative(s, out=bo[0, 0])
        bo[0, 1] = c
        np.multiply(s, hh, out=bo[0, 2])
        bo[1, 0], bo[1, 1], bo[1, 2] = c, s, d2
        tiny = _forces(out, buf, geom, g, ms, bo, sig2, sth, cth, valid, sel, tol, want)
        if "jam" in want:
            # ---- wedge (§5.3) at (mu_g,max, mu_s,max); wrenches built coordinate-major: at A,
            # A' rows (f_x, f_z, moment/rho) = (bo[0] +- mu bo[1]) * (ng, ng, ng/rho), i.e.
            # (-sin phi +- mu cos phi, cos phi +- mu sin phi, sin phi h +- mu d) / sqrt(1 + mu^2)
            mu, mus = g.hi, ms.hi
            ng = 1.0 / math.sqrt(1.0 + mu * mu)
            nps = 1.0 / math.sqrt(1.0 + mus * mus)
            w = np.empty((3, 6, p))
            w4 = w.reshape(3, 3, 2, p)[:, :2]  # (coordinate, contact, +-mu, p) view of w[:, :4]
            mo = mu * bo[1]
            np.add(bo[0], mo, out=w4[:, :, 0])
            np.subtract(bo[0], mo, out=w4[:, :, 1])  # = bo[0] + (-mu) bo[1] exactly
            w4 *= np.array([ng, ng, ng / geom.rho])[:, None, None, None]
            w[:, 4:] = np.array([[mus * nps, -mus * nps], [nps, nps], [0.0, 0.0]])[:, :, None]
            m_jam = jam_margin(w.transpose(2, 1, 0))  # (p, 6, 3) view, no copy
            buf[R_MJAM] = m_jam
            out["m_jam"] = buf[R_MJAM]
            g_jam = np.subtract(m_jam, tol.jam_margin, out=buf[R_G + 5])
            np.copyto(g_jam, -1.0, where=tiny)
            out["g_JAM"] = g_jam
    v = geom.vertices
    if "eps" in want:
        # ---- moving clearance (§2.4): contact points in the body frame, R(-theta) (X, z)
        bx = cth * xx + sth * z2
        bz = cth * z2 - sth * xx  # = -sin theta X + cos theta z (b - a = (-a) + b exactly)
        dist = np.hypot(bx[:, None, :] - v[:, 0, None], bz[:, None, :] - v[:, 1, None])
        dmin = dist.reshape(-1, p).min(axis=0)  # over both contacts and all vertices
        out["eps_dist"] = dmin
        out["g_EPS_MOVING"] = np.subtract(dmin, inp.eps, out=buf[R_G + 1])
    if "contact" in want:
        vmax = (sth * v[:, 0, None] + cth * v[:, 1, None]).max(axis=0)  # max_j V_j (§2)
        # min(V - z_A, V - z_A', z_A, z_A'): fl(V - z) is monotone in z, so min(fl(V - z_A),
        # fl(V - z_A')) = fl(V - max(z_A, z_A')) exactly
        za_, za2 = z2[0], inp.z_a2
        contact = np.minimum(vmax - np.maximum(za_, za2), np.minimum(za_, za2), out=buf[R_G])
        out["contact"] = contact
        out["g_CONTACT_LOST"] = contact
    return out


def _forces(
    out: dict[str, Array],
    buf: Array,
    geom: PartGeometry,
    g: FrictionRange,
    ms: FrictionRange,
    bo: Array,
    sig2: Array,
    sth: Array,
    cth: Array,
    valid: NDArray[np.bool_] | None,
    sel: NDArray[np.intp] | None,
    tol: Tolerances,
    want: frozenset[str],
) -> NDArray[np.bool_]:
    """Intended-motion forces (§5.2, §6) into ``out`` and ``buf``; returns det_tiny (p,) bool.

    Cramer on the columns a1 = column A, a2 = column A' (docs/mechanics.md §F) for the corners
    (ia, ib, q) of ``_conditions``; bo : (2, 3, 2, p) rows (-sin phi, cos phi, sin phi h) and
    (cos phi, sin phi, d) of A, A'; the columns are (a_x, a_z, tau) = bo[0] - sigma mu bo[1].
    """
    p = bo.shape[3]
    corners = "corners" in want
    fsign = corners or "fsign" in want  # all 16 corners' numerators and denominator
    mg = np.array([g.lo, g.hi] if fsign or g.lo != g.hi else [g.lo])
    q: list[int] = list(range(4)) if (fsign or sel is None) else sel.tolist()
    if not fsign and ms.lo == ms.hi:
        q = [j for j in q if j < 2]  # (mu_s hi, sigma_P) repeats (mu_s lo, sigma_P)
    p_all = (-ms.lo, ms.lo, -ms.hi, ms.hi)  # p = -sigma_P mu_s per q
    pq = np.array([p_all[j] for j in q])[:, None]  # (nq, 1)
    xc = geom.com[0] * cth - geom.com[1] * sth  # X_c (p,)
    sm = sig2[:, None, :] * mg[None, :, None]  # (2, nm, 1|p): sigma mu
    # (a_x, a_z, tau) of (2 contacts, nm, p): -sin - sigma mu cos, cos - sigma mu sin,
    # sin phi h - sigma mu d
    col = bo[0][:, :, None, :] - sm * bo[1][:, :, None, :]
    a1x, a2x, a1z, a2z, t1, t2 = col[0, 0], col[0, 1], col[1, 0], col[1, 1], col[2, 0], col[2, 1]
    na1x = -a1x
    dxz = na1x[:, None] * t2[None] + a2x[None] * t1[:, None]  # (ia, ib, p)
    dzz = a1z[:, None] * t2[None] - a2z[None] * t1[:, None]
    det = dxz[:, :, None] + pq * dzz[:, :, None]  # (ia, ib, q, p)
    e1 = a1z * xc - t1  # (nm, p)
    e2 = a2z * xc - t2
    d_a = (a2x * xc)[None, :, None] + pq * (t2 - a2z * xc)[None, :, None]  # (1, ib, q, p)
    d_a2 = (na1x * xc)[:, None, None] + pq * e1[:, None, None]  # (ia, 1, q, p)
    d_p = (a1x[:, None] * e2[None] - a2x[None] * e1[:, None])[:, :, None]  # (ia, ib, 1, p)
    # Delta_ref = Delta of corner 0 = (mu_g lo, mu_g lo, mu_s lo, sigma_P +1), applicable or not
    det_ref = det[0, 0, 0] if q[0] == 0 else dxz[0, 0] + p_all[0] * dzz[0, 0]
    one = det.size == p  # a single corner: b is the result rows of buf itself (no min step)
    shape = (7, *det.shape)
    b = buf[R_N : R_N + 7].reshape(shape, copy=False) if one else np.empty(shape)
    adet = np.abs(det, out=b[6])
    safe = np.where(adet > 0.0, det, 1.0)
    np.divide(d_a, safe, out=b[0])
    np.divide(d_a2, safe, out=b[1])
    np.divide(d_p, safe, out=b[2])
    np.minimum(d_a * det, np.multiply(d_a2, det, out=b[3]), out=b[3])
    np.multiply(d_p, det, out=b[4])
    np.multiply(det, det_ref, out=b[5])
    if corners:
        assert (
            valid is not None
        )  # per-point masks only (the 16 corners in ``friction_corners`` order)
        out["corner_N"] = b[:3].reshape(3, 16, p).transpose(2, 1, 0).copy()  # (p, 16, 3)
        out["corner_valid"] = (
            np.broadcast_to(valid, (2, 2, 4, p)).reshape(16, p).T.astype(np.float64)
        )
    if fsign:
        assert valid is not None  # per-point evaluation only (the 16 corners, masks per point)
        # numerators Delta_A, Delta_A', Delta_P and the denominator Delta per corner (p, 16, 4):
        # their roots bound the sign intervals of the forces (§5.6; a pole is a root of Delta)
        # of the applicable corners (others are held at 1: no root) and Delta_ref of corner 0
        dd = np.stack([np.broadcast_to(x, det.shape) for x in (d_a, d_a2, d_p, det)])
        dd[:, ~np.broadcast_to(valid[np.array(q)], det.shape)] = 1.0
        dd[3, 0, 0, 0] = det_ref
        out["corner_D"] = dd.reshape(4, 16, p).transpose(2, 1, 0)
    if valid is not None:
        np.copyto(b, np.inf, where=~valid[np.array(q)])
    m = buf[R_N : R_N + 7]  # min over the applicable corners (np.minimum is the reduction's step)
    if not one:
        bb = b.reshape(7, -1, p)
        if bb.shape[1] == 2:
            np.minimum(bb[:, 0], bb[:, 1], out=m)
        else:
            np.min(bb, axis=1, out=m)
    tiny: NDArray[np.bool_] = m[6] / geom.rho <= tol.det_rel
    out["N_A"], out["N_A'"], out["N_P"] = m[0], m[1], m[2]
    out["g_SEPARATION"] = np.minimum(m[3], m[5], out=buf[R_G + 3])
    out["g_LIFTOFF"] = np.minimum(m[4], m[5], out=buf[R_G + 4])
    out["det_tiny"] = tiny.astype(np.float64)
    return tiny


def regime_points(reg: Regime, theta: Array) -> tuple[Array, ...]:
    """(theta, i, k, s_a, s_a2, sh_a, sh_a2) point arrays of ``evaluate_conditions`` on a regime."""
    n = len(theta)
    return (
        theta,
        np.full(n, reg.i, dtype=np.intp),
        np.full(n, reg.k, dtype=np.intp),
        np.full(n, reg.s_a),
        np.full(n, reg.s_a2),
        np.full(n, reg.sh_a),
        np.full(n, reg.sh_a2),
    )


def evaluate(
    inp: ToppleInputs, arr: tuple[Array, ...], tol: Tolerances, need: frozenset[str] | None = None
) -> dict[str, Array]:
    th, i, k, s_a, s_a2, sh_a, sh_a2 = arr
    return evaluate_conditions(inp, th, i, k, s_a, s_a2, sh_a, sh_a2, tol=tol, need=need)


def evaluate_grids(
    inp: ToppleInputs,
    regs: list[Regime],
    grids: list[Array],
    tol: Tolerances,
    need: frozenset[str],
    buf: Array | None = None,
) -> dict[str, Array]:
    """Conditions at the points ``grids[j]`` of regime ``regs[j]``, concatenated in that order:
    one regime-wise evaluation when all points lie in one regime, else one vectorised call on
    per-point edges and signs (both give the same values). buf : optional (NROWS, P) array that
    receives the stacked rows of ``_conditions``."""
    if all(r is regs[0] for r in regs):
        th = grids[0] if len(grids) == 1 else np.concatenate(grids)
        return evaluate_regime(inp, regs[0], th, tol, need, buf)
    parts = [regime_points(r, gr) for r, gr in zip(regs, grids, strict=True)]
    th, i, k, s_a, s_a2, sh_a, sh_a2 = (np.concatenate([pa[j] for pa in parts]) for j in range(7))
    rows, valid = _point_rows(inp, th, i, k, s_a, s_a2, sh_a, sh_a2)
    return _conditions(inp, th, rows, valid, inp.z_a, tol, need, None, buf)
