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

Computation (docs/mechanics.md B1): for 4..16 contacts all three come from one
batch of column-triple normals (support values give epsilon, a ray shot gives t*,
a deep interior certifies the rank); SVD, basis enumeration, HiGHS and Qhull only
run where that cannot decide, and under ``tol.strict`` as cross-checks.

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

import math
from dataclasses import dataclass

import numpy as np

from core.errors import GeometryError
from core.mechanics._wrench_hull import (
    MAX_ENUM,
    WrenchTerms,
    closure_deep,
    fast_ranks,
    fc_check,
    ferrari_canny_qhull,
    ferrari_canny_terms,
    lp_check,
    lp_rank4,
    lp_t_highs,
    lp_value,
    rank_svd,
    with_sum,
    wrench_scale,
)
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


_ONES2 = np.ones(2)


def _wrench_columns(points: Points2D, normals: Points2D, rho: float) -> Array:
    """(3, m + 1): the wrench matrix M of :func:`wrench_matrix` and, last, s = M 1."""
    p, n = _check_contacts(points, normals, rho)
    k = p.shape[0]
    me = np.empty((3, k + 1))
    me[:2, :k] = n.T
    pn = p * n[:, ::-1]  # (p_x n_z, p_z n_x)
    torque = me[2, :k]
    np.subtract(pn[:, 0], pn[:, 1], out=torque)
    torque /= rho
    np.sum(me[:, :k], axis=1, out=me[:, k])
    return me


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
    return np.ascontiguousarray(_wrench_columns(points, normals, rho)[:, :-1])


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
    m = np.asarray(m, dtype=np.float64)
    if 3 <= m.shape[1] <= MAX_ENUM:
        terms = WrenchTerms(with_sum(m))
        sure = fast_ranks(terms, wrench_scale(terms), tol)[2]
        return lp_value(terms, lp_rank4(terms, sure, tol), tol)
    return lp_t_highs(m)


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

    Notes
    -----
    For 4 <= m <= 16 columns of a clearly full-dimensional hull, epsilon comes from the
    support values in the directions of all column-triple normals (batched numpy); Qhull
    decides everything else (flat hulls, undecidable thin triples, 0 within 1e-8 of the
    boundary, m > 16).
    """
    m = np.asarray(columns, dtype=np.float64)
    if m.ndim == 2 and m.shape[0] == 3 and 4 <= m.shape[1] <= MAX_ENUM:
        terms = WrenchTerms(with_sum(m))
        scale = wrench_scale(terms)
        affine3 = fast_ranks(terms, scale, tol)[1]
        return ferrari_canny_terms(terms, scale, affine3, tol)
    return ferrari_canny_qhull(m, tol)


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

    Notes
    -----
    For 4 <= m <= 16 contacts with 0 deep inside the wrench hull (the usual grasp), one batch
    of per-triple normals gives epsilon, t* (a ray shot) and certifies rank 3
    (:func:`closure_deep`). Otherwise the rank comes from cheap bounds or the SVD, t* from
    the basis enumeration or HiGHS, epsilon from the triple planes or Qhull
    (docs/mechanics.md B1).
    """
    me = _wrench_columns(points, normals, rho)
    k = me.shape[1] - 1
    if k == 0:
        return FormClosureResult(ok=False, rank=0, lp_t=0.0, margin=-math.inf)
    m = me[:, :k]
    if 3 <= k <= MAX_ENUM:
        terms = WrenchTerms(me)
        scale = wrench_scale(terms)
        deep = closure_deep(terms, scale) if k >= 4 else None
        if deep is not None:
            margin = fc_check(m, deep[0], tol)
            t_star = lp_check(m, deep[1], tol)
            rank = 3
        else:
            rank3, affine3, lp4 = fast_ranks(terms, scale, tol)
            rank = 3 if rank3 else rank_svd(m, tol)
            t_star = lp_value(terms, lp_rank4(terms, lp4, tol), tol)
            margin = ferrari_canny_terms(terms, scale, affine3, tol)
    else:
        rank = rank_svd(m, tol)
        t_star = lp_t(m, tol)
        margin = ferrari_canny(m, tol)
    ok = rank == 3 and t_star > tol.fc_lp_t and margin > tol.fc_eps
    return FormClosureResult(ok=ok, rank=rank, lp_t=t_star, margin=margin)


def _rows2(x: Points2D) -> Array:
    """float64 (m, 2) view of x (``reshape(-1, 2)`` only when it is not already (m, 2))."""
    arr = np.asarray(x, dtype=np.float64)
    return arr if arr.ndim == 2 and arr.shape[1] == 2 else arr.reshape(-1, 2)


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
    p, a, b = _rows2(points), _rows2(edge_starts), _rows2(edge_ends)
    if not (p.shape == a.shape == b.shape):
        raise GeometryError(f"shape mismatch: points {p.shape}, edges {a.shape}/{b.shape}")
    ab = b - a
    length = np.hypot(ab[:, 0], ab[:, 1])
    if (length <= 0.0).any():
        raise GeometryError("degenerate edge in eps_final")
    s = ((p - a) * ab) @ _ONES2 / length  # along-edge abscissa
    # min(clamp(s, 0, L), L - clamp(s, 0, L)) == max(min(s, L - s), 0)
    dist = np.maximum(np.minimum(s, length - s), 0.0)
    dist.setflags(write=False)
    if len(dist) == 0:
        return EpsFinalResult(ok=True, margin=math.inf, distances=dist)
    d_min = float(dist.min())
    return EpsFinalResult(ok=d_min >= eps, margin=d_min - eps, distances=dist)
