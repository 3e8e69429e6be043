"""Moving convex polygons: the event machinery of the trajectory clearance (MECHANICS.md §8.2).

Private helpers of ``core.mechanics.trajectory`` (and ``core.mechanics.quasi_vertex``): the scene of the part
against one or more jaws (eroded part body, convex jaw pieces stacked for vectorised tests, the
jaw index of every edge, vertex and piece), the poses R(theta) body + (t, 0), the
separating-axis overlap test, the candidate vertex/edge pairs of each regime (bounding boxes),
the event functions and feet of those pairs with their closed-form coefficients. The root
machinery (brackets, dips, refinement) is ``core.mechanics._roots``. All lengths mm, angles radians
(internal module). See ``core.mechanics.trajectory`` for the method.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.errors import GeometryError
from core.typed import Array, Points2D

__all__ = [
    "Scene",
    "candidate_pairs",
    "check_polygon",
    "erode_convex",
    "event_cs",
    "event_values",
    "foot_inside",
    "foot_values",
    "make_scene",
    "may_meet_edge",
    "pair_coefficients",
    "pair_inflation",
    "part_pose",
    "piece_overlap",
    "pieces_overlap",
    "translation_regimes",
]


# --------------------------------------------------------------------------- geometry


def check_polygon(poly: Points2D, name: str) -> Array:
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


def _erode(v: Array, delta: float) -> tuple[Array, Array, Array]:
    """(eroded polygon, unit edge directions u, inward unit normals) of a convex CCW polygon.

    The offset polygon's edges are parallel to the original ones, so ``u`` and the normals are
    those of both polygons.
    """
    nxt = _nxt(v)
    e = nxt - v
    ln = np.sqrt(e[:, 0] ** 2 + e[:, 1] ** 2)
    u = e / ln[:, None]
    nrm = np.empty_like(u)
    nrm[:, 0] = -u[:, 1]
    nrm[:, 1] = u[:, 0]  # inward for CCW
    if delta == 0.0:
        return v.copy(), u, nrm
    c = nrm[:, 0] * v[:, 0] + nrm[:, 1] * v[:, 1] + delta  # n . x = c on offset line
    n_prev, c_prev = _prv(nrm), _prv(c)
    det = n_prev[:, 0] * nrm[:, 1] - n_prev[:, 1] * nrm[:, 0]
    out = np.empty_like(v)
    out[:, 0] = (c_prev * nrm[:, 1] - c * n_prev[:, 1]) / det
    out[:, 1] = (n_prev[:, 0] * c - nrm[:, 0] * c_prev) / det
    e2 = _nxt(out) - out
    # every offset edge keeps its direction (positive length): the edge vectors then turn like the
    # convex CCW original's, so the offset polygon is convex, CCW and of positive area
    if (e2[:, 0] * e[:, 0] + e2[:, 1] * e[:, 1] <= 0.0).any():
        raise GeometryError(f"erosion by {delta} mm collapses the part polygon")
    return out, u, nrm


def erode_convex(vertices: Points2D, delta: float) -> Points2D:
    """Inward offset of a convex CCW polygon by ``delta`` mm (mitred, exact).

    Each edge line moves inward by delta; vertex k is the intersection of the
    offset lines of edges k-1 and k.

    Raises
    ------
    GeometryError
        The offset polygon degenerates (delta too large for the polygon).
    """
    return _erode(check_polygon(vertices, "part"), delta)[0]


def _rot(theta: Array) -> tuple[Array, Array]:
    return np.cos(theta), np.sin(theta)


def part_pose(body: Array, theta: Array, t: Array) -> Array:
    """(k, n, 2) positions R(theta) v + (t, 0) in the jaw frame."""
    return _pose_cs(body, np.cos(theta), np.sin(theta), t)


def _pose_cs(body: Array, cos_t: Array, sin_t: Array, t: Array) -> Array:
    """``part_pose`` from cos/sin of theta (k,)."""
    c, s = cos_t[:, None], sin_t[:, None]
    bx, bz = body[None, :, 0], body[None, :, 1]
    out = np.empty((len(cos_t), len(body), 2))
    out[..., 0] = c * bx - s * bz + t[:, None]
    out[..., 1] = s * bx + c * bz
    return out


def translation_regimes(
    theta_f: float, breakpoints_deg: Sequence[float]
) -> list[tuple[float, float]]:
    cuts = sorted(math.radians(b) for b in breakpoints_deg if 0.0 < b < math.degrees(theta_f))
    edges = [0.0, *cuts, theta_f]
    return [(a, b) for a, b in itertools.pairwise(edges) if b > a]


@dataclass(frozen=True, slots=True)
class Scene:
    """One part against one or more jaws (each jaw: convex pieces in its own frame).

    Jaw-side arrays are concatenated over the jaws; ``e_jaw``/``w_jaw``/``piece_jaw`` give the
    jaw index of every edge, vertex and piece, so the part's motion in every jaw's frame is
    handled by the same vectorised calls (the two jaws of a check cost one pass, not two).
    """

    body: Array  # (n, 2) eroded part, body frame
    body_n: Array  # (n, 2) inward unit normals of the eroded part edges, body frame
    ja: Array  # (E, 2) jaw edge starts
    jd: Array  # (E, 2) jaw edge unit directions
    jw: Array  # (W, 2) jaw vertices
    jl: Array  # (E,) jaw edge lengths
    je_min: Array  # (E, 2) bounding-box corners of the jaw edges
    je_max: Array  # (E, 2)
    e_jaw: NDArray[np.intp]  # (E,) jaw index of each edge
    w_jaw: NDArray[np.intp]  # (W,) jaw index of each vertex
    piece_jaw: NDArray[np.intp]  # (P,) jaw index of each piece
    e_piece: NDArray[np.intp]  # (E,) piece index of each edge
    w_piece: NDArray[np.intp]  # (W,) piece index of each vertex
    body_u: Array  # (n, 2) unit edge directions of the eroded part, body frame
    body_len: Array  # (n,) eroded edge lengths
    body_lo: Array  # (n,) n_i . v_i (support value of edge i along its inward normal)
    body_width: Array  # (n,) width of the part along n_i (rigid-motion invariant)
    pieces: tuple[Array, ...]
    piece_axes: tuple[Array, ...]  # per piece (k, 2) unit edge normals
    stack: Array | None = None  # (P, m, 2) pieces when all have m vertices and no null edge
    stack_axes: Array | None = None  # (P, m, 2) their unit edge normals
    stack_lo: Array | None = None  # (P, m) min over the piece's vertices of its own axes
    stack_hi: Array | None = None  # (P, m) max


def _body(part_vertices: Array, delta: float) -> tuple[Array, ...]:
    """Part-side scene quantities: eroded body, inward normals, unit directions, lengths,
    support values and widths along the normals (body frame)."""
    body, u, body_n = _erode(part_vertices, delta)
    e = _nxt(body) - body
    body_len = e[:, 0] * u[:, 0] + e[:, 1] * u[:, 1]  # |e|: e is parallel to u
    proj = body_n @ body.T  # (n axes, n vertices)
    body_lo = proj.diagonal().copy()  # n_i . v_i
    return body, body_n, u, body_len, body_lo, proj.max(axis=1) - body_lo


def make_scene(part_vertices: Array, jaws: Sequence[Sequence[Points2D]], delta: float) -> Scene:
    """Scene of the eroded part against the pieces of each jaw in ``jaws`` (jaw index = position).

    Raises
    ------
    GeometryError
        A jaw without pieces, a malformed piece, or an erosion that collapses the part.
    """
    body, body_n, u, body_len, body_lo, body_width = _body(part_vertices, delta)
    counts = [len(p) for p in jaws]
    if not jaws or min(counts) == 0:
        raise GeometryError("a jaw needs at least one polygon")
    flat = [p for pieces in jaws for p in pieces]
    piece_jaw = np.repeat(np.arange(len(jaws), dtype=np.intp), counts)
    fast = _stacked_pieces(flat)
    stack: Array | None = None
    stack_axes: Array | None = None
    stack_lo: Array | None = None
    stack_hi: Array | None = None
    if fast is not None:  # all pieces have m vertices and no null edge: one vectorised pass
        st, pe, ln = fast
        pd_all = pe / ln[..., None]
        stack = st
        stack_axes = np.empty_like(pd_all)
        stack_axes[..., 0] = -pd_all[..., 1]
        stack_axes[..., 1] = pd_all[..., 0]
        pp = st @ stack_axes.transpose(0, 2, 1)  # (P, m vertices, A axes)
        stack_lo, stack_hi = pp.min(axis=1), pp.max(axis=1)  # (P, A)
        m = st.shape[1]
        ja, jd, jl = st.reshape(-1, 2), pd_all.reshape(-1, 2), ln.reshape(-1)
        jw = ja
        e_jaw = w_jaw = np.repeat(piece_jaw, m)
        e_piece = w_piece = np.repeat(np.arange(len(flat), dtype=np.intp), m)
        pieces: tuple[Array, ...] = tuple(st)
        axes: tuple[Array, ...] = tuple(stack_axes)
    else:
        piece_list: list[Array] = []
        axis_list: list[Array] = []
        starts, dirs, lens, ej, wj, ep, wp = [], [], [], [], [], [], []
        for k, piece in enumerate(flat):
            pc = check_polygon(piece, f"jaw piece {k}")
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
            ej.append(np.full(int(keep.sum()), piece_jaw[k], dtype=np.intp))
            wj.append(np.full(len(pc), piece_jaw[k], dtype=np.intp))
            ep.append(np.full(int(keep.sum()), k, dtype=np.intp))
            wp.append(np.full(len(pc), k, dtype=np.intp))
        jw = np.concatenate(piece_list)  # shared corners repeat: duplicate events merge later
        ja, jd, jl = np.concatenate(starts), np.concatenate(dirs), np.concatenate(lens)
        e_jaw, w_jaw = np.concatenate(ej), np.concatenate(wj)
        e_piece, w_piece = np.concatenate(ep), np.concatenate(wp)
        pieces, axes = tuple(piece_list), tuple(axis_list)
    je_end = ja + jd * jl[:, None]
    return Scene(
        body=body,
        body_n=body_n,
        ja=ja,
        jd=jd,
        jw=jw,
        jl=jl,
        je_min=np.minimum(ja, je_end),
        je_max=np.maximum(ja, je_end),
        e_jaw=e_jaw,
        w_jaw=w_jaw,
        piece_jaw=piece_jaw,
        e_piece=e_piece,
        w_piece=w_piece,
        body_u=u,
        body_len=body_len,
        body_lo=body_lo,
        body_width=body_width,
        pieces=pieces,
        piece_axes=axes,
        stack=stack,
        stack_axes=stack_axes,
        stack_lo=stack_lo,
        stack_hi=stack_hi,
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
    ln = np.hypot(pe[..., 0], pe[..., 1])
    if not (ln > 0.0).all():
        return None
    return st, pe, ln


_PROBE_CHUNK = 256
_PRUNE_MIN = 0  # vertex/edge pairs at or below which every pair is evaluated (no pruning)
#: regime x vertex x (edge + vertex) count up to which ``candidate_pairs`` tests every box pair
#: densely; above it the sorted joins of ``_sorted_join`` (same pairs, less memory and time)
_DENSE_MAX = 200_000
#: jaw edges taller than this share of the jaws' z span (plate faces) are tested against every
#: vertex box in the join (a split for speed only: the pairs do not depend on it)
_TALL_SHARE = 0.05


def pieces_overlap(sc: Scene, theta: Array, t: Array) -> NDArray[np.bool_]:
    """(k, pieces) True where the eroded part at (theta, t) meets jaw piece p (SAT).

    ``t`` is the translation in the frame of the jaw being probed; the test is done against
    every piece (callers keep the columns of that jaw, ``sc.piece_jaw``).

    Axes: the piece's edge normals (fixed) and the part's edge normals n_i(theta). On its own
    axis the part projects to [n_i . v_i + t n_i,x, + width_i] (width is invariant under the
    rigid motion), so no (k, n, n) array is needed. Probes are processed in chunks.
    """
    hit = np.zeros((len(theta), len(sc.pieces)), dtype=bool)
    n = len(sc.body)
    bn = np.concatenate([sc.body, sc.body_n])  # (2n, 2): vertices, then normals
    for lo_i in range(0, len(theta), _PROBE_CHUNK):
        sl = slice(lo_i, lo_i + _PROBE_CHUNK)
        th, tt = theta[sl], t[sl]
        k = len(th)
        c, s = np.cos(th)[:, None], np.sin(th)[:, None]
        rq = np.empty((k, 2 * n, 2))  # R(theta) [body; normals], then + (t, 0) on the body
        rq[..., 0] = c * bn[None, :, 0] - s * bn[None, :, 1]
        rq[..., 1] = s * bn[None, :, 0] + c * bn[None, :, 1]
        rq[:, :n, 0] += tt[:, None]
        q, nrm = rq[:, :n], rq[:, n:]  # (k, n, 2) part vertices, rotated normals
        part_lo = sc.body_lo[None, :] + tt[:, None] * nrm[..., 0]  # (k, n)
        part_hi = part_lo + sc.body_width[None, :]
        if (
            sc.stack is not None
            and sc.stack_axes is not None
            and sc.stack_lo is not None
            and sc.stack_hi is not None
        ):  # all pieces at once
            n_p, m = sc.stack.shape[:2]
            # part vertices on the pieces' axes: (k, n, P*A) -> extent over the vertices
            qp = q @ sc.stack_axes.reshape(-1, 2).T
            sep1 = (
                (qp.max(axis=1) <= sc.stack_lo.reshape(-1))
                | (sc.stack_hi.reshape(-1) <= qp.min(axis=1))
            ).reshape(k, n_p, m)
            # piece vertices on the part's axes: (k, n, P, m) -> extent over the piece vertices
            pj = (nrm @ sc.stack.reshape(-1, 2).T).reshape(k, n, n_p, m)
            sep2 = (part_hi[:, :, None] <= pj.min(axis=3)) | (pj.max(axis=3) <= part_lo[:, :, None])
            hit[sl] = ~(sep1.any(axis=2) | sep2.any(axis=1))
            continue
        for p_idx, (piece, ax) in enumerate(zip(sc.pieces, sc.piece_axes, strict=True)):
            pp = piece @ ax.T  # (m, A)
            qpp = q @ ax.T  # (k, n, A)
            sep1p = np.any(
                (qpp.max(axis=1) <= pp.min(axis=0)) | (pp.max(axis=0) <= qpp.min(axis=1)), axis=1
            )
            pjp = nrm @ piece.T  # (k, n, m)
            sep2p = np.any((part_hi <= pjp.min(axis=2)) | (pjp.max(axis=2) <= part_lo), axis=1)
            hit[sl, p_idx] = ~(sep1p | sep2p)
    return hit


#: elements of one (probes, n, m) temporary of ``piece_overlap`` (~8 MB of float64)
_PIECE_PROBE_ELEMS = 1 << 20


def piece_overlap(sc: Scene, theta: Array, t: Array, piece: NDArray[np.intp]) -> NDArray[np.bool_]:
    """(k,) True where the eroded part at (theta[k], t[k]) meets the one jaw piece ``piece[k]`` (SAT).

    The per-probe form of :func:`pieces_overlap`: every probe tests one piece only, so a sweep
    probes each piece at the cells of its own events (the overlap of the part with a piece only
    changes where a vertex/edge pair of that piece has an event, §8.2) instead of every piece at
    every cell of the whole jaw. ``t`` is the translation in the frame of that piece's jaw.
    Temporaries are (chunk, n, m) with chunk * n * m <= ``_PIECE_PROBE_ELEMS``.
    """
    out = np.zeros(len(theta), dtype=bool)
    if not len(theta):
        return out
    n = len(sc.body)
    if sc.stack is not None and sc.stack_axes is not None:
        assert sc.stack_lo is not None and sc.stack_hi is not None
        chunk = max(1, _PIECE_PROBE_ELEMS // (n * sc.stack.shape[1]))
        for lo_i in range(0, len(theta), chunk):
            sl = slice(lo_i, lo_i + chunk)
            pc = piece[sl]
            out[sl] = _sat_one(
                sc,
                theta[sl],
                t[sl],
                sc.stack[pc],
                sc.stack_axes[pc],
                sc.stack_lo[pc],
                sc.stack_hi[pc],
            )
        return out
    order = np.argsort(piece, kind="stable")
    for idx in np.split(order, np.flatnonzero(np.diff(piece[order])) + 1):
        p_one = int(piece[idx[0]])
        verts, axes = sc.pieces[p_one], sc.piece_axes[p_one]
        pp = verts @ axes.T  # (m, A)
        chunk = max(1, _PIECE_PROBE_ELEMS // (n * len(verts)))
        for lo_i in range(0, len(idx), chunk):
            sel = idx[lo_i : lo_i + chunk]
            k = len(sel)
            out[sel] = _sat_one(
                sc,
                theta[sel],
                t[sel],
                np.broadcast_to(verts, (k, *verts.shape)),
                np.broadcast_to(axes, (k, *axes.shape)),
                np.broadcast_to(pp.min(axis=0), (k, len(axes))),
                np.broadcast_to(pp.max(axis=0), (k, len(axes))),
            )
    return out


def _sat_one(
    sc: Scene, th: Array, tt: Array, verts: Array, axes: Array, a_lo: Array, a_hi: Array
) -> NDArray[np.bool_]:
    """SAT of the eroded part at (th, tt) (k,) against one convex piece per probe: its vertices
    (k, m, 2), unit edge normals (k, A, 2) and their extents on those normals (k, A)."""
    n = len(sc.body)
    bn = np.concatenate([sc.body, sc.body_n])  # (2n, 2): vertices, then normals
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    rq = np.empty((len(th), 2 * n, 2))
    rq[..., 0] = c * bn[None, :, 0] - s * bn[None, :, 1]
    rq[..., 1] = s * bn[None, :, 0] + c * bn[None, :, 1]
    rq[:, :n, 0] += tt[:, None]
    q, nrm = rq[:, :n], rq[:, n:]  # (k, n, 2) part vertices, rotated normals
    part_lo = sc.body_lo[None, :] + tt[:, None] * nrm[..., 0]  # (k, n)
    part_hi = part_lo + sc.body_width[None, :]
    # (k, A, n) and (k, m, n): the reductions run along contiguous rows of n
    qp = np.matmul(axes, q.transpose(0, 2, 1))  # part vertices on the piece's axes
    pj = np.matmul(verts, nrm.transpose(0, 2, 1))  # the piece's vertices on the part's axes
    sep1 = ((qp.max(axis=2) <= a_lo) | (a_hi <= qp.min(axis=2))).any(axis=1)
    sep2 = ((part_hi <= pj.min(axis=1)) | (pj.max(axis=1) <= part_lo)).any(axis=1)
    out: NDArray[np.bool_] = ~(sep1 | sep2)
    return out


def foot_inside(cf: Array, c: Array, s: Array, t: Array, slack: float) -> NDArray[np.bool_]:
    """At each root: does the crossing point lie on the edge (not only on its line)?

    ``cf``: the ``pair_coefficients`` columns of the pairs (13, k); ``c``/``s``/``t``: cos, sin and
    translation at their roots.
    """
    foot, ln = event_cs(cf[6:12], c, s, t), cf[12]
    out: NDArray[np.bool_] = (foot >= -slack) & (foot <= ln + slack)
    return out


def pair_inflation(
    sc: Scene,
    kind: NDArray[np.intp],
    r: NDArray[np.intp],
    i: NDArray[np.intp],
    theta: Array,
    t: Array,
    step: Array,
    slack: float,
) -> Array:
    """Per pair, 2 * (largest grid step of the moving point) + slack, the inflation of the
    bounding boxes of ``candidate_pairs``: the part vertex in the jaw frame (type 1, ``step``
    (R, n)) or the jaw vertex in the body frame, R^T (w - (t, 0)) (type 2), over the grid
    ``theta``/``t`` (R, G) of the pair's regime ``r``."""
    m1 = kind == 1
    out = 2.0 * step[r, np.where(m1, i, 0)] + slack
    if not m1.all():
        m2 = ~m1
        th, tt = theta[r[m2]], t[r[m2]]  # (P2, G)
        w = sc.jw[i[m2]]
        c, s = _rot(th)
        wx = w[:, None, 0] - tt
        bx = c * wx + s * w[:, None, 1]
        bz = -s * wx + c * w[:, None, 1]
        dx, dz = np.diff(bx, axis=1), np.diff(bz, axis=1)
        out[m2] = 2.0 * np.sqrt(np.max(dx * dx + dz * dz, axis=1)) + slack
    return out


