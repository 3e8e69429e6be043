"""Moving convex polygons: the event machinery of the trajectory clearance (MECHANICS.md §8.2).

Private helpers of ``core.trajectory`` (and ``core.quasi_vertex``): the scene of one jaw
(eroded part body, convex jaw pieces, stacked for vectorised tests), the poses
R(theta) body + (t, 0), the separating-axis overlap test, the event functions of vertex/edge
pairs with their coefficients, bracketing on the regime grid, the vectorised Illinois
root refinement and the dip search (golden-section extremum inside one grid cell).
All lengths mm, angles radians (internal module). See ``core.trajectory`` for the method.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.errors import GeometryError
from core.typed import Array, Points2D

__all__ = ["erode_convex"]

_BISECT_MAX = 60
_GOLDEN_ITERS = 40  # 0.618^40 ~ 4e-9 of two grid cells

# --------------------------------------------------------------------------- geometry


def _check_polygon(poly: Points2D, name: str) -> Array:
    a = np.asarray(poly, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3:
        raise GeometryError(f"{name} must have shape (k>=3, 2), got {a.shape}")
    if not np.isfinite(a).all():
        raise GeometryError(f"{name} must be finite")
    return a


def _nxt(a: Array) -> Array:
    """a[(i + 1) % n] along axis 0 (np.roll(a, -1, axis=0), cheaper)."""
    return np.concatenate([a[1:], a[:1]])


def _prv(a: Array) -> Array:
    """a[(i - 1) % n] along axis 0."""
    return np.concatenate([a[-1:], a[:-1]])


def _signed_area2(poly: Array) -> float:
    x, z = poly[:, 0], poly[:, 1]
    return float(np.dot(x, _nxt(z)) - np.dot(z, _nxt(x)))


def erode_convex(vertices: Points2D, delta: float) -> Points2D:
    """Inward offset of a convex CCW polygon by ``delta`` mm (mitred, exact).

    Each edge line moves inward by delta; vertex k is the intersection of the
    offset lines of edges k-1 and k.

    Raises
    ------
    GeometryError
        The offset polygon degenerates (delta too large for the polygon).
    """
    v = _check_polygon(vertices, "part")
    if delta == 0.0:
        return v.copy()
    e = _nxt(v) - v
    u = e / np.linalg.norm(e, axis=1)[:, None]
    nrm = np.column_stack([-u[:, 1], u[:, 0]])  # inward for CCW
    c = np.einsum("ij,ij->i", nrm, v) + delta  # n . x = c on offset line
    n_prev, c_prev = _prv(nrm), _prv(c)
    det = n_prev[:, 0] * nrm[:, 1] - n_prev[:, 1] * nrm[:, 0]
    x = (c_prev * nrm[:, 1] - c * n_prev[:, 1]) / det
    z = (n_prev[:, 0] * c - nrm[:, 0] * c_prev) / det
    out = np.column_stack([x, z])
    e2 = _nxt(out) - out
    if np.any(np.einsum("ij,ij->i", e2, e) <= 0.0) or _signed_area2(out) <= 0.0:
        raise GeometryError(f"erosion by {delta} mm collapses the part polygon")
    return out


def _rot(theta: Array) -> tuple[Array, Array]:
    return np.cos(theta), np.sin(theta)


def _pose(body: Array, theta: Array, t: Array) -> Array:
    """(k, n, 2) positions R(theta) v + (t, 0) in the jaw frame."""
    c, s = _rot(theta)
    x = c[:, None] * body[None, :, 0] - s[:, None] * body[None, :, 1] + t[:, None]
    z = s[:, None] * body[None, :, 0] + c[:, None] * body[None, :, 1]
    return np.stack([x, z], axis=-1)


def _regimes(theta_f: float, breakpoints_deg: Sequence[float]) -> list[tuple[float, float]]:
    cuts = sorted(math.radians(b) for b in breakpoints_deg if 0.0 < b < math.degrees(theta_f))
    edges = [0.0, *cuts, theta_f]
    return [(a, b) for a, b in itertools.pairwise(edges) if b > a]


@dataclass(frozen=True, slots=True)
class _Scene:
    body: Array  # (n, 2) eroded part, body frame
    body_n: Array  # (n, 2) inward unit normals of the eroded part edges, body frame
    ja: Array  # (E, 2) jaw edge starts
    jd: Array  # (E, 2) jaw edge unit directions
    jw: Array  # (W, 2) jaw vertices
    jl: Array  # (E,) jaw edge lengths
    je_min: Array  # (E, 2) bounding-box corners of the jaw edges
    je_max: Array  # (E, 2)
    body_u: Array  # (n, 2) unit edge directions of the eroded part, body frame
    body_len: Array  # (n,) eroded edge lengths
    body_lo: Array  # (n,) n_i . v_i (support value of edge i along its inward normal)
    body_width: Array  # (n,) width of the part along n_i (rigid-motion invariant)
    pieces: tuple[Array, ...]
    piece_axes: tuple[Array, ...]  # per piece (k, 2) unit edge normals
    stack: Array | None = None  # (P, m, 2) pieces when all have m vertices and no null edge
    stack_axes: Array | None = None  # (P, m, 2) their unit edge normals


_BODY_CACHE: dict[tuple[bytes, tuple[int, ...], float], tuple[Array, ...]] = {}
_BODY_CACHE_MAX = 8


def _body(part_vertices: Array, delta: float) -> tuple[Array, ...]:
    """Part-side scene quantities (eroded body, normals, lengths, directions, support values,
    widths), read-only and memoised on the exact part bytes and delta: the two jaws of one
    check share them (same values as recomputing)."""
    key = (part_vertices.tobytes(), part_vertices.shape, float(delta))
    hit = _BODY_CACHE.get(key)
    if hit is not None:
        return hit
    body = erode_convex(part_vertices, delta)
    e = _nxt(body) - body
    body_len = np.linalg.norm(e, axis=1)
    u = e / body_len[:, None]
    body_n = np.column_stack([-u[:, 1], u[:, 0]])
    proj = body_n @ body.T  # (n axes, n vertices)
    body_lo = np.einsum("ij,ij->i", body_n, body)
    out = (body, body_n, u, body_len, body_lo, proj.max(axis=1) - body_lo)
    for a in out:
        a.setflags(write=False)
    if len(_BODY_CACHE) >= _BODY_CACHE_MAX:
        _BODY_CACHE.clear()
    _BODY_CACHE[key] = out
    return out


def _scene(part_vertices: Array, jaw_pieces: Sequence[Points2D], delta: float) -> _Scene:
    body, body_n, u, body_len, body_lo, body_width = _body(part_vertices, delta)
    fast = _stacked_pieces(jaw_pieces)
    stack: Array | None = None
    stack_axes: Array | None = None
    if fast is not None:  # all pieces have m vertices and no null edge: one vectorised pass
        st, pe, ln = fast
        pd_all = pe / ln[..., None]
        stack = st
        stack_axes = np.stack([-pd_all[..., 1], pd_all[..., 0]], axis=-1)
        ja, jd, jl = st.reshape(-1, 2), pd_all.reshape(-1, 2), ln.reshape(-1)
        jw = ja
        pieces: tuple[Array, ...] = tuple(st)
        axes: tuple[Array, ...] = tuple(stack_axes)
    else:
        piece_list: list[Array] = []
        axis_list: list[Array] = []
        starts, dirs, lens = [], [], []
        for j, piece in enumerate(jaw_pieces):
            pc = _check_polygon(piece, f"jaw piece {j}")
            if _signed_area2(pc) < 0.0:
                pc = pc[::-1].copy()
            pe = _nxt(pc) - pc
            ln = np.linalg.norm(pe, axis=1)
            keep = ln > 0.0
            pd = pe[keep] / ln[keep][:, None]
            piece_list.append(pc)
            axis_list.append(np.column_stack([-pd[:, 1], pd[:, 0]]))
            starts.append(pc[keep])
            dirs.append(pd)
            lens.append(ln[keep])
        if not piece_list:
            raise GeometryError("a jaw needs at least one polygon")
        jw = np.concatenate(piece_list)  # shared corners repeat: duplicate events merge later
        ja, jd, jl = np.concatenate(starts), np.concatenate(dirs), np.concatenate(lens)
        pieces, axes = tuple(piece_list), tuple(axis_list)
    je_end = ja + jd * jl[:, None]
    return _Scene(
        body=body,
        body_n=body_n,
        ja=ja,
        jd=jd,
        jw=jw,
        jl=jl,
        je_min=np.minimum(ja, je_end),
        je_max=np.maximum(ja, je_end),
        body_u=u,
        body_len=body_len,
        body_lo=body_lo,
        body_width=body_width,
        pieces=pieces,
        piece_axes=axes,
        stack=stack,
        stack_axes=stack_axes,
    )


def _stacked_pieces(jaw_pieces: Sequence[Points2D]) -> tuple[Array, Array, Array] | None:
    """(P, m, 2) CCW pieces, their edge vectors and lengths when every piece is a finite (m, 2)
    polygon (same m >= 3) without a null edge (module_polygons: quadrilaterals); else None."""
    if not jaw_pieces:
        return None
    try:
        st = np.array(jaw_pieces, dtype=np.float64)
    except ValueError:  # ragged
        return None
    if st.ndim != 3 or st.shape[2] != 2 or st.shape[1] < 3 or not np.isfinite(st).all():
        return None
    nxt = np.concatenate([st[:, 1:], st[:, :1]], axis=1)  # st[:, (k + 1) % m]
    area2 = np.sum(st[..., 0] * nxt[..., 1] - st[..., 1] * nxt[..., 0], axis=1)
    cw = area2 < 0.0
    if cw.any():
        st[cw] = st[cw, ::-1]
        nxt = np.concatenate([st[:, 1:], st[:, :1]], axis=1)
    pe = nxt - st
    ln = np.sqrt(pe[..., 0] ** 2 + pe[..., 1] ** 2)
    if not (ln > 0.0).all():
        return None
    return st, pe, ln


_PROBE_CHUNK = 256
_PRUNE_MIN = 0  # vertex/edge pairs at or below which every pair is evaluated (no pruning)


def _overlap(sc: _Scene, theta: Array, t: Array) -> NDArray[np.bool_]:
    """(k, pieces) True where the eroded part at (theta, t) meets jaw piece p (SAT).

    Axes: the piece's edge normals (fixed) and the part's edge normals n_i(theta). On its own
    axis the part projects to [n_i . v_i + t n_i,x, + width_i] (width is invariant under the
    rigid motion), so no (k, n, n) array is needed. Probes are processed in chunks.
    """
    hit = np.zeros((len(theta), len(sc.pieces)), dtype=bool)
    for lo_i in range(0, len(theta), _PROBE_CHUNK):
        sl = slice(lo_i, lo_i + _PROBE_CHUNK)
        th, tt = theta[sl], t[sl]
        q = _pose(sc.body, th, tt)  # (k, n, 2)
        c, s = _rot(th)
        nx = c[:, None] * sc.body_n[None, :, 0] - s[:, None] * sc.body_n[None, :, 1]
        nz = s[:, None] * sc.body_n[None, :, 0] + c[:, None] * sc.body_n[None, :, 1]
        part_lo = sc.body_lo[None, :] + tt[:, None] * nx  # (k, n)
        part_hi = part_lo + sc.body_width[None, :]
        if sc.stack is not None and sc.stack_axes is not None:  # all pieces at once
            st, ax = sc.stack, sc.stack_axes  # (P, m, 2)
            # explicit 2-term dot products (same values as einsum, less call overhead)
            pp = st[:, :, None, 0] * ax[:, None, :, 0] + st[:, :, None, 1] * ax[:, None, :, 1]
            qp = (
                q[:, None, :, None, 0] * ax[None, :, None, :, 0]
                + q[:, None, :, None, 1] * ax[None, :, None, :, 1]
            )  # (k, P, n, A)
            sep1 = np.any(
                (qp.max(axis=2) <= pp.min(axis=1)[None]) | (pp.max(axis=1)[None] <= qp.min(axis=2)),
                axis=2,
            )  # (k, P)
            pj = (
                nx[:, None, :, None] * st[None, :, None, :, 0]
                + nz[:, None, :, None] * st[None, :, None, :, 1]
            )  # (k, P, n, m)
            sep2 = np.any(
                (part_hi[:, None, :] <= pj.min(axis=3)) | (pj.max(axis=3) <= part_lo[:, None, :]),
                axis=2,
            )
            hit[sl] = ~(sep1 | sep2)
            continue
        for p_idx, (piece, ax) in enumerate(zip(sc.pieces, sc.piece_axes, strict=True)):
            pp = piece @ ax.T  # (m, A)
            qp = np.einsum("knd,ad->kna", q, ax)  # (k, n, A)
            sep1 = np.any(
                (qp.max(axis=1) <= pp.min(axis=0)) | (pp.max(axis=0) <= qp.min(axis=1)), axis=1
            )
            pj = nx[:, :, None] * piece[None, None, :, 0] + nz[:, :, None] * piece[None, None, :, 1]
            sep2 = np.any((part_hi <= pj.min(axis=2)) | (pj.max(axis=2) <= part_lo), axis=1)
            hit[sl, p_idx] = ~(sep1 | sep2)
    return hit


def _foot(
    sc: _Scene,
    kind: NDArray[np.intp],
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    theta: Array,
    t: Array,
) -> tuple[Array, Array]:
    """(foot, edge length): abscissa of the moving point's projection along the crossed edge.

    kind 1: (q_i - a_j) . d_j with q_i = R v_i + (t, 0) (jaw frame); kind 2:
    (w_i - q_j) . u_j(theta) = (R^T (w_i - (t, 0)) - v_j) . u_j (body frame).
    """
    c, s = _rot(theta)
    m1 = kind == 1
    m2 = ~m1
    foot = np.empty(len(kind))
    ln = np.empty(len(kind))
    if m1.any():
        v = sc.body[i[m1]]
        qx = c[m1] * v[:, 0] - s[m1] * v[:, 1] + t[m1]
        qz = s[m1] * v[:, 0] + c[m1] * v[:, 1]
        a, d = sc.ja[j[m1]], sc.jd[j[m1]]
        foot[m1] = (qx - a[:, 0]) * d[:, 0] + (qz - a[:, 1]) * d[:, 1]
        ln[m1] = sc.jl[j[m1]]
    if m2.any():
        v, ub = sc.body[j[m2]], sc.body_u[j[m2]]
        cc, ss = c[m2], s[m2]
        w = sc.jw[i[m2]]
        wx = w[:, 0] - t[m2]
        bx = cc * wx + ss * w[:, 1] - v[:, 0]
        bz = -ss * wx + cc * w[:, 1] - v[:, 1]
        foot[m2] = bx * ub[:, 0] + bz * ub[:, 1]
        ln[m2] = sc.body_len[j[m2]]
    return foot, ln


def _foot_inside(
    sc: _Scene,
    kind: NDArray[np.intp],
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    theta: Array,
    t: Array,
    slack: float,
) -> NDArray[np.bool_]:
    """At each root: does the crossing point lie on the edge (not only on its line)?"""
    foot, ln = _foot(sc, kind, i, j, theta, t)
    out: NDArray[np.bool_] = (foot >= -slack) & (foot <= ln + slack)
    return out


def _pair_inflation(
    sc: _Scene,
    kind: NDArray[np.intp],
    i: NDArray[np.intp],
    grid: Array,
    tg: Array,
    step: Array,
    slack: float,
) -> Array:
    """Per pair, 2 * (largest grid step of the moving point) + slack, the inflation of the
    bounding boxes of ``_candidate_pairs``: the part vertex in the jaw frame (type 1, ``step``)
    or the jaw vertex in the body frame, R^T (w - (t, 0)) (type 2)."""
    c, s = _rot(grid)
    wx = sc.jw[None, :, 0] - tg[:, None]
    bx = c[:, None] * wx + s[:, None] * sc.jw[None, :, 1]
    bz = -s[:, None] * wx + c[:, None] * sc.jw[None, :, 1]
    step_w = np.sqrt(np.max(np.diff(bx, axis=0) ** 2 + np.diff(bz, axis=0) ** 2, axis=0))  # (W,)
    out: Array = (
        2.0
        * np.where(kind == 1, step[np.where(kind == 1, i, 0)], step_w[np.where(kind == 1, 0, i)])
        + slack
    )
    return out


def _may_meet_edge(
    sc: _Scene,
    kind: NDArray[np.intp],
    i: NDArray[np.intp],
    j: NDArray[np.intp],
    lo: Array,
    hi: Array,
    t_lo: Array,
    t_hi: Array,
    infl: Array,
) -> NDArray[np.bool_]:
    """Can a root in [lo, hi] of pair (kind, i, j) lie on the edge itself (not beyond it)?

    Used to skip the golden-section dip search (40 iterations) for dips beyond the edge; plain
    sign-change brackets are refined regardless (their Illinois refinement is cheaper than this
    test on small scenes).

    The foot of the moving point (``_foot``) at the bracket ends, widened by ``infl`` (the
    bounding-box inflation of ``_candidate_pairs``: twice the largest grid step of the moving
    point in the edge's frame, plus the slack) for the path between the ends. A bracket whose
    foot range stays beyond one end of the edge cannot contain an event that changes the overlap
    (§8.2: a line crossing beyond the edge changes nothing), so its root is not refined.
    """
    f_lo, ln = _foot(sc, kind, i, j, lo, t_lo)
    f_hi, _ = _foot(sc, kind, i, j, hi, t_hi)
    out: NDArray[np.bool_] = (np.maximum(f_lo, f_hi) + infl >= 0.0) & (
        np.minimum(f_lo, f_hi) - infl <= ln
    )
    return out


def _candidate_pairs(
    sc: _Scene, grid: Array, tg: Array, slack: float
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp], Array]:
    """(kind, i, j) of the vertex/edge pairs that can meet on this regime (bounding boxes).

    Over the grid each part vertex moves within the box of its samples inflated by twice the
    largest step between samples (the path between two samples is shorter than that), and a
    part edge within the union of its endpoints' boxes. A jaw edge outside a vertex box cannot
    be crossed by that vertex (type 1), a jaw vertex outside an edge box cannot be crossed by
    that edge (type 2): those pairs have no event and are skipped, which makes the sweep cost
    proportional to the pairs that are actually near each other.

    The fourth array is the largest grid step of each part vertex in the jaw frame (n,), for
    ``_pair_inflation``.
    """
    n, n_e, n_w = len(sc.body), len(sc.ja), len(sc.jw)
    q = _pose(sc.body, grid, tg)  # (G, n, 2)
    step = np.sqrt(np.max(np.sum(np.diff(q, axis=0) ** 2, axis=2), axis=0))  # (n,)
    if n * (n_e + n_w) <= _PRUNE_MIN:  # every pair (a switch kept for the equivalence test)
        k1, e1 = np.divmod(np.arange(n * n_e, dtype=np.intp), n_e)
        w2, j2 = np.divmod(np.arange(n_w * n, dtype=np.intp), n)
        kind = np.concatenate([np.ones(len(k1), dtype=np.intp), np.full(len(w2), 2, dtype=np.intp)])
        return kind, np.concatenate([k1, w2]), np.concatenate([e1, j2]), step
    infl = (2.0 * step + slack)[:, None]
    pmin, pmax = q.min(axis=0) - infl, q.max(axis=0) + infl  # (n, 2)
    jmin, jmax = sc.je_min, sc.je_max
    c1 = (
        (pmin[:, None, 0] <= jmax[None, :, 0])
        & (pmin[:, None, 1] <= jmax[None, :, 1])
        & (jmin[None, :, 0] <= pmax[:, None, 0])
        & (jmin[None, :, 1] <= pmax[:, None, 1])
    )  # (n, E) box overlap
    k1, e1 = np.nonzero(c1)
    emin, emax = np.minimum(pmin, _nxt(pmin)), np.maximum(pmax, _nxt(pmax))  # part edge boxes
    jw = sc.jw
    c2 = (
        (jw[:, None, 0] >= emin[None, :, 0])
        & (jw[:, None, 1] >= emin[None, :, 1])
        & (jw[:, None, 0] <= emax[None, :, 0])
        & (jw[:, None, 1] <= emax[None, :, 1])
    )  # (W, n)
    w2, j2 = np.nonzero(c2)
    kind = np.concatenate([np.ones(len(k1), dtype=np.intp), np.full(len(w2), 2, dtype=np.intp)])
    return (
        kind,
        np.concatenate([k1, w2]).astype(np.intp, copy=False),
        np.concatenate([e1, j2]).astype(np.intp, copy=False),
        step,
    )


def _picker(
    sc: _Scene, kind: NDArray[np.intp], i: NDArray[np.intp], j: NDArray[np.intp]
) -> Callable[[Array, Array], Array]:
    """Selected event functions f(theta, t) (``_coeffs`` bound to ``_event_values``)."""
    cf = _coeffs(sc, kind, i, j)

    def f(theta: Array, t: Array) -> Array:
        return _event_values(cf, theta, t)

    return f


def _event_values(cf: Array, theta: Array, t: Array) -> Array:
    """f = A cos + B sin + (C + E cos + F sin) t + D for coefficient rows ``cf`` (6, P)."""
    c, s = np.cos(theta), np.sin(theta)
    out: Array = cf[0] * c + cf[1] * s + (cf[2] + cf[4] * c + cf[5] * s) * t + cf[3]
    return out


def _coeffs(sc: _Scene, kind: NDArray[np.intp], i: NDArray[np.intp], j: NDArray[np.intp]) -> Array:
    """(6, P) coefficients of the selected event functions (see ``_event_values``).

    kind 1: eroded part vertex i against jaw edge line j; kind 2: jaw vertex i
    against eroded part edge line j. Both are written as
    f = A cos(theta) + B sin(theta) + C t + D with per-bracket constants.
    """
    m1 = kind == 1
    # kind 1: d x (q - a), q = R v + (t, 0)
    #   = d_x (s v_x + c v_z - a_z) - d_z (c v_x - s v_z + t - a_x)
    # kind 2: (w - q_j) . R n_j, q_j = R v_j + (t, 0)
    #   = R^T w . n_j - v_j . n_j - t (c n_x - s n_z)
    out = np.zeros((6, len(kind)))  # rows A, B, C, D, E, F; C = 0 for kind 2, E = F = 0 for 1
    i1, j1 = i[m1], j[m1]
    v = sc.body[i1]
    a, d = sc.ja[j1], sc.jd[j1]
    out[0, m1] = d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]
    out[1, m1] = d[:, 0] * v[:, 0] + d[:, 1] * v[:, 1]
    out[2, m1] = -d[:, 1]
    out[3, m1] = -d[:, 0] * a[:, 1] + d[:, 1] * a[:, 0]
    m2 = ~m1
    i2, j2 = i[m2], j[m2]
    w, nb, vb = sc.jw[i2], sc.body_n[j2], sc.body[j2]
    # R^T w = (c w_x + s w_z, -s w_x + c w_z)
    out[0, m2] = w[:, 0] * nb[:, 0] + w[:, 1] * nb[:, 1]
    out[1, m2] = w[:, 1] * nb[:, 0] - w[:, 0] * nb[:, 1]
    out[3, m2] = -(vb[:, 0] * nb[:, 0] + vb[:, 1] * nb[:, 1])
    out[4, m2] = -nb[:, 0]
    out[5, m2] = nb[:, 1]
    return out


def _illinois(
    f: Callable[[Array], Array], lo: Array, hi: Array, f_lo: Array, f_hi: Array, xtol: float
) -> Array:
    """Vectorised Illinois (modified regula falsi) on brackets with a sign change.

    The bracket updates are done in place (``np.copyto`` with a mask): the same iterates as the
    ``np.where`` form, with fewer temporaries (this runs on the admissible seed).
    """
    lo, hi, f_lo, f_hi = lo.copy(), hi.copy(), f_lo.copy(), f_hi.copy()
    x = lo.copy()
    # which end the previous iterate replaced (neither before the first step)
    prev_left = np.zeros(len(lo), dtype=bool)
    prev_right = np.zeros(len(lo), dtype=bool)
    for _ in range(_BISECT_MAX):
        den = f_hi - f_lo
        nz = den != 0.0
        x_new = np.where(nz, hi - f_hi * (hi - lo) / np.where(nz, den, 1.0), 0.5 * (lo + hi))
        np.minimum(np.maximum(x_new, lo, out=x_new), hi, out=x_new)  # = np.clip, cheaper
        fx = f(x_new)
        done = float(np.abs(x_new - x).max(initial=0.0)) <= xtol
        x = x_new
        if done:
            break
        left = np.sign(fx) == np.sign(f_lo)
        right = ~left
        # replace lo where fx has the sign of f_lo, else hi; halve the stale end (Illinois)
        np.multiply(f_hi, 0.5, out=f_hi, where=left & prev_left)
        np.multiply(f_lo, 0.5, out=f_lo, where=right & prev_right)
        np.copyto(lo, x, where=left)
        np.copyto(f_lo, fx, where=left)
        np.copyto(hi, x, where=right)
        np.copyto(f_hi, fx, where=right)
        prev_left, prev_right = left, right
        if ((fx == 0.0) | (hi - lo <= xtol)).all():
            break
    return x


def _brackets(f: Array, zero: float) -> tuple[NDArray[np.intp], ...]:
    """Grid cells (cell, *index) with a sign change of a not-identically-zero function."""
    live = np.max(np.abs(f), axis=0) > zero
    sg = np.sign(f)
    change = (sg[:-1] != sg[1:]) & live[None, ...]
    return tuple(np.nonzero(change))


def _dips(f: Array, zero: float) -> tuple[NDArray[np.intp], ...]:
    """Interior grid points (j, *index) where f may touch zero without a sign change on the grid.

    A discrete extremum of f toward zero at grid point j (same sign at j - 1, j, j + 1, |f_j|
    within one grid step's change) may hide two roots in [theta_{j-1}, theta_{j+1}]: a vertex
    that dips into a jaw and leaves again between two samples.
    """
    live = np.max(np.abs(f), axis=0) > zero
    mid = f[1:-1]
    d_prev = mid - f[:-2]
    d_next = f[2:] - mid
    sg = np.sign(mid)
    cand = (
        (d_prev * d_next < 0.0)
        & (np.sign(d_next) == sg)
        & (sg != 0.0)
        & (np.sign(f[:-2]) == sg)
        & (np.sign(f[2:]) == sg)
        & (np.abs(mid) <= np.maximum(np.abs(d_prev), np.abs(d_next)))
        & live[None, ...]
    )
    j, *rest = np.nonzero(cand)
    return (j + 1, *rest)


def _golden_extremum(
    f: Callable[[Array], Array], lo: Array, hi: Array, sign: Array, iters: int
) -> tuple[Array, Array]:
    """Vectorised golden-section search of min sign * f on [lo, hi]: (theta, f(theta))."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.copy(), hi.copy()
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = sign * f(c), sign * f(d)
    for _ in range(iters):
        left = fc < fd  # the minimum is in [a, d]
        a = np.where(left, a, c)
        b = np.where(left, d, b)
        x = np.where(left, b - g * (b - a), a + g * (b - a))
        fx = sign * f(x)
        c, d, fc, fd = (
            np.where(left, x, d),
            np.where(left, c, x),
            np.where(left, fx, fd),
            np.where(left, fc, fx),
        )
    best = np.where(fc < fd, c, d)
    return best, sign * np.minimum(fc, fd)
