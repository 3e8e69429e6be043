"""Convex hull of contact wrenches (3-D): the machinery behind ``core.mechanics.closure`` (MECHANICS.md §9).

Private module. For 4..16 wrench columns every column triple gives a plane normal (cross
products of index tables built at import); support values of the columns along those normals
give the Ferrari-Canny epsilon, a ray shot from 0 gives the LP value t*, and a deep interior
certifies the ranks. The exact fallbacks live here too: basis enumeration of the LP (Cramer's
rule), HiGHS (scipy.optimize.linprog), Qhull (scipy.spatial.ConvexHull) and the distance from
0 to hull triangles; they run where the batch cannot decide and under ``tol.strict`` as
cross-checks. Method, thresholds and figures: docs/mechanics.md B1.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from core.errors import GeometryError
from core.tolerances import Tolerances
from core.typed import Array

__all__ = [
    "MAX_ENUM",
    "WrenchTerms",
    "closure_deep",
    "fast_ranks",
    "fc_check",
    "ferrari_canny_qhull",
    "ferrari_canny_terms",
    "lp_check",
    "lp_rank4",
    "lp_t_highs",
    "lp_value",
    "rank_svd",
    "with_sum",
    "wrench_scale",
]


def with_sum(m: Array) -> Array:
    """(3, k + 1) = [M | M 1] for a (3, k) wrench matrix."""
    k = m.shape[1]
    me = np.empty((3, k + 1))
    me[:, :k] = m
    np.sum(m, axis=1, out=me[:, k])
    return me


def lp_t_highs(m: Array) -> float:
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
    from scipy.optimize import linprog  # imported where used: scipy.optimize costs ~1 s cold

    res = linprog(c, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs")
    if res.status == 2:  # infeasible: 0 is not in conv(columns)
        return 0.0
    if res.status != 0:
        raise GeometryError(f"form-closure LP failed: {res.message}")
    return float(max(-res.fun, 0.0))


# ------------------------------------------------------------------ triple terms (k <= 16)
#
# Every quantity of the fast path is a polynomial in the columns of a triple (a, b, c) of
# wrench columns: the cross products b x c, c x a, a x b, their sum n = (b - a) x (c - a)
# (normal of the plane through the three points), det[a, b, c] = n . a, and with s = M 1 the
# LP terms s . (b x c), s . (c x a), s . (a x b) and D = k det - s . n. They are computed for
# all T = C(k, 3) triples at once from one gather of [M | s] through index tables built at
# import (constants of k only; no result is cached across calls). Every numpy call costs
# ~1-2 us inside a check, so the code below is written to make few of them.

MAX_ENUM = 16
_ROLL1 = (1, 2, 0)  # rows (y, z, x) of the cross-product factors ...
_ROLL2 = (2, 0, 1)  # ... and (z, x, y)


def _gather_table(k: int) -> NDArray[np.intp]:
    """(15, 3T) indices into [M | s].ravel() (row stride k + 1), T = C(k, 3).

    Rows: U in both row rolls, V in both row rolls, W. With the triples (a, b, c) in
    lexicographic order the column blocks are U = (b | c | a), V = (c | a | b),
    W = (a | b | c), so U x V = (b x c | c x a | a x b).
    """
    tri = np.array(list(itertools.combinations(range(k), 3)), dtype=np.intp).reshape(-1, 3)
    i, j, c = tri[:, 0], tri[:, 1], tri[:, 2]
    u = np.concatenate([j, c, i])
    v = np.concatenate([c, i, j])
    w = np.concatenate([i, j, c])
    st = k + 1
    rows = [r * st + u for r in _ROLL1] + [r * st + u for r in _ROLL2]
    rows += [r * st + v for r in _ROLL1] + [r * st + v for r in _ROLL2]
    rows += [r * st + w for r in range(3)]
    return np.ascontiguousarray(np.vstack(rows), dtype=np.intp)


def _pair_table(k: int) -> NDArray[np.intp]:
    """(2, C(k, 2)) column pairs (the segments between wrench columns)."""
    pairs = np.array(list(itertools.combinations(range(k), 2)), dtype=np.intp)
    return np.ascontiguousarray(pairs.reshape(-1, 2).T)


_GATHER: dict[int, NDArray[np.intp]] = {k: _gather_table(k) for k in range(3, MAX_ENUM + 1)}
_PAIRS: dict[int, NDArray[np.intp]] = {k: _pair_table(k) for k in range(3, MAX_ENUM + 1)}

# Decision thresholds of the fast path. They are numerics, not model tolerances: whatever
# they cannot decide goes to the reference path (SVD, HiGHS, Qhull), so they never change
# a result beyond rounding.
_EPS = float(np.finfo(np.float64).eps)
_SURE = 1e3  # a rank is certain when a lower bound on sigma_min exceeds _SURE x its SVD tolerance
_NRM_WELL = 1e-3  # |n| / scale^2 below this: thin triple, plane recomputed (_thin_triples)
_BAND = 1e-11  # x scale: slivers thinner than this may be ignored; plane error budget
_DECIDE = 1e-8  # x scale: |epsilon| below this (0 near the boundary) -> Qhull decides
_CERT = 1e-6  # x scale: epsilon above this certifies every rank test (see closure_deep)


class WrenchTerms:
    """Per-triple terms of a wrench matrix with 3 <= k <= 16 columns (see the comment above).

    Attributes: me (3, k + 1) = [M | s]; m (3, k) view; k; t = C(k, 3); cross (3, 3T)
    b x c | c x a | a x b; normal (3, T) (b - a) x (c - a); w (3, 3T) a | b | c. The LP terms
    det (T,), zn (3, T) = s . (b x c | c x a | a x b), d4 (T,) = k det - s . n come from
    :meth:`lp_terms` (computed on first use within this call only).
    """

    __slots__ = ("_lp", "cross", "k", "m", "me", "normal", "t", "w")

    def __init__(self, me: Array) -> None:
        k = me.shape[1] - 1
        g = np.ravel(me)[_GATHER[k]]  # (15, 3T)
        cross = g[0:3] * g[9:12] - g[3:6] * g[6:9]
        t = cross.shape[1] // 3
        self.me = me
        self.m = me[:, :k]
        self.k = k
        self.t = t
        self.cross = cross
        self.w = g[12:15]
        self.normal = cross.reshape(3, 3, t).sum(axis=1)
        self._lp: tuple[Array, Array, Array] | None = None

    def lp_terms(self) -> tuple[Array, Array, Array]:
        """(det, zn, d4) of every triple."""
        if self._lp is None:
            t = self.t
            det = (self.w[:, :t] * self.cross[:, :t]).sum(axis=0)  # (einsum is slow cold)
            zn = (self.me[:, self.k] @ self.cross).reshape(3, t)
            self._lp = (det, zn, self.k * det - zn.sum(axis=0))
        return self._lp


def wrench_scale(terms: WrenchTerms) -> float:
    """max(1, |M|_F): the scale of the fast path's thresholds (bounds every |m_ij| and sigma_1)."""
    return max(math.sqrt(float(np.vdot(terms.m, terms.m))), 1.0)