def may_meet_edge(
    cf: Array, lo: Array, hi: Array, t_lo: Array, t_hi: Array, infl: Array
) -> NDArray[np.bool_]:
    """Can a root in [lo, hi] of a pair (``pair_coefficients`` columns ``cf``) lie on the edge itself?

    Used to skip the golden-section dip search of dips whose crossing lies beyond the edge: the
    foot of the moving point (its projection on the crossed edge, ``pair_coefficients`` rows 6-11) at the
    bracket ends, widened by ``infl`` (the
    bounding-box inflation of ``candidate_pairs``: twice the largest grid step of the moving
    point in the edge's frame, plus the slack) for the path between the ends. A bracket whose
    foot range stays beyond one end of the edge cannot contain an event that changes the overlap
    (§8.2: a line crossing beyond the edge changes nothing).
    """
    f_lo, ln = foot_values(cf, lo, t_lo)
    f_hi, _ = foot_values(cf, hi, t_hi)
    out: NDArray[np.bool_] = (np.maximum(f_lo, f_hi) + infl >= 0.0) & (
        np.minimum(f_lo, f_hi) - infl <= ln
    )
    return out


def candidate_pairs(
    sc: Scene,
    theta: Array,
    t: Array,
    rjaw: NDArray[np.intp],
    slack: float,
    c: Array | None = None,
    s: Array | None = None,
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp], NDArray[np.intp], Array]:
    """(kind, r, i, j) of the vertex/edge pairs that can meet on regime r (bounding boxes).

    ``theta``/``t`` are the (R, G) sample grids of the R regimes (of all jaws; regime r belongs
    to jaw ``rjaw[r]`` and is only paired with that jaw's edges and vertices).

    Over the grid each part vertex moves within the box of its samples inflated by twice the
    largest step between samples (the path between two samples is shorter than that), and a
    part edge within the union of its endpoints' boxes. A jaw edge outside a vertex box cannot
    be crossed by that vertex (type 1), a jaw vertex outside an edge box cannot be crossed by
    that edge (type 2): those pairs have no event and are skipped, which makes the sweep cost
    proportional to the pairs that are actually near each other.

    The fifth array is the largest grid step of each part vertex in the jaw frame (R, n), for
    ``pair_inflation``.
    """
    n, n_e, n_w = len(sc.body), len(sc.ja), len(sc.jw)
    n_r, g = theta.shape
    if c is None or s is None:
        c, s = np.cos(theta), np.sin(theta)
    q = _pose_cs(sc.body, c.reshape(-1), s.reshape(-1), t.reshape(-1)).reshape(n_r, g, n, 2)
    dq = q[:, 1:] - q[:, :-1]
    step = np.sqrt(np.max(dq[..., 0] ** 2 + dq[..., 1] ** 2, axis=1))  # (R, n)
    same_e = sc.e_jaw[None, :] == rjaw[:, None]  # (R, E)
    same_w = sc.w_jaw[None, :] == rjaw[:, None]  # (R, W)
    if n * (n_e + n_w) <= _PRUNE_MIN:  # every pair (a switch kept for the equivalence test)
        c1 = np.broadcast_to(same_e[:, None, :], (n_r, n, n_e))
        c2 = np.broadcast_to(same_w[:, :, None], (n_r, n_w, n))
    elif n_r * n * (n_e + n_w) <= _DENSE_MAX:  # small scenes: one dense box test
        infl = (2.0 * step + slack)[..., None]
        pmin, pmax = q.min(axis=1) - infl, q.max(axis=1) + infl  # (R, n, 2)
        jmin, jmax = sc.je_min, sc.je_max
        c1 = (
            (pmin[:, :, None, 0] <= jmax[None, None, :, 0])
            & (pmin[:, :, None, 1] <= jmax[None, None, :, 1])
            & (jmin[None, None, :, 0] <= pmax[:, :, None, 0])
            & (jmin[None, None, :, 1] <= pmax[:, :, None, 1])
            & same_e[:, None, :]
        )  # (R, n, E) box overlap
        nxt_min = np.concatenate([pmin[:, 1:], pmin[:, :1]], axis=1)
        nxt_max = np.concatenate([pmax[:, 1:], pmax[:, :1]], axis=1)
        emin, emax = np.minimum(pmin, nxt_min), np.maximum(pmax, nxt_max)  # part edge boxes
        jw = sc.jw
        c2 = (
            (jw[None, :, None, 0] >= emin[:, None, :, 0])
            & (jw[None, :, None, 1] >= emin[:, None, :, 1])
            & (jw[None, :, None, 0] <= emax[:, None, :, 0])
            & (jw[None, :, None, 1] <= emax[:, None, :, 1])
            & same_w[:, :, None]
        )  # (R, W, n)
    else:  # large scenes: the same box test on the pairs whose z ranges overlap (sorted joins)
        return (*_sorted_join(sc, q, step, rjaw, slack), step)
    r1, k1, e1 = np.nonzero(c1)
    r2, w2, j2 = np.nonzero(c2)
    kind = np.concatenate([np.ones(len(k1), dtype=np.intp), np.full(len(w2), 2, dtype=np.intp)])
    return (
        kind,
        np.concatenate([r1, r2]).astype(np.intp, copy=False),
        np.concatenate([k1, w2]).astype(np.intp, copy=False),
        np.concatenate([e1, j2]).astype(np.intp, copy=False),
        step,
    )


