"""The toppling phase: conditions of MECHANICS.md §2.2, §2.4, §5.1-§5.4, §5.6 and §6.

Everything is vectorised over theta. Per regime (core.kinematics) a fixed grid of
``tol.grid_per_regime`` intervals is evaluated; every sign change of a condition function is
refined with Brent (scipy.optimize.brentq) inside its regime, and both one-sided limits at regime
boundaries (switches) are evaluated because the grid of each regime includes its ends with the
regime's own edges and signs.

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

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from core.design import FrictionRange
from core.geometry import PartGeometry
from core.kinematics import (
    ContactKinematics,
    Regime,
    edge_abscissa,
    normal_line_height,
    vertex_functions,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array

__all__ = [
    "TOPPLING_CODES",
    "ToppleInputs",
    "ToppleResult",
    "evaluate_conditions",
    "graph_bands",
    "jam_margin",
    "toppling_check",
]

#: Codes of the toppling phase in the order of MECHANICS §5.6 (ties of fail_theta go first).
TOPPLING_CODES = ("CONTACT_LOST", "EPS_MOVING", "TOPPLE_KIN", "SEPARATION", "LIFTOFF", "JAM")
_STRICT = {"CONTACT_LOST": True, "EPS_MOVING": True}
ALL_PARTS = frozenset({"forces", "jam", "eps", "contact"})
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

# --------------------------------------------------------------------------- closed-form m_jam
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
    w = np.asarray(w, dtype=np.float64)
    best = np.abs(w).sum(axis=2).min(axis=1)  # vertices
    # segments crossing x_j = 0
    wa, wb = w[:, _PAIRS[:, 0], :], w[:, _PAIRS[:, 1], :]  # (p, 15, 3)
    den = wa - wb
    ok = (wa * wb) <= 0.0
    den = np.where(ok & (den != 0.0), den, 1.0)
    sj = np.where(ok, wa / den, 0.0)  # (p, 15, 3): parameter of the crossing of plane j
    pts = wa[:, :, None, :] + sj[..., None] * (wb - wa)[:, :, None, :]  # (p, 15, 3 planes, 3)
    l1 = np.abs(pts).sum(axis=3)
    best = np.minimum(best, np.where(ok, l1, np.inf).min(axis=(1, 2)))
    # triangles meeting axis j (the other two coordinates vanish)
    ta, tb, tc = w[:, _TRIPLES[:, 0], :], w[:, _TRIPLES[:, 1], :], w[:, _TRIPLES[:, 2], :]
    e1, e2 = tb - ta, tc - ta  # (p, 20, 3)
    for j in range(3):
        q, r = _AX_OTHER[j]
        det = e1[..., q] * e2[..., r] - e1[..., r] * e2[..., q]
        nz = det != 0.0
        dd = np.where(nz, det, 1.0)
        beta = (-ta[..., q] * e2[..., r] + ta[..., r] * e2[..., q]) / dd
        gam = (-e1[..., q] * ta[..., r] + e1[..., r] * ta[..., q]) / dd
        inside = nz & (beta >= 0.0) & (gam >= 0.0) & (beta + gam <= 1.0)
        xj = np.abs(ta[..., j] + beta * e1[..., j] + gam * e2[..., j])
        best = np.minimum(best, np.where(inside, xj, np.inf).min(axis=1))
    # origin inside a tetrahedron (Caratheodory): m_jam = 0
    t1, t2, t3 = ta, tb, tc
    tri = (
        t1[..., 0] * (t2[..., 1] * t3[..., 2] - t2[..., 2] * t3[..., 1])
        - t1[..., 1] * (t2[..., 0] * t3[..., 2] - t2[..., 2] * t3[..., 0])
        + t1[..., 2] * (t2[..., 0] * t3[..., 1] - t2[..., 1] * t3[..., 0])
    )  # (p, 20)
    lam = tri[:, _TET_TRI] * _TET_SGN  # (p, 15, 4)
    inside0 = (np.all(lam >= 0.0, axis=2) | np.all(lam <= 0.0, axis=2)) & np.any(lam != 0.0, axis=2)
    return np.where(inside0.any(axis=1), 0.0, best)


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
        (kinematics always); default all.

    Returns
    -------
    dict of (p,) arrays: u_L, h_A, h_A', X_A, X_A', N_A, N_A', N_P (min over corners, W),
    m_jam, eps_dist (mm), contact (mm) and the condition functions g_<CODE>.
    """
    geom = inp.geom
    th = np.asarray(theta, dtype=np.float64)
    want = ALL_PARTS if need is None else need
    za = np.full(th.shape, inp.z_a) if z_a is None else np.asarray(z_a, dtype=np.float64)
    za2 = inp.z_a2
    phi_i = geom.psi[i] + th
    phi_k = geom.psi[k] + th
    di, dk = geom.d[i], geom.d[k]
    si, ci, sk, ck = np.sin(phi_i), np.cos(phi_i), np.sin(phi_k), np.cos(phi_k)
    xa = (di + za * ci) / si
    xa2 = (dk + za2 * ck) / sk
    ha = (za + di * ci) / (si * si)
    ha2 = (za2 + dk * ck) / (sk * sk)
    u_l = ha - ha2
    out: dict[str, Array] = {
        "u_L": u_l,
        "h_A": ha,
        "h_A'": ha2,
        "X_A": xa,
        "X_A'": xa2,
        "g_TOPPLE_KIN": u_l,
    }
    tiny: Array | None = None
    if "forces" in want or "jam" in want:
        # ---- intended-motion forces, 16 corners (§5.2, §6)
        xc = geom.com[0] * np.cos(th) - geom.com[1] * np.sin(th)
        m_a, m_a2, m_s, sig_p = _corners(inp)
        sa, sa2 = s_a[:, None], s_a2[:, None]
        a1x = -si[:, None] - sa * m_a * ci[:, None]
        a1z = ci[:, None] - sa * m_a * si[:, None]
        t1 = (si * ha)[:, None] - sa * m_a * di[:, None]
        a2x = -sk[:, None] - sa2 * m_a2 * ck[:, None]
        a2z = ck[:, None] - sa2 * m_a2 * sk[:, None]
        t2 = (sk * ha2)[:, None] - sa2 * m_a2 * dk[:, None]
        p = -sig_p * m_s  # (16,)
        x = xc[:, None]
        det = -a1x * t2 + a2x * t1 + p * (a1z * t2 - a2z * t1)
        d_a = a2x * x + p * (t2 - a2z * x)
        d_a2 = -a1x * x + p * (a1z * x - t1)
        d_p = a1x * (a2z * x - t2) - a2x * (a1z * x - t1)
        valid = (sig_p[None, :] == sh_a[:, None]) | (sig_p[None, :] == sh_a2[:, None])
        big = np.inf
        adet = np.abs(det)
        tiny = np.where(valid, adet, big).min(axis=1) / geom.rho <= tol.det_rel
        safe = np.where(adet > 0.0, det, 1.0)
        g_cons = np.where(valid, det * det[:, :1], big).min(axis=1)
        out["N_A"] = np.where(valid, d_a / safe, big).min(axis=1)
        out["N_A'"] = np.where(valid, d_a2 / safe, big).min(axis=1)
        out["N_P"] = np.where(valid, d_p / safe, big).min(axis=1)
        out["g_SEPARATION"] = np.minimum(
            np.where(valid, np.minimum(d_a * det, d_a2 * det), big).min(axis=1), g_cons
        )
        out["g_LIFTOFF"] = np.minimum(np.where(valid, d_p * det, big).min(axis=1), g_cons)
        out["det_tiny"] = tiny.astype(np.float64)
    if "jam" in want:
        # ---- wedge (§5.3) at (mu_g,max, mu_s,max)
        mu, mus = inp.mu_g.hi, inp.mu_s.hi
        ng = 1.0 / math.sqrt(1.0 + mu * mu)
        w = np.empty((len(th), 6, 3))
        for col, (sn, cs, h_, d_) in enumerate(((si, ci, ha, di), (sk, ck, ha2, dk))):
            for sgn_i, sgn in enumerate((1.0, -1.0)):
                r = 2 * col + sgn_i
                w[:, r, 0] = (-sn + sgn * mu * cs) * ng
                w[:, r, 1] = (cs + sgn * mu * sn) * ng
                w[:, r, 2] = (sn * h_ + sgn * mu * d_) * (ng / geom.rho)
        nps = 1.0 / math.sqrt(1.0 + mus * mus)
        w[:, 4, :] = (mus * nps, nps, 0.0)
        w[:, 5, :] = (-mus * nps, nps, 0.0)
        m_jam = jam_margin(w)
        out["m_jam"] = m_jam
        assert tiny is not None
        out["g_JAM"] = np.where(tiny, -1.0, m_jam - tol.jam_margin)
    if "eps" in want:
        # ---- moving clearance (§2.4): contact points in the body frame
        c, s = np.cos(th), np.sin(th)
        v = geom.vertices
        b1 = np.stack(
            [c * xa + s * za, -s * xa + c * za, c * xa2 + s * za2, -s * xa2 + c * za2], axis=1
        )
        dd = np.hypot(
            b1[:, [0, 2], None] - v[None, None, :, 0], b1[:, [1, 3], None] - v[None, None, :, 1]
        )
        dist = dd.min(axis=(1, 2))
        out["eps_dist"] = dist
        out["g_EPS_MOVING"] = dist - inp.eps
    if "contact" in want:
        vmax = vertex_functions(geom, th).max(axis=1)
        contact = np.minimum(np.minimum(vmax - za, vmax - za2), np.minimum(za, za2))
        out["contact"] = contact
        out["g_CONTACT_LOST"] = contact
    return out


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
        }