def fast_ranks(terms: WrenchTerms, scale: float, tol: Tolerances) -> tuple[bool, bool, bool]:
    """Cheap sufficient tests: (rank M = 3, affine rank of the columns = 3, rank [M; 1'] = 4).

    Lower bounds on the smallest singular value: for PSD matrices lambda_3 >= det / (tr/2)^2
    (3 x 3) and lambda_4 >= det / (tr/3)^3 (4 x 4). By Cauchy-Binet det(M M') = sum det^2 over
    the triples, and the centred columns c_j = m_j - s/k have det[c_a, c_b, c_c] = det - (s/k) . n
    = D / k, so det(C C') = sum D^2 / k^2 and det([M; 1'][M; 1']') = k det(C C'); tr(C C') <=
    tr(M M') = |M|_F^2 = scale^2 (or less). Each True is certain for the SVD test of the
    reference path (margin _SURE; scale >= max(1, max |m_ij|, sigma_1)); False only means
    "not decided here".
    """
    thr = _SURE * tol.fc_rank_tol
    k = terms.k
    det, _, d4 = terms.lp_terms()
    tr_g = scale * scale
    det_g = float(det @ det)
    det_a = float(d4 @ d4) / k  # det([M; 1'][M; 1']') = k det(C C')
    rank3 = 2.0 * math.sqrt(det_g) / tr_g > thr * scale
    affine3 = 2.0 * math.sqrt(det_a / k) / tr_g > thr * scale
    lp4 = det_a / ((tr_g + k) / 3.0) ** 3 > thr * thr
    return rank3, affine3, lp4


