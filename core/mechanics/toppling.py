"""The toppling phase: conditions of MECHANICS.md §2.2, §2.4, §5.1-§5.4, §5.6 and §6.

Everything is vectorised over theta. Per regime (core.mechanics.kinematics) a fixed grid of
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

The functions themselves are evaluated by ``core.mechanics._conditions`` (``ToppleInputs``,
``evaluate_conditions`` and ``regime_points`` are re-exported here).
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from core.errors import GeometryError
from core.mechanics._conditions import (
    ALL_PARTS,
    NROWS,
    R_G,
    R_MJAM,
    R_N,
    ToppleInputs,
    evaluate,
    evaluate_conditions,
    evaluate_grids,
    evaluate_regime,
    friction_corners,
    regime_points,
)
from core.mechanics._roots import illinois
from core.mechanics.design import FrictionRange
from core.mechanics.geometry import fast_linspace, jam_margin
from core.mechanics.kinematics import (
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
#: rows of the clearance-type codes (fail g < 0) in the (codes, theta) array: the first two
_NSTRICT = 2
assert all(_STRICT.get(c, False) == (j < _NSTRICT) for j, c in enumerate(TOPPLING_CODES))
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


_MARGIN_KEYS = {
    "u_L": "u_L",
    "N_A": "N_A",
    "N_A'": "N_A'",
    "N_P": "N_P",
    "wedge": "m_jam",
    "eps": "g_EPS_MOVING",  # eps_dist - eps
    "contact": "contact",
}
#: row of each margin in the stacked (NROWS, P) evaluation (core.mechanics._conditions)
_MARGIN_ROWS = {
    "u_L": R_G + 2,
    "N_A": R_N,
    "N_A'": R_N + 1,
    "N_P": R_N + 2,
    "wedge": R_MJAM,
    "eps": R_G + 1,
    "contact": R_G,
}
assert list(_MARGIN_ROWS) == list(_MARGIN_KEYS)


def toppling_check(
    kin: ContactKinematics, inp: ToppleInputs, tol: Tolerances = DEFAULT_TOL
) -> ToppleResult:
    """Conditions of MECHANICS §2.2, §2.4, §5.1-§5.4 on [0, theta_f] (§5.6 evaluation)."""
    g = max(int(tol.grid_per_regime), 2)
    xtol = math.radians(tol.root_xtol_deg)
    regs = kin.regimes
    live = [r for r in regs if not r.lost]
    grids = [fast_linspace(r.lo, r.hi, g + 1) for r in live]
    # all rows of all grid points in one (NROWS, P) array: g rows in TOPPLING_CODES order, margins
    buf = np.empty((NROWS, (g + 1) * len(live)))
    if live:
        evaluate_grids(inp, live, grids, tol, ALL_PARTS, buf)
    intervals: dict[str, list[tuple[float, float]]] = {c: [] for c in TOPPLING_CODES}
    geom = inp.geom

    def scalar(reg: Regime, key: str) -> Any:
        def f(t: float) -> float:
            out = evaluate_regime(inp, reg, np.array([t]), tol, _NEEDS[key])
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
        gmat = buf[R_G : R_G + len(TOPPLING_CODES)]
        fmat: NDArray[np.bool_] = gmat <= 0.0
        np.less(gmat[:_NSTRICT], 0.0, out=fmat[:_NSTRICT])  # clearance-type: fail g < 0
        anyf: list[bool] = np.logical_or.reduce(fmat, axis=1).tolist()
        if True in anyf:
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
    # pass 3 (§5.6): force signs on every interval between consecutive roots of the numerators
    # and the denominator, which the grid samples of Delta_k Delta alone can miss (issue 10)
    for code, a, b in _force_sign_runs(inp, live, grids, tol, xtol):
        intervals[code].append((a, b))
    fail_theta, fail_code = (None, None)
    if not any(intervals.values()):  # nothing fails (no interval anywhere)
        merged = intervals
        deg: dict[str, list[tuple[float, float]]] = {c: [] for c in TOPPLING_CODES}
        first: list[tuple[float, int, str]] = []
    else:
        merged = {c: _merge(iv, xtol) if iv else iv for c, iv in intervals.items()}
        deg = {c: [(math.degrees(a), math.degrees(b)) for a, b in iv] for c, iv in merged.items()}
        first = [(iv[0][0], TOPPLING_CODES.index(c), c) for c, iv in deg.items() if iv]
    if first:
        ft, _, fc = min(first)
        fail_theta, fail_code = ft, fc
    margins = _margins(inp, live, grids, buf, tol) if live else {}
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


_FORCE_CODES = (("SEPARATION", "g_SEPARATION"), ("LIFTOFF", "g_LIFTOFF"))


def _force_sign_runs(
    inp: ToppleInputs, live: list[Regime], grids: list[Array], tol: Tolerances, xtol: float
) -> list[tuple[str, float, float]]:
    """SEPARATION / LIFTOFF intervals between consecutive roots of Delta_A, Delta_A', Delta_P
    and Delta (every friction corner) inside grid cells (MECHANICS §5.6, docs/mechanics.md).

    N_k = W Delta_k / Delta changes sign only at a root of Delta_k or of Delta (a pole). When a
    pole and a numerator root fall in one grid cell, Delta_k Delta has the same sign at both
    ends of the cell and is negative between the two roots: the grid test of pass 1 does not
    see it (random_convex_part(1, 50): N_A < 0 on [3.99, 4.01] deg between samples 0.08 deg
    apart). Here every sign change of every numerator and denominator on the grid is refined
    (vectorised Illinois to xtol), the cell is cut at those roots and the force conditions are
    evaluated at the middle of each piece; a failing piece is a failing interval whose ends
    are the roots (the fail state of g_SEPARATION / g_LIFTOFF can change only there, the
    applicable corners being fixed within a regime).
    """
    out: list[tuple[str, float, float]] = []
    if not live:
        return out
    want = frozenset({"forces", "fsign"})
    # one per-point evaluation over the grids of all live regimes; cells across regimes dropped
    parts = [regime_points(r, gr) for r, gr in zip(live, grids, strict=True)]
    arr = tuple(np.concatenate([pa[c] for pa in parts]) for c in range(7))
    th = arr[0]
    n = len(th)
    dm = evaluate(inp, arr, tol, want)["corner_D"].reshape(n, -1)
    sg = np.sign(dm)
    inner = np.ones(n - 1, dtype=bool)
    inner[np.cumsum([len(gr) for gr in grids])[:-1] - 1] = False  # last point of a regime
    jj, cc = np.nonzero((sg[:-1] != sg[1:]) & inner[:, None])
    if len(jj) == 0:
        return out
    rest = tuple(x[jj] for x in arr[1:])

    def f(t: Array) -> Array:
        d = evaluate(inp, (t, *rest), tol, want)["corner_D"].reshape(len(t), -1)
        v: Array = d[np.arange(len(t)), cc]
        return v

    rts = illinois(f, th[jj], th[jj + 1], dm[jj, cc], dm[jj + 1, cc], xtol)
    cuts: dict[int, list[float]] = {}
    for j, t in zip(jj.tolist(), rts.tolist(), strict=True):
        cuts.setdefault(j, [float(th[j]), float(th[j + 1])]).append(t)
    pieces: list[tuple[float, float]] = []
    cell: list[int] = []
    for j, pts in cuts.items():
        ps = sorted(pts)
        for lo, hi in itertools.pairwise(ps):
            if hi > lo:
                pieces.append((lo, hi))
                cell.append(j)
    if not pieces:
        return out
    mid = np.array([0.5 * (lo + hi) for lo, hi in pieces])
    ci = np.array(cell, dtype=np.intp)
    ev = evaluate(inp, (mid, *(x[ci] for x in arr[1:])), tol, frozenset({"forces"}))
    for code, key in _FORCE_CODES:
        bad = (ev[key] <= 0.0).tolist()
        out.extend((code, lo, hi) for (lo, hi), x in zip(pieces, bad, strict=True) if x)
    return out


def _strict_checks(inp: ToppleInputs, reg: Regime, grid: Array, tol: Tolerances) -> None:
    """Expensive self-checks (tol.strict, STYLE.md §20): closed forms vs direct solves.

    At three theta of the first live regime: Cramer's rule vs numpy.linalg.solve for one friction
    corner, and the closed-form m_jam vs the HiGHS LP of MECHANICS §5.3.
    """
    from scipy.optimize import linprog

    geom = inp.geom
    th = grid[[0, len(grid) // 2, -1]]
    ev = evaluate(inp, regime_points(reg, th), tol)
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
        corner = evaluate(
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
    m_a, m_a2, m_s, sig_p = friction_corners(inp)
    for code, cols in (("SEPARATION", (0, 1)), ("LIFTOFF", (2,))):
        ivs = merged.get(code) or []
        if not ivs:
            continue
        a, b = ivs[0]
        t = 0.5 * (a + b)
        reg = next((r for r in kin.regimes if r.lo <= t <= r.hi and not r.lost), None)
        if reg is None:
            continue
        ev = evaluate(inp, regime_points(reg, np.array([t])), tol, frozenset({"forces", "corners"}))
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
        ev = evaluate(
            inp, tuple(np.concatenate([pa[c] for pa in parts]) for c in range(7)), tol, need
        )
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
    from scipy.optimize import brentq  # imported where used: scipy.optimize costs ~1 s cold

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
    inp: ToppleInputs, live: list[Regime], grids: list[Array], buf: Array, tol: Tolerances
) -> dict[str, float]:
    """Minimum over theta of each margin: grid argmin, refined on a 33-point local grid.

    buf : (NROWS, P) stacked rows of the grid evaluation (core.mechanics._conditions). All local grids
    are evaluated in one vectorised call.
    """
    offs = list(itertools.accumulate((len(g) for g in grids), initial=0))
    amin_all = buf.argmin(axis=1).tolist()  # every row at once; only the margin rows are read
    vmin_all = buf.min(axis=1).tolist()  # = buf[row, amin[row]]
    amin = [amin_all[r] for r in _MARGIN_ROWS.values()]
    vmin = [vmin_all[r] for r in _MARGIN_ROWS.values()]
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
            fine_th.append(fast_linspace(gr[loc - 1], gr[loc + 1], 33))
            wanted.append((name, key, start))
            start += 33
    if wanted:
        need = frozenset().union(*(_NEEDS[key] for _, key, _ in wanted))
        sub = evaluate_grids(inp, fine_regs, fine_th, tol, need)
        for name, key, s0 in wanted:
            best[name] = min(best[name], float(sub[key][s0 : s0 + 33].min()))
    return best