def _regime_arrays(reg: Regime, theta: Array) -> tuple[Array, ...]:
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
    grids = [np.linspace(r.lo, r.hi, g + 1) for r in live]
    ev: dict[str, Array] = {}
    if live:
        parts = [_regime_arrays(r, gr) for r, gr in zip(live, grids, strict=True)]
        cat = [np.concatenate([pa[j] for pa in parts]) for j in range(7)]
        ev = _eval(inp, tuple(cat), tol)
    intervals: dict[str, list[tuple[float, float]]] = {c: [] for c in TOPPLING_CODES}
    geom = inp.geom

    def scalar(reg: Regime, key: str) -> Any:
        def f(t: float) -> float:
            out = _eval(inp, _regime_arrays(reg, np.array([t])), tol, _NEEDS[key])
            return float(out[key][0])

        return f

    # lost regimes: the contact does not exist there (CONTACT_LOST); vmax < z on the open regime
    for r in regs:
        if r.lost:
            intervals["CONTACT_LOST"].append((r.lo, r.hi))
    off = 0
    for r, gr in zip(live, grids, strict=True):
        sl = slice(off, off + len(gr))
        off += len(gr)
        for code in TOPPLING_CODES:
            gv = ev["g_" + code][sl]
            fail = gv < 0 if _STRICT.get(code) else gv <= 0
            if not fail.any():
                continue
            f = scalar(r, "g_" + code)
            j = 0
            while j < len(gr):
                if not fail[j]:
                    j += 1
                    continue
                start = gr[j] if j == 0 else _root(f, gr[j - 1], gr[j], xtol)
                e = j
                while e + 1 < len(gr) and fail[e + 1]:
                    e += 1
                end = gr[e] if e == len(gr) - 1 else _root(f, gr[e], gr[e + 1], xtol)
                intervals[code].append((start, end))
                j = e + 1
    merged = {c: _merge(iv, xtol) for c, iv in intervals.items()}
    deg = {c: [(math.degrees(a), math.degrees(b)) for a, b in iv] for c, iv in merged.items()}
    first = [(iv[0][0], TOPPLING_CODES.index(c), c) for c, iv in deg.items() if iv]
    fail_theta, fail_code = (None, None)
    if first:
        ft, _, fc = min(first)
        fail_theta, fail_code = ft, fc
    margins = _margins(inp, live, grids, ev, tol) if live else {}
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
    )