def _lp_enum(terms: WrenchTerms, tol: Tolerances) -> float:
    """Exact LP value by enumerating the bases that contain t (Cramer's rule, all at once).

    With w = t 1 + y, y >= 0 the LP reads max t s.t. M y + t M 1 = 0, 1'y + k t = 1. Its
    feasible set contains no line, so an optimum with t* > 0 sits at a vertex whose support
    is t plus at most three y's. For the basis (t, y_a, y_b, y_c) the 4 x 4 determinant is
    -D and Cramer's rule gives t = det[a, b, c] / D, (y_a, y_b, y_c) = -(s . b x c,
    s . c x a, s . a x b) / D. Bases with |D| <= fc_rank_tol are singular (they enter with
    t = y = 0, harmless since the value is clipped at 0); the best feasible one
    (y >= -fc_rank_tol) gives max(t*, 0). Requires rank [M; 1'] = 4 (checked by the caller).
    """
    det, zn, d4 = terms.lp_terms()
    dsafe = np.where(np.abs(d4) > tol.fc_rank_tol, d4, np.inf)
    feasible = (zn / dsafe <= tol.fc_rank_tol).all(axis=0)  # y = -zn / D >= -tol
    return max(float(np.where(feasible, det / dsafe, 0.0).max()), 0.0)


def lp_rank4(terms: WrenchTerms, sure: bool, tol: Tolerances) -> bool:
    """rank [M | M 1; 1' | k] = 4 by the reference SVD test unless already certain."""
    if sure:
        return True
    a = np.vstack([terms.m, np.ones(terms.k)])
    a = np.column_stack([a, a.sum(axis=1)])
    return bool(np.linalg.matrix_rank(a, tol=tol.fc_rank_tol) >= 4)


def lp_check(m: Array, value: float, tol: Tolerances) -> float:
    """Under tol.strict: value against HiGHS (GeometryError if they differ)."""
    if tol.strict:
        ref = lp_t_highs(m)
        if abs(ref - value) > 1e3 * tol.fc_lp_t:
            raise GeometryError(f"LP self-check failed: fast {value!r} vs HiGHS {ref!r}")
    return value


def lp_value(terms: WrenchTerms, rank4: bool, tol: Tolerances) -> float:
    """lp_t from the triple terms (HiGHS when [M; 1'] is rank deficient); strict self-check."""
    if not rank4:
        return lp_t_highs(terms.m)
    return lp_check(terms.m, _lp_enum(terms, tol), tol)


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


def _dist_origin_hull(terms: WrenchTerms, well: NDArray[np.bool_] | None) -> float:
    """dist(0, conv(columns)) for 0 outside a full-dimensional hull (all triples at once).

    The nearest hull point lies in a facet, hence in a triangle of columns, and every such
    triangle lies in the hull: the distance is the minimum over all triangles, i.e. over the
    plane distances |det| / |n| of the triples whose projection of 0 has barycentric
    coordinates n . (b x c, c x a, a x b) / |n|^2 >= 0, and over all segments between two
    columns (they cover the triangle edges and vertices). ``well``: the triples whose plane
    is well conditioned (None: all); the others are slivers within the band of their
    longest edge.
    """
    nrm = terms.normal
    bary = (nrm[:, None, :] * terms.cross.reshape(3, 3, terms.t)).sum(axis=0)
    inside = (bary >= 0.0).all(axis=0)
    if well is not None:
        inside &= well
    best = math.inf
    if inside.any():
        det = terms.lp_terms()[0]
        nn = (nrm[:, inside] ** 2).sum(axis=0)
        best = float((np.abs(det[inside]) / np.sqrt(nn)).min())
    i, j = _PAIRS[terms.k]
    a = terms.m[:, i]
    d = terms.m[:, j] - a
    dd = (d * d).sum(axis=0)
    s = -(a * d).sum(axis=0) / np.where(dd > 0.0, dd, np.inf)
    q = a + np.minimum(np.maximum(s, 0.0), 1.0) * d
    return min(best, math.sqrt(float((q * q).sum(axis=0).min())))


