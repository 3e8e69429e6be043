"""Form closure of the final grasp and the EPS_FINAL clearance (MECHANICS.md §9).

At theta_f the part is held by frictionless point contacts at every segment
endpoint (after the lambda-shrink of §10), each pushing along the inward normal
of its part edge. Column k of the wrench matrix is

    m_k = (n_x, n_z, (p_k x n_k) / rho),

moments about the pivot P (any reference point gives the same verdict), scaled by
rho = max_j |v_j| so that the three rows are commensurate. Form closure holds iff
rank M = 3 and some w > 0 has M w = 0 (the paper's test). Two robust measures:

* ``lp_t`` = t* = max t  s.t.  M w = 0, sum w = 1, w >= t  (HiGHS LP). Reported
  as max(t*, 0): when no w >= 0 balances (0 outside conv M) the value is 0 and
  the sign information is carried by ``margin``.
* ``margin`` = Ferrari–Canny epsilon = signed distance from 0 to the boundary of
  conv(columns): positive = radius of the largest ball about 0 inside the hull,
  negative = -(distance from 0 to the hull) when 0 is outside, 0 on the boundary.
  A flat (rank < 3) hull has no interior, so its epsilon is <= 0.

FC  <=>  rank 3 (relative SVD tolerance ``tol.fc_rank_tol``)
         and t* > ``tol.fc_lp_t`` and epsilon > ``tol.fc_eps``.

Examples
--------
A square held on all four sides at the edge midpoints and at the corners
(two contacts per side) is in form closure:

>>> import numpy as np
>>> pts = np.array([[1, -.5], [1, .5], [-.5, 1], [.5, 1], [-1, .5], [-1, -.5], [.5, -1], [-.5, -1]])
>>> nrm = np.repeat(np.array([[-1.0, 0], [0, -1], [1, 0], [0, 1]]), 2, axis=0)
>>> form_closure(pts, nrm, rho=1.5).ok
True
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from core.errors import GeometryError
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D

__all__ = [
    "EpsFinalResult",
    "FormClosureResult",
    "eps_final",
    "ferrari_canny",
    "form_closure",
    "lp_t",
    "wrench_matrix",
]


@dataclass(frozen=True, slots=True)
class FormClosureResult:
    """Verdict and margins of the form-closure test (MECHANICS.md §9).

    Attributes
    ----------
    ok : bool
        rank 3 and lp_t > tol.fc_lp_t and margin > tol.fc_eps.
    rank : int
        Numerical rank of the 3 x m wrench matrix.
    lp_t : float
        max(t*, 0) of the LP, dimensionless; <= 1/m.
    margin : float
        Ferrari–Canny epsilon, dimensionless (wrench units of §9).
    """

    ok: bool
    rank: int
    lp_t: float
    margin: float

    def to_dict(self) -> dict[str, object]:
        """``{"ok", "rank", "lp_t", "margin"}`` as in MECHANICS.md §11."""
        return {"ok": self.ok, "rank": self.rank, "lp_t": self.lp_t, "margin": self.margin}


@dataclass(frozen=True, slots=True)
class EpsFinalResult:
    """EPS_FINAL (MECHANICS.md §9): endpoint clearance from the ends of its edge.

    Attributes
    ----------
    ok : bool
        Every endpoint is at least eps (along the edge) from both edge ends.
    margin : float
        mm; min over endpoints of the along-edge distance to the nearer edge end,
        minus eps (the §11 convention "eps margins = min distance - eps").
    distances : (m,) float, mm
        Per endpoint, the along-edge distance to the nearer end of its edge.
    """

    ok: bool
    margin: float
    distances: Array


def _check_contacts(points: Points2D, normals: Points2D, rho: float) -> tuple[Array, Array]:
    p = np.asarray(points, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise GeometryError(f"contact points must have shape (m, 2), got {p.shape}")
    if n.shape != p.shape:
        raise GeometryError(f"normals must have shape {p.shape}, got {n.shape}")
    if not (np.isfinite(p).all() and np.isfinite(n).all()):
        raise GeometryError("contact points and normals must be finite")
    if not (math.isfinite(rho) and rho > 0.0):
        raise GeometryError(f"rho must be a positive finite length, got {rho!r}")
    return p, n


def wrench_matrix(points: Points2D, normals: Points2D, rho: float) -> Array:
    """Wrench matrix M of MECHANICS.md §9.

    Parameters
    ----------
    points : (m, 2) float, mm
        Contact points in W relative to the pivot P.
    normals : (m, 2) float
        Unit inward part normals (direction of the force on the part).
    rho : float, mm
        Moment scale, max_j |v_j|.

    Returns
    -------
    (3, m) float
        Columns (n_x, n_z, (p x n)/rho).
    """
    p, n = _check_contacts(points, normals, rho)
    torque = (p[:, 0] * n[:, 1] - p[:, 1] * n[:, 0]) / rho
    return np.vstack([n[:, 0], n[:, 1], torque])


def _lp_t_highs(m: Array) -> float:
    """max(t*, 0) of max t s.t. M w = 0, sum w = 1, w >= t (HiGHS via scipy)."""
    k = m.shape[1]
    c = np.zeros(k + 1)
    c[-1] = -1.0
    a_eq = np.zeros((4, k + 1))
    a_eq[:3, :k] = m
    a_eq[3, :k] = 1.0
    b_eq = np.array([0.0, 0.0, 0.0, 1.0])
    a_ub = np.hstack([-np.eye(k), np.ones((k, 1))])
    b_ub = np.zeros(k)
    bounds = [(0.0, None)] * (k + 1)  # t >= 0 (the reported value is max(t*, 0)), w >= t
    res = linprog(c, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status == 2:  # infeasible: 0 is not in conv(columns)
        return 0.0
    if res.status != 0:
        raise GeometryError(f"form-closure LP failed: {res.message}")
    return float(max(-res.fun, 0.0))


def _lp_t_bases(m: Array, tol: Tolerances) -> float | None:
    """Exact LP value by enumerating the bases that contain t (small m only).

    With w = t 1 + y, y >= 0 the LP reads max t s.t. M y + t M 1 = 0,
    1'y + m t = 1. Its feasible set contains no line, so an optimum with t* > 0
    sits at a vertex whose support is t plus at most three y's: solve the 4 x 4
    system of every (t, y_a, y_b, y_c) basis and keep the best feasible one.
    Returns None when the constraint matrix is rank deficient (caller falls
    back to HiGHS).
    """
    k = m.shape[1]
    a = np.vstack([m, np.ones(k)])  # (4, k) columns of y
    a_t = np.append(m.sum(axis=1), float(k))  # column of t
    if np.linalg.matrix_rank(np.column_stack([a, a_t]), tol=tol.fc_rank_tol) < 4:
        return None
    idx = _triples(k)
    basis = np.empty((len(idx), 4, 4))
    basis[:, :, 0] = a_t
    basis[:, :, 1:] = np.transpose(a[:, idx], (1, 0, 2))
    det = np.linalg.det(basis)
    keep = np.abs(det) > tol.fc_rank_tol
    if not keep.any():
        return 0.0
    rhs = np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0]), (int(keep.sum()), 4))
    sol = np.linalg.solve(basis[keep], rhs[..., None])[..., 0]
    feasible = np.all(sol[:, 1:] >= -tol.fc_rank_tol, axis=1)
    if not feasible.any():
        return 0.0
    return float(max(sol[feasible, 0].max(), 0.0))


_TRIPLES: dict[int, NDArray[np.intp]] = {}


def _triples(k: int) -> NDArray[np.intp]:
    if k not in _TRIPLES:
        _TRIPLES[k] = np.array(list(itertools.combinations(range(k), 3)), dtype=np.intp)
    return _TRIPLES[k]


def lp_t(m: Array, tol: Tolerances = DEFAULT_TOL) -> float:
    """LP margin t* of MECHANICS.md §9, reported as max(t*, 0).

    Parameters
    ----------
    m : (3, k) float
        Wrench matrix.

    Returns
    -------
    float
        max t s.t. M w = 0, sum w = 1, w >= t, clipped at 0 (0 also when no
        w >= 0 balances). Exact basis enumeration for k <= 16, HiGHS beyond
        (and as a fall-back for rank-deficient M).
    """
    if 3 <= m.shape[1] <= _MAX_ENUM:
        value = _lp_t_bases(m, tol)
        if value is not None:
            if tol.strict:  # self-check of the enumeration against HiGHS
                ref = _lp_t_highs(m)
                if abs(ref - value) > 1e3 * tol.fc_lp_t:
                    raise GeometryError(f"LP self-check failed: bases {value!r} vs HiGHS {ref!r}")
            return value
    return _lp_t_highs(m)


_MAX_ENUM = 16


def _dist_point_segment(o: Array, a: Array, b: Array) -> float:
    ab = b - a
    den = float(ab @ ab)
    s = 0.0 if den == 0.0 else float(np.clip((o - a) @ ab / den, 0.0, 1.0))
    return float(np.linalg.norm(a + s * ab - o))


def _dist_origin_triangles(tri: Array) -> float:
    """Min distance from 0 to a batch of triangles (k, 3, 3) in R^3 (exact)."""
    best = math.inf
    o = np.zeros(3)
    for a, b, c in tri:
        nrm = np.cross(b - a, c - a)
        nn = float(nrm @ nrm)
        if nn > 0.0:
            # barycentric coordinates of the projection of 0 onto the plane
            proj = -float(a @ nrm) / nn * nrm
            v0, v1, v2 = b - a, c - a, proj - a
            d00, d01, d11 = v0 @ v0, v0 @ v1, v1 @ v1
            d20, d21 = v2 @ v0, v2 @ v1
            den = d00 * d11 - d01 * d01
            if den > 0.0:
                bv = (d11 * d20 - d01 * d21) / den
                bw = (d00 * d21 - d01 * d20) / den
                if bv >= 0.0 and bw >= 0.0 and bv + bw <= 1.0:
                    best = min(best, float(np.linalg.norm(proj)))
                    continue
        best = min(
            best,
            _dist_point_segment(o, a, b),
            _dist_point_segment(o, b, c),
            _dist_point_segment(o, c, a),
        )
    return best


def ferrari_canny(columns: Array, tol: Tolerances = DEFAULT_TOL) -> float:
    """Signed distance from 0 to the boundary of conv(columns) (MECHANICS.md §9).

    Parameters
    ----------
    columns : (3, m) float
        Wrench matrix M.
    tol : Tolerances
        ``fc_rank_tol`` decides whether the hull is flat (affine rank < 3).

    Returns
    -------
    float
        > 0: radius of the largest ball about 0 inside the hull; < 0: minus the
        distance from 0 to the hull; 0: 0 on the boundary (or inside a flat hull).
    """
    pts = np.asarray(columns, dtype=np.float64).T
    centre = pts.mean(axis=0)
    centred = pts - centre
    scale = max(float(np.max(np.abs(pts))), 1.0)
    sv = np.linalg.svd(centred, compute_uv=False) if len(pts) > 1 else np.zeros(1)
    affine_rank = int(np.sum(sv > tol.fc_rank_tol * scale))
    if affine_rank == 3:
        try:
            hull = ConvexHull(pts)
        except QhullError:  # pragma: no cover - rank test above makes this rare
            affine_rank = 2
        else:
            offsets = hull.equations[:, 3]  # n . x + offset <= 0 inside, |n| = 1
            if (offsets < 0.0).all():
                return float(np.min(-offsets))
            return 0.0 - _dist_origin_triangles(pts[hull.simplices])
    # flat hull: no interior, epsilon = -dist(0, hull) (0 if 0 lies in it)
    _, _, vt = np.linalg.svd(centred)
    basis = vt[:affine_rank]  # orthonormal basis of the affine span
    o_loc = (-centre) @ basis.T  # origin in span coordinates
    h = float(np.linalg.norm(-centre - o_loc @ basis))  # out-of-span distance
    loc = centred @ basis.T
    if affine_rank == 0:
        d_in = float(np.linalg.norm(o_loc)) if o_loc.size else 0.0
    elif affine_rank == 1:
        lo, hi = float(loc.min()), float(loc.max())
        x = float(o_loc[0])
        d_in = max(lo - x, x - hi, 0.0)
    else:
        hull2 = ConvexHull(loc)
        off = hull2.equations[:, 2]
        vals = hull2.equations[:, :2] @ o_loc + off
        if np.all(vals <= 0.0):
            d_in = 0.0
        else:
            d_in = min(_dist_point_segment(o_loc, loc[i], loc[j]) for i, j in hull2.simplices)
    return 0.0 - math.hypot(h, d_in)


def form_closure(
    points: Points2D, normals: Points2D, rho: float, tol: Tolerances = DEFAULT_TOL
) -> FormClosureResult:
    """Form-closure test of frictionless jaw contacts at theta_f (MECHANICS.md §9).

    Parameters
    ----------
    points : (m, 2) float, mm
        Contact points (segment endpoints) in W relative to the pivot P.
    normals : (m, 2) float
        Unit inward part normals n_i(theta_f) of the edges they lie on.
    rho : float, mm
        max_j |v_j| of the part (moment scale).
    tol : Tolerances
        ``fc_rank_tol``, ``fc_lp_t``, ``fc_eps``.

    Returns
    -------
    FormClosureResult
    """
    m = wrench_matrix(points, normals, rho)
    if m.shape[1] == 0:
        return FormClosureResult(ok=False, rank=0, lp_t=0.0, margin=-math.inf)
    sv = np.linalg.svd(m, compute_uv=False)
    rank = int(np.sum(sv > tol.fc_rank_tol * max(float(sv[0]), 1.0)))
    t_star = lp_t(m, tol)
    margin = ferrari_canny(m, tol)
    ok = rank == 3 and t_star > tol.fc_lp_t and margin > tol.fc_eps
    return FormClosureResult(ok=ok, rank=rank, lp_t=t_star, margin=margin)


def eps_final(
    points: Points2D, edge_starts: Points2D, edge_ends: Points2D, eps: float
) -> EpsFinalResult:
    """EPS_FINAL (MECHANICS.md §9): along-edge clearance of every endpoint.

    Parameters
    ----------
    points : (m, 2) float, mm
        Segment endpoints in W at theta_f (snapped onto their edges).
    edge_starts, edge_ends : (m, 2) float, mm
        Final-pose vertices v_i, v_{i+1} of the edge each endpoint lies on.
    eps : float, mm
        Vertex clearance.

    Returns
    -------
    EpsFinalResult
        ``ok`` iff every distance >= eps; ``margin`` = min distance - eps.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    a = np.asarray(edge_starts, dtype=np.float64).reshape(-1, 2)
    b = np.asarray(edge_ends, dtype=np.float64).reshape(-1, 2)
    if not (p.shape == a.shape == b.shape):
        raise GeometryError(f"shape mismatch: points {p.shape}, edges {a.shape}/{b.shape}")
    ab = b - a
    length = np.linalg.norm(ab, axis=1)
    if (length <= 0.0).any():
        raise GeometryError("degenerate edge in eps_final")
    s = np.clip(np.einsum("ij,ij->i", p - a, ab) / length, 0.0, length)
    dist = np.minimum(s, length - s)
    dist.setflags(write=False)
    if len(dist) == 0:
        return EpsFinalResult(ok=True, margin=math.inf, distances=dist)
    margin = float(dist.min()) - eps
    return EpsFinalResult(ok=bool((dist >= eps).all()), margin=margin, distances=dist)