def _root(f: Any, a: float, b: float, xtol: float) -> float:
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0) == (fb > 0):  # the sign flip was a grid artefact (e.g. a pole): take the midpoint
        return 0.5 * (a + b)
    return float(brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps))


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
    offs = np.cumsum([0] + [len(g) for g in grids])
    best: dict[str, float] = {}
    fine_parts: list[tuple[Regime, Array]] = []
    wanted: list[tuple[str, str, int]] = []
    start = 0
    for name, key in _MARGIN_KEYS.items():
        vals = ev[key]
        a = int(np.argmin(vals))
        best[name] = float(vals[a])
        r = int(np.searchsorted(offs, a, side="right") - 1)
        loc = a - offs[r]
        gr = grids[r]
        if 0 < loc < len(gr) - 1:
            fine_parts.append((live[r], np.linspace(gr[loc - 1], gr[loc + 1], 33)))
            wanted.append((name, key, start))
            start += 33
    if fine_parts:
        parts = [_regime_arrays(r, th) for r, th in fine_parts]
        cat = [np.concatenate([pa[j] for pa in parts]) for j in range(7)]
        need = frozenset().union(*(_NEEDS[key] for _, key, _ in wanted))
        sub = _eval(inp, tuple(cat), tol, need)
        for name, key, s0 in wanted:
            best[name] = min(best[name], float(sub[key][s0 : s0 + 33].min()))
    return best


# --------------------------------------------------------------------------- toppling graph data


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    j = 0
    n = len(mask)
    while j < n:
        if mask[j]:
            e = j
            while e + 1 < n and mask[e + 1]:
                e += 1
            out.append((j, e))
            j = e + 1
        else:
            j += 1
    return out