def _thin_triples(terms: WrenchTerms, idx: NDArray[np.intp], scale: float) -> Array | None:
    """Accurate unit normals (3, q') of the usable thin triples ``idx``; None if undecidable.

    n = (b - a) x (c - a) is recomputed as the cross product of the two shorter rounded edge
    vectors (all pairs give the same n), relative error ~ 4e-16 / sin(largest angle) whatever
    the triangle's size. A sliver (height onto its longest edge <= _BAND * scale / 2) is
    dropped: its points lie that close to the longest edge, so the neighbouring facet planes
    through that edge support all columns within the band, and along that pencil of planes
    the support value is concave, never smaller at the sliver than at both ends. Any other
    triple must have its plane direction to within _BAND / (4 x diameter), else None.
    """
    t = terms.t
    w = terms.w
    a, b, c = w[:, idx], w[:, t + idx], w[:, 2 * t + idx]
    e1, e2, e3 = b - a, c - a, c - b
    l1 = np.sqrt((e1 * e1).sum(axis=0))
    l2 = np.sqrt((e2 * e2).sum(axis=0))
    l3 = np.sqrt((e3 * e3).sum(axis=0))
    longest = np.maximum(np.maximum(l1, l2), l3)
    n = np.where(
        l3 >= longest,
        np.cross(e1, e2, axis=0),
        np.where(l2 >= longest, np.cross(e1, e3, axis=0), np.cross(e2, e3, axis=0)),
    )
    shorter = l1 * l2 * l3 / np.where(longest > 0.0, longest, 1.0)  # product of the two shorter
    nn = np.sqrt((n * n).sum(axis=0))
    band = _BAND * scale
    sliver = nn <= 0.5 * band * longest  # also duplicate and collinear columns (n = 0)
    conditioned = 4.0 * _EPS * shorter * 2.0 * math.sqrt(3.0) * scale <= 0.25 * band * nn
    if not (sliver | conditioned).all():
        return None
    keep = ~sliver
    unit: Array = n[:, keep] / nn[keep]
    return unit


def _directions(
    terms: WrenchTerms, scale: float
) -> tuple[Array, bool, NDArray[np.bool_] | None] | None:
    """Unit triple normals (3, q) to probe the hull with; None if a thin triple is undecidable.

    Returns (units, repaired, well): the cheap normals of all triples with n != 0 (any
    direction is a valid probe), plus the recomputed normals of the usable thin triples
    (``repaired``: there are some); ``well``: the triples that are not thin (None: all).
    """
    nrm = terms.normal
    nn = (nrm * nrm).sum(axis=0)
    thin_nn = (_NRM_WELL * scale * scale) ** 2
    if float(nn.min()) >= thin_nn:
        return nrm / np.sqrt(nn), False, None
    thin = nn < thin_nn
    fixed = _thin_triples(terms, np.flatnonzero(thin), scale)
    if fixed is None:
        return None
    nonzero = nn > 0.0
    units = nrm[:, nonzero] / np.sqrt(nn[nonzero])
    repaired = fixed.shape[1] > 0
    if repaired:
        units = np.concatenate([units, fixed], axis=1)
    if units.shape[1] == 0:
        return None
    return units, repaired, ~thin


def _support(terms: WrenchTerms, units: Array) -> tuple[Array, Array, Array]:
    """(max_j u . m_j, min_j u . m_j, u . s) for every probe direction u (columns of units)."""
    vals = terms.me.T @ units  # (k + 1, q): reductions over axis 0 are the fast ones
    top = vals[: terms.k]
    return top.max(axis=0), top.min(axis=0), vals[terms.k]


