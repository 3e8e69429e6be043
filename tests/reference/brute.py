"""Brute-force reference evaluation of the MECHANICS.md model (§12): slow and obviously correct.

Method (see tests/reference/README.md for the decisions):

* theta is sampled densely (``dtheta_deg``; 0.01 deg for acceptance runs, 0.05-0.1 deg in CI);
  contact-edge switch angles are located by bisection on the sampled edge index and evaluated
  with both adjacent edges (one-sided limits, §2.3);
* kinematics from first principles: the contact abscissa X is the extreme abscissa of the rotated
  polygon at the contact height (loop over edges), t_X = x_contact - X, and h = dt/dtheta is a
  five-point finite difference along the contact edge's line; slip signs come from the rigid-body
  velocity of the contact material point in the jaw frame;
* forces: a direct 3x3 solve of the equilibrium of the part (forces and moments about P) at every
  point of a grid of the friction box (corners plus interior points), for every table slip sign
  reachable by some jaw speed ratio (sampled) and both signs of any sticking contact;
* wedge: the LP m_jam = min ||sum l_k w_k||_1 over the simplex (scipy linprog, HiGHS);
* pushing: the contact force direction sampled across the friction cone times a grid of mu_s,
  each a 3x3 solve;
* trajectory: shapely polygon intersection of the part (eroded by tol_pen) with the jaw polygon
  (union of module trapezoids and the plate) at every sampled theta, plus the horizontal approach
  sweep at theta = 0;
* contact identification: exact horizontal ray casting between the part at theta = 0 and the jaw
  polygon (shapely);
* form closure: an LP for t* and the facets of the wrench hull (scipy ConvexHull) for epsilon;
* lambda_max: a scan of lambda followed by bisection, each lambda checked with the brute
  admissibility of J(lambda) (its own contact identification, trajectory, FC, EPS_FINAL, LENGTH).

It never imports core.mechanics.kinematics, core.mechanics.toppling, core.mechanics.trajectory, core.mechanics.closure,
core.mechanics.admissibility or core.mechanics.tolerance_class.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from scipy.optimize import linprog, nnls
from scipy.spatial import ConvexHull, QhullError
from shapely.geometry import LineString, Polygon
from shapely.ops import unary_union

from core.mechanics.design import Design, parse_design
from core.tolerances import DEFAULT_TOL, Tolerances

__all__ = ["reference_check", "reference_jaw_at_lambda"]

SIDES = ("right", "left")
_BIG = 1.0e5  # mm, "far away" for rays and sweeps
_FD = 1.0e-4  # rad, finite-difference step for h and the initiation rate


# ----------------------------------------------------------------------------- input


@dataclass
class _In:
    V: np.ndarray
    com: np.ndarray
    thf: float
    mug: tuple[float, float]
    mus: tuple[float, float]
    eps: float
    lmin: float
    segs: dict[str, np.ndarray]
    plate_spec: dict[str, dict[str, float | None] | None]
    declared: dict[str, np.ndarray | None]


def _load(design: Design | Mapping[str, Any] | str | bytes) -> _In:
    d = design if isinstance(design, Design) else parse_design(design)
    p = d.part
    plates: dict[str, dict[str, float | None] | None] = {}
    for side, js in (("right", d.right), ("left", d.left)):
        if js.plate is None:
            plates[side] = None
        else:
            plates[side] = {
                k: getattr(js.plate, k) for k in ("x_front", "thickness", "z_lo", "z_hi", "depth")
            }
    return _In(
        V=np.array(p.vertices, dtype=float).reshape(-1, 2),
        com=np.array(p.com, dtype=float),
        thf=math.radians(p.theta_f_deg),
        mug=(p.mu_gripper.lo, p.mu_gripper.hi),
        mus=(p.mu_surface.lo, p.mu_surface.hi),
        eps=float(p.vertex_clearance),
        lmin=float(d.min_contact_length),
        segs={
            "right": np.array(d.right.segments, dtype=float).reshape(-1, 2, 2),
            "left": np.array(d.left.segments, dtype=float).reshape(-1, 2, 2),
        },
        plate_spec=plates,
        declared={
            "right": None if d.toppling_vertex is None else np.array(d.toppling_vertex, float),
            "left": None if d.pushing_vertex is None else np.array(d.pushing_vertex, float),
        },
    )


# ----------------------------------------------------------------------------- geometry


def _rot(th: float) -> np.ndarray:
    c, s = math.cos(th), math.sin(th)
    return np.array([[c, -s], [s, c]])


def _rotv(V: np.ndarray, th: float) -> np.ndarray:
    return V @ _rot(th).T


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _edge_frame(Vt: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Unit direction u, inward normal n (left of u for a CCW polygon), length of edge i."""
    a, b = Vt[i], Vt[(i + 1) % len(Vt)]
    d = b - a
    ln = float(np.hypot(d[0], d[1]))
    u = d / ln
    return u, np.array([-u[1], u[0]]), ln