def graph_bands(
    kin: ContactKinematics,
    inp: ToppleInputs,
    theta: Array,
    tol: Tolerances = DEFAULT_TOL,
    z_step: float = 0.5,
) -> dict[str, Any]:
    """Toppling-graph curves on A's contact-edge line (paper Fig. 5, MECHANICS §5, §13 table).

    For each theta: H_i (§5.1), the force-feasible z set (§5.2, all friction corners) and the
    wedge-feasible z set (m_jam <= jam_margin, §5.3) of a contact at height z on edge i's line,
    z scanned in [0, 1.1 rho] with ``z_step`` and band ends refined by bisection to 1e-6 mm.
    A's own slip sign and h sign follow z; A' is the used pushing contact.
    """
    geom = inp.geom
    th = np.asarray(theta, dtype=np.float64)
    bps = kin.breakpoints
    reg_idx = np.clip(np.searchsorted(bps, th, side="right") - 1, 0, len(kin.regimes) - 1)
    regs = [kin.regimes[r] for r in reg_idx]
    vv = vertex_functions(geom, th)
    zs = np.arange(0.0, 1.1 * geom.rho + z_step, z_step)
    nz = len(zs)
    h_curve = np.full(len(th), np.nan)
    f_curve = np.full(len(th), np.nan)
    force_bands: list[list[list[float]]] = []
    wedge_bands: list[list[list[float]]] = []
    edges: list[list[str | None]] = []
    for t_j, (t, r) in enumerate(zip(th, regs, strict=True)):
        edges.append([f"e{r.i + 1}" if r.i >= 0 else None, f"e{r.k + 1}" if r.k >= 0 else None])
        if r.lost:
            force_bands.append([])
            wedge_bands.append([])
            continue
        phi_i, phi_k = geom.psi[r.i] + t, geom.psi[r.k] + t
        ha2 = float(normal_line_height(geom.d[r.k], np.array(phi_k), inp.z_a2))
        h_curve[t_j] = math.sin(phi_i) ** 2 * ha2 - geom.d[r.i] * math.cos(phi_i)

        def pred(
            z: Array, r: Regime = r, t: float = float(t), phi_i: float = float(phi_i)
        ) -> tuple[Array, Array]:
            n = len(z)
            xa = edge_abscissa(geom.d[r.i], np.full(n, phi_i), z)
            ha = normal_line_height(geom.d[r.i], np.full(n, phi_i), z)
            args = _regime_arrays(r, np.full(n, t))
            ev = evaluate_conditions(
                inp,
                args[0],
                args[1],
                args[2],
                np.where(xa >= 0, 1.0, -1.0),
                args[4],
                np.where(ha >= 0, 1.0, -1.0),
                args[6],
                z_a=z,
                tol=tol,
            )
            force = (ev["g_SEPARATION"] > 0) & (ev["g_LIFTOFF"] > 0)
            return force.astype(np.float64), (ev["g_JAM"] <= 0).astype(np.float64)

        fz, wz = pred(zs)
        bands = []
        for mask, which in ((fz, 0), (wz, 1)):
            out: list[list[float]] = []
            for a, b in _runs(mask > 0.5):
                lo = zs[a] if a == 0 else _bisect_z(pred, which, zs[a - 1], zs[a])
                hi = zs[b] if b == nz - 1 else _bisect_z(pred, which, zs[b + 1], zs[b])
                out.append([float(lo), float(hi)])
            bands.append(out)
        force_bands.append(bands[0])
        wedge_bands.append(bands[1])
        if bands[0] and bands[0][-1][1] >= zs[-1]:
            f_curve[t_j] = bands[0][-1][0]
    return {
        "theta_deg": np.degrees(th).tolist(),
        "V": vv.tolist(),
        "max_V": vv.max(axis=1).tolist(),
        "z_A": inp.z_a,
        "z_A'": inp.z_a2,
        "H": h_curve.tolist(),
        "F": f_curve.tolist(),
        "force_bands": force_bands,
        "wedge_bands": wedge_bands,
        "contact_edges": edges,
        "z_scan_mm": [0.0, float(zs[-1]), z_step],
    }


def _bisect_z(pred: Any, which: int, outside: float, inside: float, xtol: float = 1e-6) -> float:
    """Boundary between a z where pred[which] is False (outside) and True (inside)."""
    a, b = outside, inside
    while abs(b - a) > xtol:
        m = 0.5 * (a + b)
        if bool(pred(np.array([m]))[which][0]):
            b = m
        else:
            a = m
    return b