def _ranges(
    lo: NDArray[np.intp], hi: NDArray[np.intp]
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """(owner, index) of every index in the half-open ranges [lo[k], hi[k]) (ragged expansion)."""
    cnt = np.maximum(hi - lo, 0)
    total = int(cnt.sum())
    owner = np.repeat(np.arange(len(lo), dtype=np.intp), cnt)
    if not total:
        return owner, owner
    start = np.cumsum(cnt) - cnt  # position of each range's first element
    idx = np.arange(total, dtype=np.intp) - np.repeat(start - lo, cnt)
    return owner, idx


def _sorted_join(
    sc: Scene, q: Array, step: Array, rjaw: NDArray[np.intp], slack: float
) -> tuple[NDArray[np.intp], NDArray[np.intp], NDArray[np.intp], NDArray[np.intp]]:
    """``candidate_pairs`` (kind, r, i, j) without the dense (R, n, E) and (R, W, n) arrays.

    Jaw edges are sorted by the lower end of their z range: the edges a vertex box can meet
    have that end in [box z_lo - (largest z extent of an edge), box z_hi], a contiguous run
    found by ``searchsorted``; edges taller than ``_TALL_SHARE`` of the jaws' height (plate
    faces) are tested against every box. Jaw vertices sorted by z: those inside a part edge's box form a run. The runs
    are then filtered by the full box test, so the pairs are exactly those of the dense test,
    in the same order.
    """
    n_r, _, n = q.shape[:3]
    infl = (2.0 * step + slack)[..., None]
    pmin, pmax = q.min(axis=1) - infl, q.max(axis=1) + infl  # (R, n, 2) vertex boxes
    nxt_min = np.concatenate([pmin[:, 1:], pmin[:, :1]], axis=1)
    nxt_max = np.concatenate([pmax[:, 1:], pmax[:, :1]], axis=1)
    emin, emax = np.minimum(pmin, nxt_min), np.maximum(pmax, nxt_max)  # part edge boxes
    jmin, jmax = sc.je_min, sc.je_max
    # kind 1: vertex boxes (r, k) against jaw edges of the regime's jaw
    box_r = np.repeat(np.arange(n_r, dtype=np.intp), n)
    box_k = np.tile(np.arange(n, dtype=np.intp), n_r)
    bmin, bmax = pmin.reshape(-1, 2), pmax.reshape(-1, 2)
    ext = jmax[:, 1] - jmin[:, 1]
    tall = ext > _TALL_SHARE * float(jmax[:, 1].max() - jmin[:, 1].min())
    r1_l, k1_l, e1_l = [], [], []
    short = np.flatnonzero(~tall)
    if len(short):
        order = short[np.argsort(jmin[short, 1], kind="stable")]
        zlo = jmin[order, 1]
        lmax = float(ext[short].max())
        lo = np.searchsorted(zlo, bmin[:, 1] - lmax, side="left")
        hi = np.searchsorted(zlo, bmax[:, 1], side="right")
        b, pos = _ranges(lo.astype(np.intp), hi.astype(np.intp))
        r1_l.append(box_r[b])
        k1_l.append(box_k[b])
        e1_l.append(order[pos])
    tall_e = np.flatnonzero(tall)
    if len(tall_e):
        r1_l.append(np.repeat(box_r, len(tall_e)))
        k1_l.append(np.repeat(box_k, len(tall_e)))
        e1_l.append(np.tile(tall_e, len(box_r)))
    r1, k1, e1 = np.concatenate(r1_l), np.concatenate(k1_l), np.concatenate(e1_l)
    lo_b, hi_b = pmin[r1, k1], pmax[r1, k1]
    ok = (
        (lo_b[:, 0] <= jmax[e1, 0])
        & (lo_b[:, 1] <= jmax[e1, 1])
        & (jmin[e1, 0] <= hi_b[:, 0])
        & (jmin[e1, 1] <= hi_b[:, 1])
        & (sc.e_jaw[e1] == rjaw[r1])
    )
    r1, k1, e1 = r1[ok], k1[ok], e1[ok]
    o1 = np.lexsort((e1, k1, r1))
    r1, k1, e1 = r1[o1], k1[o1], e1[o1]
    # kind 2: jaw vertices inside part edge boxes (r, j)
    jw = sc.jw
    order_w = np.argsort(jw[:, 1], kind="stable")
    wz = jw[order_w, 1]
    fmin, fmax = emin.reshape(-1, 2), emax.reshape(-1, 2)
    lo = np.searchsorted(wz, fmin[:, 1], side="left")
    hi = np.searchsorted(wz, fmax[:, 1], side="right")
    b, pos = _ranges(lo.astype(np.intp), hi.astype(np.intp))
    r2, j2, w2 = box_r[b], box_k[b], order_w[pos]
    ok2 = (jw[w2, 0] >= fmin[b, 0]) & (jw[w2, 0] <= fmax[b, 0]) & (sc.w_jaw[w2] == rjaw[r2])
    r2, j2, w2 = r2[ok2], j2[ok2], w2[ok2]
    o2 = np.lexsort((j2, w2, r2))
    r2, j2, w2 = r2[o2], j2[o2], w2[o2]
    kind = np.concatenate([np.ones(len(k1), dtype=np.intp), np.full(len(w2), 2, dtype=np.intp)])
    return (
        kind,
        np.concatenate([r1, r2]).astype(np.intp, copy=False),
        np.concatenate([k1, w2]).astype(np.intp, copy=False),
        np.concatenate([e1, j2]).astype(np.intp, copy=False),
    )


def event_values(cf: Array, theta: Array, t: Array) -> Array:
    """f = A cos + B sin + (C + E cos + F sin) t + D for coefficient rows ``cf[:6]`` (6, P)."""
    return event_cs(cf, np.cos(theta), np.sin(theta), t)


def event_cs(cf: Array, c: Array, s: Array, t: Array) -> Array:
    """``event_values`` from c = cos theta, s = sin theta."""
    out: Array = cf[0] * c + cf[1] * s + (cf[2] + cf[4] * c + cf[5] * s) * t + cf[3]
    return out


def foot_values(cf: Array, theta: Array, t: Array) -> tuple[Array, Array]:
    """(foot, edge length) of the selected pairs from their ``pair_coefficients`` rows 6-12.

    The foot is the abscissa of the moving point's projection along the crossed edge: kind 1
    (q_i - a_j) . d_j with q_i = R v_i + (t, 0) (jaw frame); kind 2
    (R^T (w_i - (t, 0)) - v_j) . u_j (body frame).
    """
    return event_values(cf[6:12], theta, t), cf[12]


def pair_coefficients(
    sc: Scene, kind: NDArray[np.intp], i: NDArray[np.intp], j: NDArray[np.intp]
) -> Array:
    """(13, P) coefficients of the selected event functions (see ``event_values``).

    kind 1: eroded part vertex i against jaw edge line j; kind 2: jaw vertex i
    against eroded part edge line j. Both are written as
    f = A cos(theta) + B sin(theta) + C t + D with per-bracket constants.
    Pairs are expected with the kind-1 pairs first (as ``candidate_pairs`` returns them);
    other orders are sorted first.
    """
    n1 = int(np.count_nonzero(kind == 1))
    if n1 and not (kind[:n1] == 1).all():
        order = np.argsort(kind, kind="stable")
        out_sorted = pair_coefficients(sc, kind[order], i[order], j[order])
        out_any = np.empty_like(out_sorted)
        out_any[:, order] = out_sorted
        return out_any
    # kind 1: d x (q - a), q = R v + (t, 0)
    #   = d_x (s v_x + c v_z - a_z) - d_z (c v_x - s v_z + t - a_x)
    # kind 2: (w - q_j) . R n_j, q_j = R v_j + (t, 0)
    #   = R^T w . n_j - v_j . n_j - t (c n_x - s n_z)
    # rows 0-5: the event function; rows 6-11: the foot (``foot_values``) in the same form; row 12:
    # the crossed edge's length. C = 0 for kind 2, E = F = 0 for kind 1.
    out = np.zeros((13, len(kind)))
    v = sc.body[i[:n1]]
    a, d = sc.ja[j[:n1]], sc.jd[j[:n1]]
    vx, vz, dx, dz = v[:, 0], v[:, 1], d[:, 0], d[:, 1]
    o1 = out[:, :n1]
    o1[0] = dx * vz - dz * vx
    o1[1] = dx * vx + dz * vz
    o1[2] = -dz
    o1[3] = dz * a[:, 0] - dx * a[:, 1]
    # foot (q - a) . d = c (v . d) + s (v_x d_z - v_z d_x) + t d_x - a . d
    o1[6] = o1[1]
    o1[7] = vx * dz - vz * dx
    o1[8] = dx
    o1[9] = -(a[:, 0] * dx + a[:, 1] * dz)
    o1[12] = sc.jl[j[:n1]]
    w, nb, vb = sc.jw[i[n1:]], sc.body_n[j[n1:]], sc.body[j[n1:]]
    ub = sc.body_u[j[n1:]]
    nx, nz = nb[:, 0], nb[:, 1]
    wx, wz, ux, uz = w[:, 0], w[:, 1], ub[:, 0], ub[:, 1]
    # R^T w = (c w_x + s w_z, -s w_x + c w_z)
    o2 = out[:, n1:]
    o2[0] = wx * nx + wz * nz
    o2[1] = wz * nx - wx * nz
    o2[3] = -(vb[:, 0] * nx + vb[:, 1] * nz)
    o2[4] = -nx
    o2[5] = nz
    # foot (R^T (w - (t, 0)) - v_j) . u_j = c (w . u) + s (w_z u_x - w_x u_z)
    #   - t (c u_x - s u_z) - v_j . u_j
    o2[6] = wx * ux + wz * uz
    o2[7] = wz * ux - wx * uz
    o2[9] = -(vb[:, 0] * ux + vb[:, 1] * uz)
    o2[10] = -ux
    o2[11] = uz
    o2[12] = sc.body_len[j[n1:]]
    return out
