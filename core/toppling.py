"""The toppling phase: conditions of MECHANICS.md §2.2, §2.4, §5.1-§5.4, §5.6 and §6.

Everything is vectorised over theta. Per regime (core.kinematics) a fixed grid of
``tol.grid_per_regime`` intervals is evaluated; every sign change of a condition function is
bracketed, the brackets are narrowed together by vectorised sub-grids and each root is finished
with Brent (scipy.optimize.brentq) inside its regime. Both one-sided limits at regime boundaries
(switches) are evaluated because the grid of each regime includes its ends with the regime's own
edges and signs.

Condition functions g (fail where g <= 0, or g < 0 for the clearance-type conditions):

* CONTACT_LOST: min(max_j V_j - z_A, max_j V_j - z_A', z_A, z_A')             (fail g < 0)
* EPS_MOVING: min distance of the contact points from the part vertices - eps  (fail g < 0)
* TOPPLE_KIN: u_L = h_A - h_A'
* SEPARATION: min over the friction corners of (Delta_A Delta, Delta_A' Delta, Delta Delta_ref)
* LIFTOFF: min over the corners of (Delta_P Delta, Delta Delta_ref)
* JAM: m_jam - tol.jam_margin, m_jam in closed form (docs/mechanics.md §J)

Friction (§6): 8 corners (mu_A, mu_A', mu_s) x the table slip signs sigma_P in
{sign h_A, sign h_A'} (mode any), jam at (mu_g,max, mu_s,max).
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from core.design import FrictionRange
from core.errors import GeometryError
from core.geometry import PartGeometry, _linspace, jam_margin
from core.kinematics import (
    ContactKinematics,
    Regime,
    edge_abscissa,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array

__all__ = [
    "ALL_PARTS",
    "TOPPLING_CODES",
    "ToppleInputs",
    "ToppleResult",
    "evaluate_conditions",
    "jam_margin",
    "regime_points",
    "toppling_check",
]

#: Codes of the toppling phase in the order of MECHANICS §5.6 (ties of fail_theta go first).
TOPPLING_CODES = ("CONTACT_LOST", "EPS_MOVING", "TOPPLE_KIN", "SEPARATION", "LIFTOFF", "JAM")
_STRICT = {"CONTACT_LOST": True, "EPS_MOVING": True}
_STRICT_ROWS = np.array([[_STRICT.get(c, False)] for c in TOPPLING_CODES])  # (6, 1)
ALL_PARTS = frozenset({"forces", "jam", "eps", "contact"})  # "corners": per-corner N on request
#: parts of evaluate_conditions each condition function / margin needs
_NEEDS = {
    "g_CONTACT_LOST": frozenset({"contact"}),
    "g_EPS_MOVING": frozenset({"eps"}),
    "g_TOPPLE_KIN": frozenset(),
    "g_SEPARATION": frozenset({"forces"}),
    "g_LIFTOFF": frozenset({"forces"}),
    "g_JAM": frozenset({"forces", "jam"}),
    "u_L": frozenset(),
    "N_A": frozenset({"forces"}),
    "N_A'": frozenset({"forces"}),
    "N_P": frozenset({"forces"}),
    "m_jam": frozenset({"forces", "jam"}),
    "contact": frozenset({"contact"}),
}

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


def _corners(inp: ToppleInputs) -> tuple[Array, Array, Array, Array]:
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
    geom = inp.geom
    ii, kk = np.asarray(i, dtype=np.intp), np.asarray(k, dtype=np.intp)
    rows = (
        np.array([geom.psi[ii], geom.psi[kk]]),
        np.array([geom.d[ii], geom.d[kk]]),
        np.array([np.asarray(s_a, dtype=np.float64), np.asarray(s_a2, dtype=np.float64)]),
    )
    sh1, sh2 = np.asarray(sh_a, dtype=np.float64), np.asarray(sh_a2, dtype=np.float64)
    valid = (_SIGP4[:, None] == sh1[None, :]) | (_SIGP4[:, None] == sh2[None, :])  # (4, p)
    za = inp.z_a if z_a is None else np.asarray(z_a, dtype=np.float64)
    return _conditions(inp, th, rows, valid, za, tol, ALL_PARTS if need is None else need)


def _eval_regime(
    inp: ToppleInputs, reg: Regime, theta: Array, tol: Tolerances, need: frozenset[str]
) -> dict[str, Array]:
    """``evaluate_conditions`` on points of one live regime (edges and signs are scalars there).

    Same values as ``evaluate_conditions(inp, *regime_points(reg, theta), ...)``: the per-point
    rows become (2, 1) columns broadcast over theta, and the friction corners whose sigma_P is
    not in {sign h_A, sign h_A'} are left out instead of being masked by +inf.
    """
    geom = inp.geom
    psi, d = geom.psi, geom.d
    rr = np.array([[[psi[reg.i]], [psi[reg.k]]], [[d[reg.i]], [d[reg.k]]], [[reg.s_a], [reg.s_a2]]])
    rows = (rr[0], rr[1], rr[2])  # (2, 1) each
    sel = _SEL.get((reg.sh_a, reg.sh_a2))
    if sel is None:  # no applicable corner (not a live regime): every corner masked, as before
        valid = np.zeros((4, len(theta)), dtype=bool)
        return _conditions(inp, theta, rows, valid, inp.z_a, tol, need)
    return _conditions(inp, theta, rows, None, inp.z_a, tol, need, sel)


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


def _conditions(
    inp: ToppleInputs,
    th: Array,
    rows: tuple[Array, Array, Array],
    valid: NDArray[np.bool_] | None,
    za: float | Array,
    tol: Tolerances,
    want: frozenset[str],
    sel: NDArray[np.intp] | None = None,
) -> dict[str, Array]:
    """Kernel of ``evaluate_conditions`` (MECHANICS §5, docs/mechanics.md §F, §J).

    rows = (psi, d, sigma) of the two contacts, each (2, p) (row 0: A on edge i, row 1: A' on
    edge k) or (2, 1) (one regime, broadcast over theta). Friction corners are indexed
    (ia, ib, q): mu_A, mu_A' in (lo, hi) and q over (mu_s, sigma_P) = (lo, +1), (lo, -1),
    (hi, +1), (hi, -1), i.e. corner 8 ia + 4 ib + q of ``_corners``. valid : (4, p)
    applicability of q per point, or None with ``sel`` = the applicable q. Corners that repeat
    another (mu range lo = hi) are evaluated once. Every value is produced by the same IEEE
    operations as the per-corner formulas of §F, so mins, signs and margins equal those of
    the 16-column evaluation.
    """
    geom = inp.geom
    psi2, d2, sig2 = rows
    p = th.shape[0]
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
    u_l = hh[0] - hh[1]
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
    sh_ = s * hh  # sin phi * h = r x n (§K)
    if "forces" in want or "jam" in want:
        g, ms = inp.mu_g, inp.mu_s
        tiny = _forces(out, geom, g, ms, s, c, sh_, d2, sig2, sth, cth, valid, sel, tol, want)
        if "jam" in want:
            # ---- wedge (§5.3) at (mu_g,max, mu_s,max); wrenches built coordinate-major
            mu, mus = g.hi, ms.hi
            ng = 1.0 / math.sqrt(1.0 + mu * mu)
            nps = 1.0 / math.sqrt(1.0 + mus * mus)
            # at A, A': rows f_x, f_z, moment/rho = (base +- mu other) * (ng, ng, ng/rho), i.e.
            # (-sin phi +- mu cos phi, cos phi +- mu sin phi, sin phi h +- mu d) / sqrt(1 + mu^2)
            base = np.empty((3, 2, p))
            np.negative(s, out=base[0])
            base[1], base[2] = c, sh_
            other = np.empty((3, 2, p))
            other[0], other[1], other[2] = c, s, d2
            w = np.empty((3, 6, p))
            w[:, :4] = (
                (base[:, :, None] + np.array([mu, -mu])[:, None] * other[:, :, None])
                * np.array([ng, ng, ng / geom.rho])[:, None, None, None]
            ).reshape(3, 4, p)
            w[:, 4:] = np.array([[mus * nps, -mus * nps], [nps, nps], [0.0, 0.0]])[:, :, None]
            m_jam = jam_margin(w.transpose(2, 1, 0))  # (p, 6, 3) view, no copy
            out["m_jam"] = m_jam
            out["g_JAM"] = np.where(tiny, -1.0, m_jam - tol.jam_margin)
    v = geom.vertices
    if "eps" in want:
        # ---- moving clearance (§2.4): contact points in the body frame, R(-theta) (X, z)
        bx = cth * xx + sth * z2
        bz = cth * z2 - sth * xx  # = -sin theta X + cos theta z (b - a = (-a) + b exactly)
        dist = np.hypot(bx[:, None, :] - v[:, 0, None], bz[:, None, :] - v[:, 1, None])
        dmin = dist.reshape(-1, p).min(axis=0)  # over both contacts and all vertices
        out["eps_dist"] = dmin
        out["g_EPS_MOVING"] = dmin - inp.eps
    if "contact" in want:
        vmax = (sth * v[:, 0, None] + cth * v[:, 1, None]).max(axis=0)  # max_j V_j (§2)
        # min(V - z_A, V - z_A', z_A, z_A'): fl(V - z) is monotone in z, so min(fl(V - z_A),
        # fl(V - z_A')) = fl(V - max(z_A, z_A')) exactly
        za_, za2 = z2[0], inp.z_a2
        contact = np.minimum(vmax - np.maximum(za_, za2), np.minimum(za_, za2))
        out["contact"] = contact
        out["g_CONTACT_LOST"] = contact
    return out


def _forces(
    out: dict[str, Array],
    geom: PartGeometry,
    g: FrictionRange,
    ms: FrictionRange,
    s: Array,
    c: Array,
    sh_: Array,
    d2: Array,
    sig2: Array,
    sth: Array,
    cth: Array,
    valid: NDArray[np.bool_] | None,
    sel: NDArray[np.intp] | None,
    tol: Tolerances,
    want: frozenset[str],
) -> NDArray[np.bool_]:
    """Intended-motion forces (§5.2, §6) into ``out``; returns det_tiny (p,) bool.

    Cramer on the columns a1 = column A, a2 = column A' (docs/mechanics.md §F) for the corners
    (ia, ib, q) of ``_conditions``; s, c, sh_ : (2, p) sin phi, cos phi, sin phi h of A, A'.
    """
    p = s.shape[1]
    corners = "corners" in want
    mg = np.array([g.lo, g.hi] if corners or g.lo != g.hi else [g.lo])
    q: list[int] = list(range(4)) if (corners or sel is None) else sel.tolist()
    if not corners and ms.lo == ms.hi:
        q = [j for j in q if j < 2]  # (mu_s hi, sigma_P) repeats (mu_s lo, sigma_P)
    p_all = (-ms.lo, ms.lo, -ms.hi, ms.hi)  # p = -sigma_P mu_s per q
    pq = np.array([p_all[j] for j in q])[:, None]  # (nq, 1)
    xc = geom.com[0] * cth - geom.com[1] * sth  # X_c (p,)
    sm = sig2[:, None, :] * mg[None, :, None]  # (2, nm, 1|p): sigma mu
    ax = -s[:, None, :] - sm * c[:, None, :]  # (2 contacts, nm, p): a_x = -sin - sigma mu cos
    az = c[:, None, :] - sm * s[:, None, :]  # a_z
    tq = sh_[:, None, :] - sm * d2[:, None, :]  # tau = sin phi h - sigma mu d
    a1x, a2x, a1z, a2z, t1, t2 = ax[0], ax[1], az[0], az[1], tq[0], tq[1]  # (nm, p)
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
    b = np.empty((7, *det.shape))
    adet = np.abs(det, out=b[6])
    safe = np.where(adet > 0.0, det, 1.0)
    np.divide(d_a, safe, out=b[0])
    np.divide(d_a2, safe, out=b[1])
    np.divide(d_p, safe, out=b[2])
    np.minimum(d_a * det, np.multiply(d_a2, det, out=b[3]), out=b[3])
    np.multiply(d_p, det, out=b[4])
    np.multiply(det, det_ref, out=b[5])
    if corners:
        assert valid is not None  # per-point masks only (the 16 corners in ``_corners`` order)
        out["corner_N"] = b[:3].reshape(3, 16, p).transpose(2, 1, 0).copy()  # (p, 16, 3)
        out["corner_valid"] = (
            np.broadcast_to(valid, (2, 2, 4, p)).reshape(16, p).T.astype(np.float64)
        )
    if valid is not None:
        np.copyto(b, np.inf, where=~valid[np.array(q)])
    m = b.reshape(7, -1, p).min(axis=1)  # min over the applicable corners
    tiny: NDArray[np.bool_] = m[6] / geom.rho <= tol.det_rel
    out["N_A"], out["N_A'"], out["N_P"] = m[0], m[1], m[2]
    out["g_SEPARATION"] = np.minimum(m[3], m[5])
    out["g_LIFTOFF"] = np.minimum(m[4], m[5])
    out["det_tiny"] = tiny.astype(np.float64)
    return tiny


# --------------------------------------------------------------------------- the check


@dataclass(frozen=True, slots=True, eq=False)
class ToppleResult:
    """Toppling-phase verdict (MECHANICS §5.6, §11 ``toppling`` node). Angles in degrees."""

    ok: bool
    fail_theta_deg: float | None
    fail_code: str | None
    intervals: dict[str, list[tuple[float, float]]]
    margins: dict[str, float]
    switches: list[dict[str, Any]]
    contact_edges: list[dict[str, Any]]
    regimes: int
    critical_friction: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def codes(self) -> tuple[str, ...]:
        """Failing codes, sorted."""
        return tuple(sorted(c for c, iv in self.intervals.items() if iv))

    def to_dict(self) -> dict[str, Any]:
        """``{"ok", "fail_theta_deg", "fail_code", "intervals", "margins", "switches", "contact_edges"}``."""
        return {
            "ok": self.ok,
            "fail_theta_deg": self.fail_theta_deg,
            "fail_code": self.fail_code,
            "intervals": {c: [list(iv) for iv in ivs] for c, ivs in self.intervals.items() if ivs},
            "margins": dict(self.margins),
            "switches": list(self.switches),
            "contact_edges": list(self.contact_edges),
            "critical_friction": dict(self.critical_friction),
        }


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


def _eval(
    inp: ToppleInputs, arr: tuple[Array, ...], tol: Tolerances, need: frozenset[str] | None = None
) -> dict[str, Array]:
    th, i, k, s_a, s_a2, sh_a, sh_a2 = arr
    return evaluate_conditions(inp, th, i, k, s_a, s_a2, sh_a, sh_a2, tol=tol, need=need)


def _eval_grids(
    inp: ToppleInputs,
    regs: list[Regime],
    grids: list[Array],
    tol: Tolerances,
    need: frozenset[str],
) -> dict[str, Array]:
    """Conditions at the points ``grids[j]`` of regime ``regs[j]``, concatenated in that order:
    one regime-wise evaluation when all points lie in one regime, else one vectorised call on
    per-point edges and signs (both give the same values)."""
    if all(r is regs[0] for r in regs):
        th = grids[0] if len(grids) == 1 else np.concatenate(grids)
        return _eval_regime(inp, regs[0], th, tol, need)
    parts = [regime_points(r, gr) for r, gr in zip(regs, grids, strict=True)]
    return _eval(inp, tuple(np.concatenate([pa[j] for pa in parts]) for j in range(7)), tol, need)


_MARGIN_KEYS = {
    "u_L": "u_L",
    "N_A": "N_A",
    "N_A'": "N_A'",
    "N_P": "N_P",
    "wedge": "m_jam",
    "eps": "g_EPS_MOVING",  # eps_dist - eps
    "contact": "contact",
}


def toppling_check(
    kin: ContactKinematics, inp: ToppleInputs, tol: Tolerances = DEFAULT_TOL
) -> ToppleResult:
    """Conditions of MECHANICS §2.2, §2.4, §5.1-§5.4 on [0, theta_f] (§5.6 evaluation)."""
    g = max(int(tol.grid_per_regime), 2)
    xtol = math.radians(tol.root_xtol_deg)
    regs = kin.regimes
    live = [r for r in regs if not r.lost]
    grids = [_linspace(r.lo, r.hi, g + 1) for r in live]
    ev = _eval_grids(inp, live, grids, tol, ALL_PARTS) if live else {}
    intervals: dict[str, list[tuple[float, float]]] = {c: [] for c in TOPPLING_CODES}
    geom = inp.geom

    def scalar(reg: Regime, key: str) -> Any:
        def f(t: float) -> float:
            out = _eval_regime(inp, reg, np.array([t]), tol, _NEEDS[key])
            return float(out[key][0])

        return f

    # lost regimes: the contact does not exist there (CONTACT_LOST); vmax < z on the open regime
    for r in regs:
        if r.lost:
            intervals["CONTACT_LOST"].append((r.lo, r.hi))
    # pass 1: failing runs per code; their open ends become brackets [ok point, fail point]
    runs: list[tuple[str, list[Any]]] = []  # (code, [start, end]) with ints = bracket ids
    brackets: list[tuple[str, Regime, float, float]] = []
    failing: list[tuple[str, NDArray[np.bool_]]] = []
    if live:  # one (6, P) test for all codes; runs are traced only for codes that fail
        gmat = np.array([ev["g_" + code] for code in TOPPLING_CODES])
        fmat: NDArray[np.bool_] = np.where(_STRICT_ROWS, gmat < 0, gmat <= 0)
        anyf: list[bool] = np.logical_or.reduce(fmat, axis=1).tolist()
        failing = [(c, fmat[j]) for j, c in enumerate(TOPPLING_CODES) if anyf[j]]
    off = 0
    for r, gr in zip(live, grids, strict=True):
        sl = slice(off, off + len(gr))
        off += len(gr)
        for code, frow in failing:
            fail = frow[sl]
            if not fail.any():
                continue
            j = 0
            while j < len(gr):
                if not fail[j]:
                    j += 1
                    continue
                e = j
                while e + 1 < len(gr) and fail[e + 1]:
                    e += 1
                ends: list[Any] = []
                if j == 0:
                    ends.append(float(gr[0]))
                else:
                    brackets.append((code, r, float(gr[j - 1]), float(gr[j])))
                    ends.append(len(brackets) - 1)
                if e == len(gr) - 1:
                    ends.append(float(gr[-1]))
                else:
                    brackets.append((code, r, float(gr[e + 1]), float(gr[e])))
                    ends.append(len(brackets) - 1)
                runs.append((code, ends))
                j = e + 1
    # pass 2: vectorised narrowing of all brackets at once, then Brent on each (§5.6)
    roots = _refine(inp, brackets, tol, scalar)
    for code, (a, b) in runs:
        start = roots[a] if isinstance(a, int) else a
        stop = roots[b] if isinstance(b, int) else b
        intervals[code].append((start, stop))
    merged = {c: _merge(iv, xtol) if iv else iv for c, iv in intervals.items()}
    deg = {c: [(math.degrees(a), math.degrees(b)) for a, b in iv] for c, iv in merged.items()}
    first = [(iv[0][0], TOPPLING_CODES.index(c), c) for c, iv in deg.items() if iv]
    fail_theta, fail_code = (None, None)
    if first:
        ft, _, fc = min(first)
        fail_theta, fail_code = ft, fc
    margins = _margins(inp, live, grids, ev, tol) if live else {}
    if tol.strict and live:
        _strict_checks(inp, live[0], grids[0], tol)
    switches = [
        {
            "contact": s.contact,
            "vertex": f"v{s.vertex + 1}" if s.vertex >= 0 else None,
            "theta_deg": math.degrees(s.theta),
            "from_edge": f"e{s.from_edge + 1}",
            "to_edge": f"e{s.to_edge + 1}",
        }
        for s in kin.switches
    ]
    edges: list[dict[str, Any]] = []
    for name, attr in (("toppling", "i"), ("pushing", "k")):
        for r in regs:
            e = getattr(r, attr)
            lab = f"e{e + 1}" if e >= 0 else None
            if edges and edges[-1]["contact"] == name and edges[-1]["edge"] == lab:
                edges[-1]["to_deg"] = math.degrees(r.hi)
            else:
                edges.append(
                    {
                        "contact": name,
                        "edge": lab,
                        "from_deg": math.degrees(r.lo),
                        "to_deg": math.degrees(r.hi),
                    }
                )
    _ = geom
    return ToppleResult(
        ok=fail_code is None,
        fail_theta_deg=fail_theta,
        fail_code=fail_code,
        intervals=deg,
        margins=margins,
        switches=switches,
        contact_edges=edges,
        regimes=len(regs),
        critical_friction=_critical(inp, kin, merged, tol),
    )


def _strict_checks(inp: ToppleInputs, reg: Regime, grid: Array, tol: Tolerances) -> None:
    """Expensive self-checks (tol.strict, STYLE.md §20): closed forms vs direct solves.

    At three theta of the first live regime: Cramer's rule vs numpy.linalg.solve for one friction
    corner, and the closed-form m_jam vs the HiGHS LP of MECHANICS §5.3.
    """
    from scipy.optimize import linprog

    geom = inp.geom
    th = grid[[0, len(grid) // 2, -1]]
    ev = _eval(inp, regime_points(reg, th), tol)
    mu, mus = inp.mu_g.hi, inp.mu_s.hi
    for j, t in enumerate(th):
        cols, wr = [], []
        for e, z, sgn in ((reg.i, inp.z_a, reg.s_a), (reg.k, inp.z_a2, reg.s_a2)):
            phi = float(geom.psi[e]) + float(t)
            u, n = (
                np.array([math.cos(phi), math.sin(phi)]),
                np.array([-math.sin(phi), math.cos(phi)]),
            )
            x = float(edge_abscissa(geom.d[e], np.array(phi), z))
            f = n - sgn * mu * u
            cols.append((f[0], f[1], x * f[1] - z * f[0]))
            for sg in (1.0, -1.0):
                g = (n + sg * mu * u) / math.hypot(1.0, mu)
                wr.append((g[0], g[1], (x * g[1] - z * g[0]) / geom.rho))
        for sg in (1.0, -1.0):
            wr.append((sg * mus / math.hypot(1.0, mus), 1.0 / math.hypot(1.0, mus), 0.0))
        sig_p = reg.sh_a
        m = np.array(
            [
                [cols[0][0], cols[1][0], -sig_p * mus],
                [cols[0][1], cols[1][1], 1.0],
                [cols[0][2], cols[1][2], 0.0],
            ]
        )
        xc = geom.com[0] * math.cos(t) - geom.com[1] * math.sin(t)
        n_dir = np.linalg.solve(m, [0.0, 1.0, xc])
        corner = _eval(
            ToppleInputs(
                geom, inp.z_a, inp.z_a2, FrictionRange(mu, mu), FrictionRange(mus, mus), inp.eps
            ),
            regime_points(reg, np.array([t])),
            tol,
            frozenset({"forces"}),
        )
        got = np.array([corner["N_A"][0], corner["N_A'"][0], corner["N_P"][0]])
        if reg.sh_a == reg.sh_a2 and not np.allclose(got, n_dir, rtol=1e-7, atol=1e-9):
            raise GeometryError(
                f"self-check: Cramer forces {got} != direct solve {n_dir} at theta {t}"
            )
        w = np.array(wr).T
        c = np.r_[np.zeros(6), np.ones(3)]
        a_ub = np.block([[w, -np.eye(3)], [-w, -np.eye(3)]])
        a_eq = np.r_[np.ones(6), np.zeros(3)][None]
        res = linprog(
            c,
            A_ub=a_ub,
            b_ub=np.zeros(6),
            A_eq=a_eq,
            b_eq=[1.0],
            bounds=[(0, None)] * 9,
            method="highs",
        )
        if abs(float(res.fun) - float(ev["m_jam"][j])) > 1e-7:
            raise GeometryError(
                f"self-check: closed-form m_jam {ev['m_jam'][j]} != LP {res.fun} at theta {t}"
            )


def _critical(
    inp: ToppleInputs,
    kin: ContactKinematics,
    merged: dict[str, list[tuple[float, float]]],
    tol: Tolerances,
) -> dict[str, dict[str, Any]]:
    """For SEPARATION / LIFTOFF: the friction corner with the most negative force at the middle
    of the first failing interval (which end of the friction box to move, §6)."""
    out: dict[str, dict[str, Any]] = {}
    if not (merged.get("SEPARATION") or merged.get("LIFTOFF")):
        return out
    m_a, m_a2, m_s, sig_p = _corners(inp)
    for code, cols in (("SEPARATION", (0, 1)), ("LIFTOFF", (2,))):
        ivs = merged.get(code) or []
        if not ivs:
            continue
        a, b = ivs[0]
        t = 0.5 * (a + b)
        reg = next((r for r in kin.regimes if r.lo <= t <= r.hi and not r.lost), None)
        if reg is None:
            continue
        ev = _eval(inp, regime_points(reg, np.array([t])), tol, frozenset({"forces", "corners"}))
        n = ev["corner_N"][0][:, list(cols)]  # (16, c)
        n = np.where(ev["corner_valid"][0][:, None] > 0, n, np.inf)
        c, col = np.unravel_index(int(np.argmin(n)), n.shape)
        out[code] = {
            "theta_deg": math.degrees(t),
            "force": ["N_A", "N_A'", "N_P"][cols[col]],
            "N": float(n[c, col]),
            "mu_A": float(m_a[c]),
            "mu_A'": float(m_a2[c]),
            "mu_s": float(m_s[c]),
            "sigma_P": float(sig_p[c]),
        }
    return out


_NARROW = 16  # sub-cells per vectorised narrowing round
_ROUNDS = 8  # at most; stops once every bracket is below 8 xtol


def _refine(
    inp: ToppleInputs,
    brackets: list[tuple[str, Regime, float, float]],
    tol: Tolerances,
    scalar: Any,
) -> list[float]:
    """Roots of the condition functions in every bracket [ok end, fail end].

    Vectorised rounds (all brackets evaluated in one call) shrink each bracket 16x each to the
    sub-cell where the fail state changes, until every bracket is below 8 xtol (about 6 rounds
    from a 0.4 deg cell to 1e-7 deg); Brent (scipy brentq) then finishes each root in one or two
    scalar evaluations. Flat condition functions (m_jam - 1e-9 is constant where the part can
    jam) would otherwise make Brent fall back to bisection, one scalar call per halving.
    """
    xtol = math.radians(tol.root_xtol_deg)
    if not brackets:
        return []
    lo = np.array([b[2] for b in brackets])  # ok end
    hi = np.array([b[3] for b in brackets])  # fail end
    keys = ["g_" + b[0] for b in brackets]
    need = frozenset().union(*(_NEEDS[k] for k in keys))
    strict = np.array([bool(_STRICT.get(b[0])) for b in brackets])
    nb = len(brackets)
    for _ in range(_ROUNDS):
        if float(np.max(np.abs(hi - lo))) <= 8.0 * xtol:
            break
        frac = np.linspace(0.0, 1.0, _NARROW + 1)
        pts = lo[:, None] + frac[None, :] * (hi - lo)[:, None]  # (nb, 17), ok -> fail
        parts = [regime_points(b[1], pts[j]) for j, b in enumerate(brackets)]
        ev = _eval(inp, tuple(np.concatenate([pa[c] for pa in parts]) for c in range(7)), tol, need)
        g = np.stack([ev[keys[j]][j * (_NARROW + 1) : (j + 1) * (_NARROW + 1)] for j in range(nb)])
        fail = np.where(strict[:, None], g < 0, g <= 0)
        fail[:, 0], fail[:, -1] = False, True  # the bracket's known states
        first = np.argmax(fail, axis=1)  # first failing sub-point (>= 1)
        lo, hi = pts[np.arange(nb), first - 1], pts[np.arange(nb), first]
    out = []
    for j, (code, reg, _, _) in enumerate(brackets):
        a, b = (float(lo[j]), float(hi[j]))
        f = scalar(reg, "g_" + code)
        out.append(_root(f, min(a, b), max(a, b), xtol))
    return out


def _root(f: Any, a: float, b: float, xtol: float) -> float:
    """Brent on [a, b]; brentq evaluates both ends itself (zero ends are returned as roots).

    A bracket without a sign change of g (the fail state flipped at a pole or at the strict/
    non-strict boundary g = 0 of a flat g) returns its midpoint: it is already below 8 xtol.
    """
    try:
        return float(brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps))
    except ValueError:
        return 0.5 * (a + b)


def _merge(iv: list[tuple[float, float]], xtol: float) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(iv):
        if out and a <= out[-1][1] + 2 * xtol:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _margins(
    inp: ToppleInputs, live: list[Regime], grids: list[Array], ev: dict[str, Array], tol: Tolerances
) -> dict[str, float]:
    """Minimum over theta of each margin: grid argmin, refined on a 33-point local grid.

    All local grids are evaluated in one vectorised call.
    """
    offs = list(itertools.accumulate((len(g) for g in grids), initial=0))
    vals = np.array([ev[key] for key in _MARGIN_KEYS.values()])  # (7, P)
    amin = vals.argmin(axis=1).tolist()
    vmin = vals.min(axis=1).tolist()  # = vals[row, amin[row]]
    best: dict[str, float] = {}
    fine_regs: list[Regime] = []
    fine_th: list[Array] = []
    wanted: list[tuple[str, str, int]] = []
    start = 0
    for row, ((name, key), a) in enumerate(zip(_MARGIN_KEYS.items(), amin, strict=True)):
        best[name] = vmin[row]
        r = bisect.bisect_right(offs, a) - 1  # = np.searchsorted(offs, a, side="right") - 1
        loc = a - offs[r]
        gr = grids[r]
        if 0 < loc < len(gr) - 1:
            fine_regs.append(live[r])
            fine_th.append(_linspace(gr[loc - 1], gr[loc + 1], 33))
            wanted.append((name, key, start))
            start += 33
    if wanted:
        need = frozenset().union(*(_NEEDS[key] for _, key, _ in wanted))
        sub = _eval_grids(inp, fine_regs, fine_th, tol, need)
        for name, key, s0 in wanted:
            best[name] = min(best[name], float(sub[key][s0 : s0 + 33].min()))
    return best