def _ferrari_canny_fast(terms: WrenchTerms, scale: float) -> float | None:
    """Ferrari-Canny epsilon of a surely full-dimensional hull from the triple planes.

    For 0 inside, epsilon is the inradius about 0, min over unit u of the support value
    h(u) = max_j u . m_j: every direction gives h(u) >= epsilon and the facet normals, all
    among the triple normals +-n, attain it. So epsilon = min over triples and both signs of
    h(+-n/|n|), with no facet test; a direction error only raises a facet's value, and thin
    triples get accurate planes or are dropped (:func:`_thin_triples`). A positive minimum
    means 0 is strictly inside; a negative one that 0 is outside, where epsilon =
    -dist(0, hull) (:func:`_dist_origin_hull`). None (Qhull decides) when a thin triple is
    undecidable, or |epsilon| <= _DECIDE * scale (0 near the boundary).
    """
    probe = _directions(terms, scale)
    if probe is None:
        return None
    units, repaired, well = probe
    hi, lo, _ = _support(terms, units)
    eps = min(float(hi.min()), -float(lo.max()))
    if eps > _DECIDE * scale:
        return eps
    if eps >= -_DECIDE * scale or repaired:
        return None
    return 0.0 - _dist_origin_hull(terms, well)


def closure_deep(terms: WrenchTerms, scale: float) -> tuple[float, float] | None:
    """(epsilon, t*) when 0 is certainly deep inside the hull (epsilon > _CERT * scale).

    epsilon as in :func:`_ferrari_canny_fast`. Then every reference rank test passes for
    certain: the ball B(0, eps) in the hull gives every direction a spread >= 2 eps, so
    sigma_3(centred columns) >= sqrt(2) eps, sigma_3(M) >= that, and sigma_4([M; 1']) >=
    0.6 eps / max(1, |mean column|) > 1e-9. And the LP is a ray shot: with w = t 1 + y the
    constraints say -lambda s in conv(columns), lambda = t / (1 - k t), so
    t* = lambda* / (1 + k lambda*) with lambda* the exit parameter of the ray -lambda s; each
    probe direction u with u . s < 0 bounds lambda <= h(u) / |u . s| (a facet normal
    attains it), whence t* = 1 / (k + max over +-u of |u . s| / h(+-u)).
    """
    probe = _directions(terms, scale)
    if probe is None:
        return None
    hi, lo, us = _support(terms, probe[0])
    eps = min(float(hi.min()), -float(lo.max()))
    if not eps > _CERT * scale:
        return None
    # u . s < 0: the +u bound |u . s| / h(u); u . s >= 0: the -u bound u . s / h(-u), h(-u) = -lo
    q = float((us / np.where(us < 0.0, hi, lo)).min())  # = -max |u . s| / h
    return eps, 1.0 / (terms.k - q)


def ferrari_canny_qhull(columns: Array, tol: Tolerances) -> float:
    """Reference Ferrari-Canny epsilon: Qhull facets, flat hulls in their affine span."""
    from scipy.spatial import ConvexHull, QhullError  # imported where used (cold start)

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


def ferrari_canny_terms(terms: WrenchTerms, scale: float, affine3: bool, tol: Tolerances) -> float:
    """Epsilon by the triple planes when decidable, else by Qhull; strict self-check."""
    eps = _ferrari_canny_fast(terms, scale) if affine3 else None
    if eps is None:
        return ferrari_canny_qhull(terms.m, tol)
    return fc_check(terms.m, eps, tol)


def fc_check(m: Array, eps: float, tol: Tolerances) -> float:
    """Under tol.strict: eps against the Qhull reference (GeometryError if they differ)."""
    if tol.strict:
        ref = ferrari_canny_qhull(m, tol)
        if abs(ref - eps) > 1e3 * tol.fc_eps * max(1.0, abs(ref)):
            raise GeometryError(f"hull self-check failed: triples {eps!r} vs Qhull {ref!r}")
    return eps


def rank_svd(m: Array, tol: Tolerances) -> int:
    sv = np.linalg.svd(m, compute_uv=False)
    return int(np.sum(sv > tol.fc_rank_tol * max(float(sv[0]), 1.0)))