def _extreme_x(Vt: np.ndarray, z: float, side: str) -> tuple[float, int] | None:
    """Extreme abscissa of the polygon Vt at height z: rightmost (R) or leftmost (L).

    Loops over all edges crossing the height (no chain bookkeeping); returns (X, edge index)
    or None when the horizontal line misses the polygon (contact lost).
    """
    n = len(Vt)
    best: tuple[float, int] | None = None
    for i in range(n):
        a, b = Vt[i], Vt[(i + 1) % n]
        lo, hi = min(a[1], b[1]), max(a[1], b[1])
        if not (lo <= z <= hi) or hi - lo <= 0.0:
            continue
        x = a[0] + (z - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        # the contact edge of R rises (sin phi > 0), the one of L falls (sin phi < 0)
        if side == "right" and b[1] <= a[1]:
            continue
        if side == "left" and b[1] >= a[1]:
            continue
        if best is None or (side == "right" and x > best[0]) or (side == "left" and x < best[0]):
            best = (float(x), i)
    return best


def _line_x(V: np.ndarray, th: float, i: int, z: float) -> float:
    """Abscissa at height z of the (extended) line of edge i of the part rotated by th about P."""
    n = len(V)
    R = _rot(th)
    a, b = R @ V[i], R @ V[(i + 1) % n]
    return float(a[0] + (z - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))


def _h(V: np.ndarray, th: float, i: int, z: float) -> float:
    """Normal-line height h = dt/dtheta = -dX/dtheta along edge i's line (5-point difference)."""
    d = _FD
    f = [_line_x(V, th + k * d, i, z) for k in (-2, -1, 1, 2)]
    dx = (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * d)
    return -dx


def _is_convex_ccw(V: np.ndarray, tol: float) -> bool:
    n = len(V)
    if n < 3:
        return False
    poly = Polygon(V)
    if not poly.is_valid or poly.area <= 0.0:
        return False
    # CCW: positive signed area; strictly convex: every turn strictly left
    area2 = sum(_cross(V[i], V[(i + 1) % n]) for i in range(n))
    if area2 <= 0.0:
        return False
    for i in range(n):
        a, b, c = V[i - 1], V[i], V[(i + 1) % n]
        if _cross(b - a, c - b) <= tol:
            return False
    return len(shapely.get_coordinates(poly.convex_hull)) - 1 == n


# ----------------------------------------------------------------------------- validation


def _validate_part(inp: _In, tol: Tolerances) -> list[str]:
    codes: list[str] = []
    V = inp.V
    ok_part = (
        len(V) >= 3
        and np.all(np.isfinite(V))
        and np.allclose(V[0], 0.0, atol=0.0)
        and V[1][1] == 0.0
        and V[1][0] > 0.0
        and bool(np.all(V[2:, 1] > 0.0))
        and _is_convex_ccw(V, tol.convex_tol)
    )
    if not ok_part:
        codes.append("INPUT_PART")
    if ok_part:
        c = inp.com
        if not (Polygon(V).contains(shapely.Point(c)) and 0.0 < c[0] < V[1][0]):
            codes.append("INPUT_COM")
        # theta_land brute: P must be the only table contact on (0, theta_f]
        th = np.linspace(0.0, inp.thf, 2001)[1:] if inp.thf > 0 else np.array([])
        ok_th = 0.0 < inp.thf < math.pi
        if ok_th:
            for t in th:
                if np.min(_rotv(V[1:], float(t))[:, 1]) <= 0.0:
                    ok_th = False
                    break
        if not ok_th:
            codes.append("INPUT_THETA")
    elif not (0.0 < inp.thf < math.pi):
        codes.append("INPUT_THETA")
    mu_ok = all(
        math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi for lo, hi in (inp.mug, inp.mus)
    )
    if not mu_ok or inp.eps < 0.0 or inp.lmin < 0.0:
        codes.append("INPUT_FRICTION")
    return codes


@dataclass
class _Seg:
    side: str
    label: str
    edge: int
    p: np.ndarray
    q: np.ndarray
    snap: tuple[float, float]
    s_p: float  # along-edge coordinate of p (from v_edge at theta_f)
    s_q: float
    length_edge: float


def _assign(
    inp: _In, tol: Tolerances
) -> tuple[dict[str, list[_Seg]], list[str], list[dict[str, Any]]]:
    Vf = _rotv(inp.V, inp.thf)
    n = len(Vf)
    out: dict[str, list[_Seg]] = {"right": [], "left": []}
    codes: list[str] = []
    errors: list[dict[str, Any]] = []
    for side in SIDES:
        pre = "R" if side == "right" else "L"
        for k, (p, q) in enumerate(inp.segs[side]):
            label = f"{pre}{k + 1}"
            best: tuple[float, int] | None = None
            for i in range(n):
                u, nn, ln = _edge_frame(Vf, i)
                dist = max(abs(float(np.dot(w - Vf[i], nn))) for w in (p, q))
                s = [float(np.dot(w - Vf[i], u)) for w in (p, q)]
                if dist > tol.tol_on_edge:
                    continue
                if min(s) < -tol.tol_on_edge or max(s) > ln + tol.tol_on_edge:
                    continue
                if best is None or dist < best[0]:
                    best = (dist, i)
            if best is None:
                codes.append("INPUT_SEGMENT")
                errors.append(
                    {"code": "INPUT_SEGMENT", "segment": label, "reason": "not on an edge"}
                )
                continue
            i = best[1]
            u, nn, ln = _edge_frame(Vf, i)
            snapped = []
            ss = []
            for w in (p, q):
                s = min(max(float(np.dot(w - Vf[i], u)), 0.0), ln)
                ss.append(s)
                snapped.append(Vf[i] + s * u)
            sp, sq = snapped
            if float(np.hypot(*(sq - sp))) <= tol.min_segment_length:
                codes.append("INPUT_SEGMENT")
                errors.append({"code": "INPUT_SEGMENT", "segment": label, "reason": "degenerate"})
                continue
            if abs(u[1]) <= 1e-12:
                codes.append("INPUT_SEGMENT")
                errors.append({"code": "INPUT_SEGMENT", "segment": label, "reason": "horizontal"})
                continue
            visible_ok = u[1] > 0 if side == "right" else u[1] < 0
            if not visible_ok:
                codes.append("WRONG_SIDE")
                errors.append({"code": "WRONG_SIDE", "segment": label, "edge": i + 1})
            out[side].append(
                _Seg(
                    side,
                    label,
                    i,
                    sp,
                    sq,
                    (float(np.hypot(*(sp - p))), float(np.hypot(*(sq - q)))),
                    ss[0],
                    ss[1],
                    ln,
                )
            )
    return out, codes, errors


def _resolve_plate(inp: _In, side: str) -> tuple[dict[str, float], list[str]]:
    spec = inp.plate_spec[side] or {}
    pts = inp.segs[side].reshape(-1, 2)
    Vf = _rotv(inp.V, inp.thf)
    xs = np.concatenate([pts[:, 0], Vf[:, 0]])
    zmin, zmax = float(pts[:, 1].min()), float(pts[:, 1].max())
    d = {
        "x_front": float(xs.max() + 5.0) if side == "right" else float(xs.min() - 5.0),
        "thickness": 10.0,
        "z_lo": zmin - min(5.0, zmin / 2.0),
        "z_hi": zmax + 5.0,
        "depth": 20.0,
    }
    for k, v in spec.items():
        if v is not None:
            d[k] = float(v)
    codes = []
    behind = pts[:, 0] > d["x_front"] if side == "right" else pts[:, 0] < d["x_front"]
    if np.any(behind) or d["z_lo"] <= 0 or d["z_hi"] <= d["z_lo"] or d["thickness"] <= 0:
        codes.append("INPUT_PLATE")
    return d, codes


def _jaw_polygon(
    segs: Sequence[tuple[np.ndarray, np.ndarray]], plate: dict[str, float], side: str
) -> Any:
    xf = plate["x_front"]
    pieces = []
    for p, q in segs:
        poly = Polygon([tuple(p), tuple(q), (xf, q[1]), (xf, p[1])])
        pieces.append(poly.buffer(0))
    x0, x1 = (xf, xf + plate["thickness"]) if side == "right" else (xf - plate["thickness"], xf)
    if x1 > x0 and plate["z_hi"] > plate["z_lo"]:
        pieces.append(shapely.box(x0, plate["z_lo"], x1, plate["z_hi"]))
    return unary_union([g for g in pieces if not g.is_empty])


# ----------------------------------------------------------------------------- contacts (§2.5)


def _hline(z: float) -> LineString:
    return LineString([(-_BIG, z), (_BIG, z)])


def _xrange(geom: Any, z: float) -> tuple[float, float] | None:
    inter = geom.intersection(_hline(z))
    if inter.is_empty:
        return None
    b = inter.bounds
    return float(b[0]), float(b[2])


def _endpoint_groups(segs: list[_Seg], tol: Tolerances) -> list[np.ndarray]:
    groups: list[np.ndarray] = []
    for s in segs:
        for w in (s.p, s.q):
            if not any(float(np.hypot(*(g - w))) <= tol.tol_on_edge for g in groups):
                groups.append(w.copy())
    return groups


def _identify(inp: _In, J: Any, segs: list[_Seg], side: str, tol: Tolerances) -> dict[str, Any]:
    """First touch of the part (theta = 0) approaching jaw ``side`` horizontally (§2.5)."""
    V0 = inp.V
    P0 = Polygon(V0)
    ztop = float(V0[:, 1].max())
    groups = _endpoint_groups(segs, tol)
    # approach gaps of every endpoint
    gaps = []
    for w in groups:
        if 0.0 <= w[1] <= ztop:
            xr = _xrange(P0, float(w[1]))
            assert xr is not None
            X = xr[1] if side == "right" else xr[0]
            gaps.append({"point": w.tolist(), "gap": float(X - w[0])})
        else:
            gaps.append({"point": w.tolist(), "gap": None})
    out: dict[str, Any] = {"gaps": gaps}
    if not any(g["gap"] is not None for g in gaps):
        out["reason"] = "no endpoint in [0, z_top]"
        return out
    # candidate touches: part vertices against the jaw, jaw vertices against the part
    cands: list[tuple[float, np.ndarray]] = []  # (offset still to travel, touch point on the jaw)
    for v in V0:
        z = float(v[1])
        xr = _xrange(J, z)
        if xr is None:
            continue
        if side == "right":
            cands.append((xr[0] - float(v[0]), np.array([xr[0], z])))
        else:
            cands.append((float(v[0]) - xr[1], np.array([xr[1], z])))
    jv = shapely.get_coordinates(J.boundary)
    for w in jv:
        z = float(w[1])
        if not (0.0 <= z <= ztop):
            continue
        xr = _xrange(P0, z)
        if xr is None:
            continue
        if side == "right":
            cands.append((float(w[0]) - xr[1], np.array(w, dtype=float)))
        else:
            cands.append((xr[0] - float(w[0]), np.array(w, dtype=float)))
    if not cands:
        out["reason"] = "jaw not met in [0, z_top]"
        return out
    ostar = min(c[0] for c in cands)
    # every endpoint as a member of its group (the group of its first representative within
    # tol_on_edge): a touch within tau_id of any member touches the group (issue 10 item 1)
    members: list[list[np.ndarray]] = [[] for _ in groups]
    for s in segs:
        for e in (s.p, s.q):
            g_i = next(
                i for i, g in enumerate(groups) if float(np.hypot(*(g - e))) <= tol.tol_on_edge
            )
            members[g_i].append(e)
    touched: set[int] = set()
    bad: list[list[float]] = []
    first: dict[int, tuple[float, np.ndarray]] = {}  # group -> its earliest touch (travel, point)
    for o, pt in cands:
        if o - ostar > tol.tau_id:
            continue
        hit = [
            gi
            for gi, mem in enumerate(members)
            if any(float(np.hypot(*(e - pt))) <= tol.tau_id for e in mem)
        ]
        if not hit:
            bad.append(pt.tolist())
        else:
            touched.add(hit[0])
            if hit[0] not in first or o < first[hit[0]][0]:
                first[hit[0]] = (o, pt)
    if bad:
        out["reason"] = f"first touch not at an endpoint (at {bad[0]})"
        return out
    if len(touched) != 1:
        out["reason"] = "two endpoints tie within tau_id"
        return out
    gi = touched.pop()
    # the identified endpoint is the member the part actually meets first: the one nearest the
    # group's earliest ray-cast touch (a moving tip within tol_on_edge of A never displaces A)
    t_pt = first[gi][1]
    w = min(members[gi], key=lambda e: float(np.hypot(*(e - t_pt))))
    others = [o for o, pt in cands if float(np.hypot(*(w - pt))) > tol.tau_id]
    out["point"] = w.tolist()
    out["lead_mm"] = float(min(others) - ostar) if others else None
    return out


# ----------------------------------------------------------------------------- toppling (§3, §5)


@dataclass
class _Ctx:
    inp: _In
    A: np.ndarray
    Ap: np.ndarray
    rho: float
    tol: Tolerances
    mu_grid: int
    kappa_samples: int
    lp_cache: dict[tuple[float, int, int], float] = field(default_factory=dict)


def _grid(lo: float, hi: float, g: int) -> np.ndarray:
    return np.array([lo]) if hi == lo else np.linspace(lo, hi, max(g, 2))


def _signs(x: float) -> tuple[int, ...]:
    return (1,) if x > 0 else (-1,) if x < 0 else (1, -1)


def _m_jam(ctx: _Ctx, th: float, i: int, k: int, XA: float, XAp: float) -> float:
    inp = ctx.inp
    Vt = _rotv(inp.V, th)
    uA, nA, _ = _edge_frame(Vt, i)
    uL, nL, _ = _edge_frame(Vt, k)
    mg, ms = inp.mug[1], inp.mus[1]
    rA = np.array([XA, ctx.A[1]])
    rL = np.array([XAp, ctx.Ap[1]])
    cols = []
    for r, nn, uu in ((rA, nA, uA), (rL, nL, uL)):
        for sgn in (1.0, -1.0):
            f = nn + sgn * mg * uu
            f = f / np.linalg.norm(f)
            cols.append([f[0], f[1], _cross(r, f) / ctx.rho])
    for sgn in (1.0, -1.0):
        f = np.array([sgn * ms, 1.0])
        f = f / np.linalg.norm(f)
        cols.append([f[0], f[1], 0.0])
    Wm = np.array(cols).T  # 3 x 6
    c = np.concatenate([np.zeros(6), np.ones(3)])
    A_ub = np.block([[Wm, -np.eye(3)], [-Wm, -np.eye(3)]])
    b_ub = np.zeros(6)
    A_eq = np.concatenate([np.ones(6), np.zeros(3)])[None, :]
    res = linprog(
        c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=[1.0], bounds=[(0, None)] * 9, method="highs"
    )
    if not res.success:  # pragma: no cover - the LP is always feasible and bounded
        raise RuntimeError(f"wedge LP failed: {res.message}")
    return float(res.fun)


def _eval_theta(ctx: _Ctx, th: float, i: int, k: int) -> dict[str, Any]:
    """All toppling quantities at theta with A on edge i and A' on edge k (semi-position)."""
    inp = ctx.inp
    V = inp.V
    zA, zL = float(ctx.A[1]), float(ctx.Ap[1])
    Vt = _rotv(V, th)
    XA = _line_x(V, th, i, zA)
    XL = _line_x(V, th, k, zL)
    hA = _h(V, th, i, zA)
    hL = _h(V, th, k, zL)
    uA, nA, _ = _edge_frame(Vt, i)
    uK, nK, _ = _edge_frame(Vt, k)
    # slip of the part material past each jaw vertex (jaw frame, per unit CCW rate)
    vA = np.array([hA - zA, XA])
    vL = np.array([hL - zL, XL])
    slipA = float(np.dot(vA, uA))
    slipL = float(np.dot(vL, uK))
    # table slip signs over jaw speed ratios: P velocity = kR*hA + (1-kR)*hL
    sP: set[int] = set()
    for kr in np.linspace(0.0, 1.0, ctx.kappa_samples):
        sP.update(_signs(float(kr * hA + (1.0 - kr) * hL)))
    uLrate = hA - hL
    c = _rot(th) @ inp.com
    rA = np.array([XA, zA])
    rL = np.array([XL, zL])
    rows = []
    for sa, sl, sp in itertools.product(_signs(slipA), _signs(slipL), sorted(sP)):
        for ma, ml, ms in itertools.product(
            _grid(*inp.mug, ctx.mu_grid), _grid(*inp.mug, ctx.mu_grid), _grid(*inp.mus, ctx.mu_grid)
        ):
            fA = nA - sa * ma * uA
            fL = nK - sl * ml * uK
            fP = np.array([-sp * ms, 1.0])
            M = np.array(
                [
                    [fA[0], fL[0], fP[0]],
                    [fA[1], fL[1], fP[1]],
                    [_cross(rA, fA), _cross(rL, fL), 0.0],
                ]
            )
            rhs = np.array([0.0, 1.0, -_cross(c, np.array([0.0, -1.0]))])
            det = float(np.linalg.det(M))
            if abs(det) / ctx.rho <= ctx.tol.det_rel:
                rows.append((math.nan, math.nan, math.nan, True))
                continue
            N = np.linalg.solve(M, rhs)
            rows.append((float(N[0]), float(N[1]), float(N[2]), False))
    arr = np.array([r[:3] for r in rows], dtype=float)
    singular = any(r[3] for r in rows)
    mj = _m_jam(ctx, th, i, k, XA, XL)
    dist = min(
        float(np.min(np.hypot(Vt[:, 0] - XA, Vt[:, 1] - zA))),
        float(np.min(np.hypot(Vt[:, 0] - XL, Vt[:, 1] - zL))),
    )
    with np.errstate(invalid="ignore"):
        NA = float(np.nanmin(arr[:, 0])) if not np.all(np.isnan(arr[:, 0])) else math.nan
        NL = float(np.nanmin(arr[:, 1])) if not np.all(np.isnan(arr[:, 1])) else math.nan
        NP = float(np.nanmin(arr[:, 2])) if not np.all(np.isnan(arr[:, 2])) else math.nan
    fails = set()
    if not uLrate > 0:
        fails.add("TOPPLE_KIN")
    if not (NA > 0 and NL > 0):
        fails.add("SEPARATION")
    if not NP > 0:
        fails.add("LIFTOFF")
    if singular or not mj > ctx.tol.jam_margin:
        fails.add("JAM")
    if not dist >= inp.eps:
        fails.add("EPS_MOVING")
    return {
        "XA": XA,
        "XAp": XL,
        "hA": hA,
        "hAp": hL,
        "u_L": uLrate,
        "N_A": NA,
        "N_Ap": NL,
        "N_P": NP,
        "m_jam": mj,
        "eps": dist - inp.eps,
        "fails": fails,
    }


def _contact_edges(ctx: _Ctx, th: float) -> tuple[int | None, int | None]:
    Vt = _rotv(ctx.inp.V, th)
    a = _extreme_x(Vt, float(ctx.A[1]), "right")
    b = _extreme_x(Vt, float(ctx.Ap[1]), "left")
    return (None if a is None else a[1], None if b is None else b[1])


def _intervals(thetas_deg: np.ndarray, mask: np.ndarray) -> list[list[float]]:
    out: list[list[float]] = []
    start = None
    for j, m in enumerate(mask):
        if m and start is None:
            start = j
        if not m and start is not None:
            out.append([float(thetas_deg[start]), float(thetas_deg[j - 1])])
            start = None
    if start is not None:
        out.append([float(thetas_deg[start]), float(thetas_deg[-1])])
    return out


def _theta_grid(thf: float, dtheta_deg: float) -> np.ndarray:
    thf_deg = math.degrees(thf)
    g = np.arange(0.0, thf_deg, dtheta_deg)
    return np.radians(np.unique(np.concatenate([g, [thf_deg]])))


def _toppling(ctx: _Ctx, dtheta_deg: float) -> dict[str, Any]:
    thf = ctx.inp.thf
    grid = list(_theta_grid(thf, dtheta_deg))
    edges = [_contact_edges(ctx, t) for t in grid]
    # locate switches (edge index changes between samples) by bisection
    switches: list[dict[str, Any]] = []
    extra: list[tuple[float, list[int | None], list[int | None]]] = []
    for j in range(len(grid) - 1):
        for which in (0, 1):
            e0, e1 = edges[j][which], edges[j + 1][which]
            if e0 is None or e1 is None or e0 == e1:
                continue
            lo, hi = grid[j], grid[j + 1]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _contact_edges(ctx, mid)[which] == e0:
                    lo = mid
                else:
                    hi = mid
            ts = 0.5 * (lo + hi)
            other = _contact_edges(ctx, ts)[1 - which]
            ei = [e0, e1] if which == 0 else [other]
            ek = [other] if which == 0 else [e0, e1]
            extra.append((ts, ei, ek))
            switches.append(
                {
                    "contact": "toppling" if which == 0 else "pushing",
                    "vertex": int(e1 + 1 if (e1 - e0) % len(ctx.inp.V) == 1 else e0 + 1),
                    "from_edge": int(e0 + 1),
                    "to_edge": int(e1 + 1),
                    "theta_deg": math.degrees(ts),
                }
            )
    pts: list[tuple[float, list[int | None], list[int | None]]] = [
        (t, [e[0]], [e[1]]) for t, e in zip(grid, edges, strict=True)
    ]
    pts.extend(extra)
    pts.sort(key=lambda r: r[0])
    codes = ["CONTACT_LOST", "TOPPLE_KIN", "SEPARATION", "LIFTOFF", "JAM", "EPS_MOVING"]
    masks = {c: [] for c in codes}
    margins = {
        "u_L": math.inf,
        "N_A": math.inf,
        "N_Ap": math.inf,
        "N_P": math.inf,
        "wedge": math.inf,
        "eps": math.inf,
    }
    contact_edges: list[list[Any]] = []
    at_zero: dict[str, float] | None = None
    for t, ei, ek in pts:
        if any(e is None for e in ei) or any(e is None for e in ek):
            for c in codes:
                masks[c].append(c == "CONTACT_LOST")
            continue
        f: set[str] = set()
        for i, k in itertools.product(ei, ek):
            assert i is not None and k is not None
            r = _eval_theta(ctx, t, i, k)
            if t == 0.0 and at_zero is None:
                at_zero = {key: r[key] for key in ("hA", "hAp", "u_L", "XA", "XAp")}
            f |= r["fails"]
            margins["u_L"] = min(margins["u_L"], r["u_L"])
            for key in ("N_A", "N_Ap", "N_P"):
                if not math.isnan(r[key]):
                    margins[key] = min(margins[key], r[key])
            margins["wedge"] = min(margins["wedge"], r["m_jam"])
            margins["eps"] = min(margins["eps"], r["eps"])
        contact_edges.append(
            [
                math.degrees(t),
                [e + 1 for e in ei if e is not None],
                [e + 1 for e in ek if e is not None],
            ]
        )
        for c in codes:
            masks[c].append(c in f)
    th_deg = np.degrees(np.array([p[0] for p in pts]))
    intervals = {}
    first: tuple[float, str] | None = None
    for c in codes:
        m = np.array(masks[c], dtype=bool)
        iv = _intervals(th_deg, m)
        if iv:
            intervals[c] = iv
            if first is None or iv[0][0] < first[0]:
                first = (iv[0][0], c)
    return {
        "ok": not intervals,
        "fail_theta_deg": None if first is None else first[0],
        "fail_code": None if first is None else first[1],
        "intervals": intervals,
        "margins": margins,
        "switches": switches,
        "contact_edges": contact_edges,
        "at_zero": at_zero,
    }


def _initiation(ctx: _Ctx) -> dict[str, Any]:
    """dD/dbeta for a CW rotation beta about v_2 at theta = 0 (§5.5), finite differences."""
    inp = ctx.inp
    i, k = _contact_edges(ctx, 0.0)
    if i is None or k is None:
        return {"ok": False, "rate_mm_per_rad": None}
    v2 = inp.V[1]
    zA, zL = float(ctx.A[1]), float(ctx.Ap[1])

    def width(beta: float) -> float:
        Vb = (inp.V - v2) @ _rot(-beta).T + v2
        xa = _line_x(Vb, 0.0, i, zA)
        xl = _line_x(Vb, 0.0, k, zL)
        return xa - xl

    d = _FD
    f = [width(m * d) for m in (-2, -1, 1, 2)]
    rate = (f[0] - 8.0 * f[1] + 8.0 * f[2] - f[3]) / (12.0 * d)
    return {"ok": bool(rate > 0), "rate_mm_per_rad": float(rate)}


def _pushing(ctx: _Ctx, cone_samples: int) -> dict[str, Any]:
    """Pushing at theta = 0 (§7): equilibrium solved for sampled force directions and mu_s."""
    inp = ctx.inp
    V = inp.V
    _, k = _contact_edges(ctx, 0.0)
    if k is None:
        return {"ok": False, "fail_codes": ["PUSH_LIFT"], "margin_mm": None}
    zL = float(ctx.Ap[1])
    XL = _line_x(V, 0.0, k, zL)
    _, nK, _ = _edge_frame(V, k)
    phin = math.atan2(nK[1], nK[0])
    half = math.atan(inp.mug[1])
    x2 = float(V[1][0])
    fails: set[str] = set()
    margin = math.inf
    for phi in np.linspace(phin - half, phin + half, max(cone_samples, 2)):
        for ms in _grid(*inp.mus, ctx.mu_grid):
            c, s = math.cos(phi), math.sin(phi)
            den = float(np.linalg.det(np.array([[c, -ms], [s, 1.0]])))
            if not den > 0:
                fails.add("PUSH_JAM")
                continue
            M = np.array([[c, -ms, 0.0], [s, 1.0, 0.0], [XL * s - zL * c, 0.0, 1.0]])
            _F, N, Mx = np.linalg.solve(M, np.array([0.0, 1.0, inp.com[0]]))
            if not N > 0:
                fails.add("PUSH_LIFT")
                continue
            xN = Mx / N
            if not (0.0 <= xN <= x2):
                fails.add("PUSH_TIP")
            margin = min(margin, float(min(xN, x2 - xN)))
    return {
        "ok": not fails,
        "fail_codes": sorted(fails),
        "margin_mm": None if margin == math.inf else margin,
    }


# ----------------------------------------------------------------------------- trajectory (§8)


def _t_offsets(ctx: _Ctx, thetas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    tR = np.full(len(thetas), np.nan)
    tL = np.full(len(thetas), np.nan)
    for j, th in enumerate(thetas):
        Vt = _rotv(ctx.inp.V, float(th))
        a = _extreme_x(Vt, float(ctx.A[1]), "right")
        b = _extreme_x(Vt, float(ctx.Ap[1]), "left")
        if a is not None:
            tR[j] = float(ctx.A[0]) - a[0]
        if b is not None:
            tL[j] = float(ctx.Ap[0]) - b[0]
    return tR, tL


def _depth(part: Any, jaw: Any) -> float:
    inter = part.intersection(jaw)
    if inter.is_empty:
        return 0.0
    pb, jb = part.boundary, jaw.boundary
    d = 0.0
    for x, z in shapely.get_coordinates(inter):
        p = shapely.Point(x, z)
        d = max(d, max(pb.distance(p), jb.distance(p)))
    return float(d)


def _trajectory(
    ctx: _Ctx, jaws: dict[str, Any], thetas: np.ndarray, t_off: tuple[np.ndarray, np.ndarray]
) -> dict[str, Any]:
    V = ctx.inp.V
    tol = ctx.tol
    deg = np.degrees(thetas)
    res: dict[str, Any] = {
        "knife_edge": False,
        "max_depth_by_jaw": {"right": 0.0, "left": 0.0},
        "ok": True,
        "fail_theta_deg": None,
        "jaws": [],
        "intervals": {},
        "max_depth_mm": 0.0,
    }
    for side, toff in zip(SIDES, t_off, strict=True):
        J = jaws[side]
        valid = ~np.isnan(toff)
        coords = np.einsum("ij,tkj->tki", np.eye(2), np.stack([_rotv(V, float(t)) for t in thetas]))
        coords[:, :, 0] += np.where(valid, toff, 0.0)[:, None]
        polys = shapely.polygons(coords)
        eroded = shapely.buffer(polys, -tol.tol_pen, join_style="mitre")
        hit = np.asarray(shapely.intersects(eroded, J)) & valid
        # conditioning (§11): does the verdict depend on the erosion depth near tol_pen?
        for fac in (0.5, 2.0):
            alt = shapely.buffer(polys, -fac * tol.tol_pen, join_style="mitre")
            alt_hit = np.asarray(shapely.intersects(alt, J)) & valid
            if bool(np.any(alt_hit)) != bool(np.any(hit)):
                res["knife_edge"] = True
        # horizontal approach sweep at theta = 0 (§8.1)
        if valid[0]:
            shift = -_BIG if side == "right" else _BIG
            sweep = shapely.convex_hull(
                shapely.union(polys[0], shapely.affinity.translate(polys[0], xoff=shift))
            )
            if shapely.intersects(sweep.buffer(-tol.tol_pen, join_style="mitre"), J):
                hit[0] = True
        if np.any(hit):
            res["ok"] = False
            res["jaws"].append(side)
            res["intervals"][side] = _intervals(deg, hit)
            f = float(deg[np.argmax(hit)])
            res["fail_theta_deg"] = (
                f if res["fail_theta_deg"] is None else min(res["fail_theta_deg"], f)
            )
            dj = max(_depth(polys[j], J) for j in np.nonzero(hit)[0])
            res["max_depth_by_jaw"][side] = dj
            res["max_depth_mm"] = max(res["max_depth_mm"], dj)
    return res


# ----------------------------------------------------------------------------- form closure (§9)


def _form_closure(
    points: np.ndarray, normals: np.ndarray, rho: float, tol: Tolerances
) -> dict[str, Any]:
    M = np.array(
        [[nn[0], nn[1], _cross(p, nn) / rho] for p, nn in zip(points, normals, strict=True)]
    ).T
    m = M.shape[1]
    sv = np.linalg.svd(M, compute_uv=False)
    rank = int(np.sum(sv > tol.fc_rank_tol * max(sv[0], 1e-300)))
    # LP: max t s.t. M w = 0, sum w = 1, w >= t
    c = np.zeros(m + 1)
    c[-1] = -1.0
    A_eq = np.vstack([np.hstack([M, np.zeros((3, 1))]), np.hstack([np.ones(m), [0.0]])])
    b_eq = np.array([0.0, 0.0, 0.0, 1.0])
    A_ub = np.hstack([-np.eye(m), np.ones((m, 1))])
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=np.zeros(m),
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=[(None, None)] * (m + 1),
        method="highs",
    )
    lp_t = float(-res.fun) if res.success else -math.inf
    # Ferrari-Canny margin from the hull facets; negative distance when 0 is outside
    pts = M.T
    inside = False
    eps_fc = None
    if rank == 3:
        try:
            hull = ConvexHull(pts)
            offs = -hull.equations[:, 3]  # unit normals: n.x + b <= 0 inside
            if np.all(offs > 0):
                inside = True
                eps_fc = float(np.min(offs))
        except QhullError:
            pass
    if eps_fc is None:
        kappa = 1e3
        Aa = np.vstack([pts.T, kappa * np.ones((1, m))])
        bb = np.concatenate([np.zeros(3), [kappa]])
        lam, _ = nnls(Aa, bb)
        eps_fc = -float(np.linalg.norm(pts.T @ lam))
    ok = rank == 3 and lp_t > tol.fc_lp_t and eps_fc > tol.fc_eps
    return {
        "ok": bool(ok),
        "rank": rank,
        "lp_t": lp_t,
        "margin": eps_fc,
        "hull_contains_origin": inside,
    }


# ----------------------------------------------------------------------------- J(lambda)


def reference_jaw_at_lambda(
    p: np.ndarray, q: np.ndarray, p_tip: bool, q_tip: bool, lam: float
) -> tuple[np.ndarray, np.ndarray]:
    """Move each tip of segment [p, q] by ``lam`` mm toward the other endpoint (§10)."""
    L = float(np.hypot(*(q - p)))
    u = (q - p) / L
    return (p + lam * u if p_tip else p.copy(), q - lam * u if q_tip else q.copy())


@dataclass
class _Jaws:
    segs: dict[str, list[_Seg]]
    tips: dict[str, list[tuple[bool, bool]]]
    plates: dict[str, dict[str, float]]


def _lambda_segments(j: _Jaws, lam: float) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    return {
        side: [
            reference_jaw_at_lambda(s.p, s.q, t[0], t[1], lam)
            for s, t in zip(j.segs[side], j.tips[side], strict=True)
        ]
        for side in SIDES
    }


def _fc_inputs(
    inp: _In, j: _Jaws, segs: dict[str, list[tuple[np.ndarray, np.ndarray]]]
) -> tuple[np.ndarray, np.ndarray]:
    Vf = _rotv(inp.V, inp.thf)
    pts, nrm = [], []
    for side in SIDES:
        for s, (p, q) in zip(j.segs[side], segs[side], strict=True):
            _, nn, _ = _edge_frame(Vf, s.edge)
            pts += [p, q]
            nrm += [nn, nn]
    return np.array(pts), np.array(nrm)


def _eps_final(inp: _In, j: _Jaws, lam: float) -> float:
    """Min along-edge distance of every endpoint of J(lam) to the ends of its edge, minus eps.

    Uses the along-edge coordinates of the snapped endpoints (exact at a vertex) moved by lam.
    """
    m = math.inf
    for side in SIDES:
        for s, t in zip(j.segs[side], j.tips[side], strict=True):
            direction = 1.0 if s.s_q > s.s_p else -1.0
            sp = s.s_p + (direction * lam if t[0] else 0.0)
            sq = s.s_q - (direction * lam if t[1] else 0.0)
            for sw in (sp, sq):
                m = min(m, sw, s.length_edge - sw)
    return m - inp.eps


def _length(inp: _In, j: _Jaws, lam: float) -> tuple[bool, dict[str, float], str | None]:
    ok = True
    bounds: dict[str, float] = {}
    worst: tuple[float, str] | None = None
    for side in SIDES:
        for s, t in zip(j.segs[side], j.tips[side], strict=True):
            L = float(np.hypot(*(s.q - s.p)))
            ns = int(t[0]) + int(t[1])
            if ns:
                bounds[s.label] = (L - inp.lmin) / ns
            rem = L - ns * lam
            good = rem > 0 if inp.lmin == 0 else rem >= inp.lmin
            if not good:
                ok = False
                slack = rem - inp.lmin
                if worst is None or slack < worst[0]:
                    worst = (slack, s.label)
    return ok, bounds, None if worst is None else worst[1]


# ----------------------------------------------------------------------------- driver


def _lam_codes(
    ctx: _Ctx,
    j: _Jaws,
    lam: float,
    thetas: np.ndarray,
    t_off: tuple[np.ndarray, np.ndarray],
    fc_length_only: bool,
) -> tuple[set[str], str | None, dict[str, Any]]:
    """Codes of J(lambda) that depend on the tips (the rest are inputs-identical, cached)."""
    inp = ctx.inp
    segs = _lambda_segments(j, lam)
    codes: set[str] = set()
    ok_len, _, worst = _length(inp, j, lam)
    if not ok_len:
        codes.add("LENGTH")
    pts, nrm = _fc_inputs(inp, j, segs)
    fc = _form_closure(pts, nrm, ctx.rho, ctx.tol)
    if not fc["ok"]:
        codes.add("FORM_CLOSURE")
    detail: dict[str, Any] = {"form_closure": fc}
    if fc_length_only or not ok_len:
        return codes, worst, detail
    if _eps_final(inp, j, lam) < 0:
        codes.add("EPS_FINAL")
    jaws = {s: _jaw_polygon(segs[s], j.plates[s], s) for s in SIDES}
    for side, used in (("right", ctx.A), ("left", ctx.Ap)):
        segl = [
            _Seg(side, s.label, s.edge, p, q, (0.0, 0.0), 0.0, 0.0, 0.0)
            for s, (p, q) in zip(j.segs[side], segs[side], strict=True)
        ]
        ident = _identify(inp, jaws[side], segl, side, ctx.tol)
        if (
            "point" not in ident
            or float(np.hypot(*(np.array(ident["point"]) - used))) > ctx.tol.tol_on_edge
        ):
            codes.add("CONTACT_MISMATCH")
    tr = _trajectory(ctx, jaws, thetas, t_off)
    if not tr["ok"]:
        codes.add("TRAJ_COLLISION")
    return codes, worst, detail


def _lambda_search(
    ctx: _Ctx,
    j: _Jaws,
    thetas: np.ndarray,
    t_off: tuple[np.ndarray, np.ndarray],
    fc_length_only: bool,
    lambda_grid: int,
) -> dict[str, Any]:
    _, bounds, _ = _length(ctx.inp, j, 0.0)
    if not bounds:
        return {"lambda": None, "binding": None, "length_bounds": bounds, "reason": "no tips"}
    lam_len = min(bounds.values())
    hi_end = lam_len * (1.0 + 1e-3) + 1e-3
    lo = 0.0
    bad: float | None = None
    for lam in np.linspace(0.0, hi_end, lambda_grid + 1)[1:]:
        codes, _, _ = _lam_codes(ctx, j, float(lam), thetas, t_off, fc_length_only)
        if codes:
            bad = float(lam)
            break
        lo = float(lam)
    assert bad is not None, "LENGTH must fail beyond lambda_len"
    hi = bad
    while hi - lo > ctx.tol.tau_lambda:
        mid = 0.5 * (lo + hi)
        codes, _, _ = _lam_codes(ctx, j, mid, thetas, t_off, fc_length_only)
        if codes:
            hi = mid
        else:
            lo = mid
    codes, worst, _ = _lam_codes(ctx, j, hi, thetas, t_off, fc_length_only)
    if "LENGTH" in codes:
        binding = f"LENGTH({worst})"
    elif codes == {"FORM_CLOSURE"}:
        binding = "FORM_CLOSURE"
    else:
        binding = "+".join(sorted(codes))
    return {
        "lambda": 0.5 * (lo + hi),
        "binding": binding,
        "length_bounds": bounds,
        "codes_above": sorted(codes),
    }


def _relative_tol(tol: Tolerances, V: np.ndarray) -> Tolerances:
    """The mechanics lengths for this part (issue 10 item 5, docs/errata.md 10.5): lengths x s,
    the area convex_tol x s^2, s = max_j |v_j| / reference_length (written out here, not
    ``Tolerances.for_part``); absolute tolerances (relative_lengths False) are kept."""
    if not tol.relative_lengths:
        return tol
    rho = float(np.max(np.linalg.norm(np.asarray(V, dtype=float), axis=1))) if len(V) else 0.0
    if not (math.isfinite(rho) and rho > 0):
        return dataclasses.replace(tol, relative_lengths=False)
    s = rho / tol.reference_length
    lengths = ("tol_on_edge", "tau_id", "tol_pen", "tau_lambda", "min_segment_length", "origin_tol")
    changes: dict[str, Any] = {k: getattr(tol, k) * s for k in lengths}
    changes["convex_tol"] = tol.convex_tol * s**2
    return dataclasses.replace(tol, relative_lengths=False, **changes)


def reference_check(
    design: Design | Mapping[str, Any] | str | bytes,
    *,
    dtheta_deg: float = 0.05,
    mu_grid: int = 3,
    cone_samples: int = 9,
    kappa_samples: int = 5,
    lambda_search: bool = True,
    lambda_grid: int = 8,
    recheck_jmin: bool = True,
    lambda_probe: Sequence[float] = (),
    tol: Tolerances = DEFAULT_TOL,
) -> dict[str, Any]:
    """Brute-force Problem (1) (and lambda_max of Problem (2)) of MECHANICS.md.

    Parameters
    ----------
    design : a parsed Design, a design mapping or JSON text.
    dtheta_deg : theta sampling step, degrees (0.01 for acceptance runs).
    mu_grid : points per friction interval (corners plus ``mu_grid - 2`` interior points).
    cone_samples : force directions across the pushing friction cone (edges included).
    kappa_samples : jaw speed ratios sampled for the table slip sign.
    lambda_search : also compute lambda_max (or the FC+length diagnostic).
    lambda_grid : lambda scan points before bisection.
    recheck_jmin : re-run the reference on J_min as a standalone design.
    lambda_probe : lambdas at which J(lambda) of this design's class (A, A' and plates fixed)
        is checked by brute force; ``out["lambda_probe"]`` = [{"lambda", "codes"}] where codes
        are the failing tip-dependent conditions (LENGTH, FORM_CLOSURE, EPS_FINAL,
        TRAJ_COLLISION, CONTACT_MISMATCH) on top of the lambda-independent failures.

    Returns
    -------
    dict with the MECHANICS.md §11 keys: admissible, failures, validation, contacts, plates,
    pushing, initiation, toppling, trajectory, form_closure, eps_final_margin, length,
    lambda_max, lambda, fail_theta_deg.
    """
    inp = _load(design)
    tol = _relative_tol(tol, inp.V)
    out: dict[str, Any] = {
        "vertex_clearance": inp.eps,
        "admissible": False,
        "failures": [],
        "lambda_max": None,
        "fail_theta_deg": None,
    }
    codes = _validate_part(inp, tol)

    def done(cs: Sequence[str]) -> dict[str, Any]:
        out["failures"] = sorted(set(cs))
        out["admissible"] = not out["failures"]
        return out

    out["validation"] = {"errors": list(codes)}
    if codes:
        return done(codes)
    segs, c2, errs = _assign(inp, tol)
    codes += c2
    out["validation"]["errors"] += errs
    out["validation"]["segments"] = [
        {
            "label": s.label,
            "edge": s.edge + 1,
            "snap_mm": list(s.snap),
            "p": s.p.tolist(),
            "q": s.q.tolist(),
        }
        for side in SIDES
        for s in segs[side]
    ]
    if not segs["right"] or not segs["left"]:
        codes.append("INPUT_SEGMENT")
    if codes:
        return done(codes)
    plates = {}
    for side in SIDES:
        plates[side], pc = _resolve_plate(inp, side)
        codes += pc
    out["plates"] = plates
    segpairs = {side: [(s.p, s.q) for s in segs[side]] for side in SIDES}
    jaws = {side: _jaw_polygon(segpairs[side], plates[side], side) for side in SIDES}
    # contacts (§1.7, §2.5)
    ident = {side: _identify(inp, jaws[side], segs[side], side, tol) for side in SIDES}
    used: dict[str, np.ndarray | None] = {}
    stop = False
    for side in SIDES:
        decl = inp.declared[side]
        idp = ident[side].get("point")
        if decl is not None:
            own = [
                w
                for w in _endpoint_groups(segs[side], tol)
                if np.hypot(*(w - decl)) <= tol.tol_on_edge
            ]
            other = [
                w
                for w in _endpoint_groups(segs["left" if side == "right" else "right"], tol)
                if np.hypot(*(w - decl)) <= tol.tol_on_edge
            ]
            if idp is None:
                codes.append("INPUT_CONTACT_AMBIGUOUS")  # no stop: the contact is declared
            elif np.hypot(*(np.array(idp) - decl)) > tol.tol_on_edge:
                codes.append("CONTACT_MISMATCH")
            if own:
                used[side] = own[0]
            else:
                codes.append("WRONG_SIDE" if other else "INPUT_CONTACT")
                stop = True
        else:
            if idp is None:
                codes.append("INPUT_CONTACT_AMBIGUOUS")
                stop = True
            else:
                used[side] = np.array(idp)
    out["contacts"] = {
        "used": {
            "toppling": None if used.get("right") is None else used["right"].tolist(),
            "pushing": None if used.get("left") is None else used["left"].tolist(),
        },
        "identified": {
            "toppling": ident["right"].get("point", {"reason": ident["right"].get("reason")}),
            "pushing": ident["left"].get("point", {"reason": ident["left"].get("reason")}),
        },
        "lead_mm": {
            "toppling": ident["right"].get("lead_mm"),
            "pushing": ident["left"].get("lead_mm"),
        },
        "declared": None
        if inp.declared["right"] is None and inp.declared["left"] is None
        else {
            "toppling": None if inp.declared["right"] is None else inp.declared["right"].tolist(),
            "pushing": None if inp.declared["left"] is None else inp.declared["left"].tolist(),
        },
        "gaps": {"toppling": ident["right"]["gaps"], "pushing": ident["left"]["gaps"]},
    }
    if stop:
        return done(codes)
    A, Ap = used["right"], used["left"]
    assert A is not None and Ap is not None
    rho = float(np.max(np.hypot(inp.V[:, 0], inp.V[:, 1])))
    ctx = _Ctx(inp, A, Ap, rho, tol, mu_grid, kappa_samples)
    tips = {
        side: [
            (
                bool(np.hypot(*(s.p - (A if side == "right" else Ap))) > tol.tol_on_edge),
                bool(np.hypot(*(s.q - (A if side == "right" else Ap))) > tol.tol_on_edge),
            )
            for s in segs[side]
        ]
        for side in SIDES
    }
    jw = _Jaws(segs, tips, plates)
    # fixturing at theta_f
    segs0 = _lambda_segments(jw, 0.0)
    epsm = _eps_final(inp, jw, 0.0)
    out["eps_final_margin"] = epsm
    if epsm < 0:
        codes.append("EPS_FINAL")
    pts, nrm = _fc_inputs(inp, jw, segs0)
    fc = _form_closure(pts, nrm, rho, tol)
    out["form_closure"] = fc
    if not fc["ok"]:
        codes.append("FORM_CLOSURE")
    ok_len, bounds, _ = _length(inp, jw, 0.0)
    out["length"] = {"ok": ok_len, "bounds": bounds}
    if not ok_len:
        codes.append("LENGTH")
    # pushing, initiation, toppling. Convention (spec silent, shared with core.mechanics.admissibility):
    # with a contact lost at theta = 0 pushing and initiation are not evaluated; with a contact
    # lost anywhere the trajectory is not evaluated (t_X undefined); CONTACT_LOST is reported.
    e0 = _contact_edges(ctx, 0.0)
    out["pushing"] = out["initiation"] = out["trajectory"] = None
    if e0[0] is not None and e0[1] is not None:
        push = _pushing(ctx, cone_samples)
        out["pushing"] = push
        codes += push["fail_codes"]
        ini = _initiation(ctx)
        out["initiation"] = ini
        if not ini["ok"]:
            codes.append("INIT_AMBIGUOUS")
    top = _toppling(ctx, dtheta_deg)
    out["toppling"] = top
    codes += list(top["intervals"])
    # trajectory
    thetas = _theta_grid(inp.thf, dtheta_deg)
    t_off = _t_offsets(ctx, thetas)
    tr = None
    xf = {side: plates[side]["x_front"] for side in SIDES}
    crossing = any(
        (w[0] > xf["right"] if side == "right" else w[0] < xf["left"])
        for side in SIDES
        for sg in segs[side]
        for w in (sg.p, sg.q)
    )  # a module crossing the plate front: J_X undefined (INPUT_PLATE already reported)
    if "CONTACT_LOST" not in top["intervals"] and not crossing:
        tr = _trajectory(ctx, jaws, thetas, t_off)
        out["trajectory"] = tr
        if not tr["ok"]:
            codes.append("TRAJ_COLLISION")
    fts = [top["fail_theta_deg"]] + ([tr["fail_theta_deg"]] if tr is not None else [])
    fts = [x for x in fts if x is not None]
    out["fail_theta_deg"] = min(fts) if fts else None
    done(codes)
    if lambda_probe:
        out["lambda_probe"] = [
            {
                "lambda": float(lam),
                "codes": sorted(
                    _lam_codes(ctx, jw, float(lam), thetas, t_off, fc_length_only=False)[0]
                ),
            }
            for lam in lambda_probe
        ]
    if lambda_search:
        ls = _lambda_search(
            ctx, jw, thetas, t_off, fc_length_only=not out["admissible"], lambda_grid=lambda_grid
        )
        lam_info: dict[str, Any] = {
            "length_bounds": ls["length_bounds"],
            "codes_above": ls.get("codes_above"),
        }
        if out["admissible"]:
            out["lambda_max"] = ls["lambda"]
            lam_info["binding"] = ls["binding"]
            lam_info["fc_length_diagnostic"] = None
            if recheck_jmin and ls["lambda"] is not None:
                jmin = _lambda_segments(jw, ls["lambda"] - tol.tau_lambda)
                doc = {
                    "part": {
                        "vertices": inp.V.tolist(),
                        "com": inp.com.tolist(),
                        "theta_f_deg": math.degrees(inp.thf),
                        "mu_gripper": list(inp.mug),
                        "mu_surface": list(inp.mus),
                        "vertex_clearance": inp.eps,
                    },
                    "jaws": {
                        side: {
                            "segments": [[p.tolist(), q.tolist()] for p, q in jmin[side]],
                            "plate": plates[side],
                        }
                        for side in SIDES
                    },
                    "min_contact_length": inp.lmin,
                }
                rc = reference_check(
                    doc,
                    dtheta_deg=dtheta_deg,
                    mu_grid=mu_grid,
                    cone_samples=cone_samples,
                    kappa_samples=kappa_samples,
                    lambda_search=False,
                    tol=tol,
                )
                same = rc["admissible"] and all(
                    np.hypot(*(np.array(rc["contacts"]["used"][k]) - v)) <= tol.tol_on_edge
                    for k, v in (("toppling", A), ("pushing", Ap))
                )
                lam_info["j_min"] = jmin_doc = {
                    side: [[p.tolist(), q.tolist()] for p, q in jmin[side]] for side in SIDES
                }
                del jmin_doc
                lam_info["j_min_recheck"] = {
                    "admissible": rc["admissible"],
                    "failures": rc["failures"],
                    "same_contacts": bool(same),
                }
        else:
            lam_info["binding"] = None
            lam_info["fc_length_diagnostic"] = ls["lambda"]
            lam_info["fc_length_binding"] = ls["binding"]
        out["lambda"] = lam_info
    return out


def _main(argv: list[str]) -> int:  # pragma: no cover - manual tool
    step = float(argv[2]) if len(argv) > 2 else 0.05
    with open(argv[1]) as fh:
        doc = json.load(fh)
    res = reference_check(doc, dtheta_deg=step)
    res["toppling"].pop("contact_edges", None) if "toppling" in res else None
    print(json.dumps(res, indent=1, default=float))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_main(sys.argv))
