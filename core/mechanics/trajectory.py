"""Trajectory clearance of the jaws during toppling (MECHANICS.md §8).

In jaw X's frame the part occupies P_X(theta) = R(theta) Part + (t_X(theta), 0).
Definition (§8.1): for all theta in [0, theta_f], int P_X(theta) ∩ J_X = ∅, judged
with the part eroded by ``tol.tol_pen`` (collision iff the eroded part meets J_X).

Fast method (§8.2, exact events). The overlap status of two moving polygons can only
change when a vertex of one crosses an edge of the other. We work with the eroded
part directly, so every static test is exactly the §8.1 predicate:

* event type 1: eroded part vertex q_k(theta) crossing the line of a jaw edge,
  f = (b - a) x (q_k - a) / |b - a|;
* event type 2: jaw vertex w crossing the line of an eroded part edge i,
  f = (w - q_i(theta)) . n_i(theta).

Roots are found for the edge lines and kept only where the crossing point lies on the
edge (a line crossing beyond the edge changes no overlap); pairs that cannot meet on a
regime (bounding boxes of the sampled motion) are skipped. Roots are
bracketed on a fixed grid of ``tol.grid_per_regime`` intervals per regime (regimes =
[0, theta_f] split at ``breakpoints_deg``, where dt/dtheta jumps) and refined by a
vectorised modified regula falsi (Anderson-Björck, ``core.mechanics._roots``) to ``tol.root_xtol_deg``.
Several jaws (both, for a check) go through one sweep (``trajectory_clearances``); every
vertex/edge pair belongs to one jaw and one of its regimes. The overlap with a piece only
changes at events of that piece's own pairs, so each piece is tested (separating-axis test of
the convex eroded part against the convex piece) at theta = 0, at theta_f and at the midpoint
of each interval between its own events; the jaw's status on each interval between all its
events is read from its pieces' intervals. The verdict needs only the first collision: the
intervals are probed in theta order and the probing stops where the first collision interval
ends (``stop_at_first``); the §8.1 depth proxy is evaluated on that interval only. With the erosion the contact pair
(A against its own contact edge) is a constant tol_pen, never a root; for
tol_pen = 0 functions that vanish on a whole regime (|f| <= tol.min_segment_length
on its grid) are dropped, which is the §8.2 exclusion.

Dips: two roots of one function inside one grid cell (a vertex entering and leaving
between samples) show no sign change; at every discrete extremum toward zero a
vectorised golden-section search on the two adjacent cells finds the extremum and,
if it crosses zero, splits the pair into two brackets.

The scene, overlap test and event functions live in ``core.mechanics._sweep``, the root machinery in
``core.mechanics._roots``, the translation t_X as data in ``core.mechanics.kinematics``. The quasi-vertex test of
the paper (§8.3) lives in ``core.mechanics.quasi_vertex`` (a
diagnostic: necessary but **not sufficient** for clearance).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray

from core.errors import GeometryError
from core.mechanics._roots import (
    GOLDEN_ITERS,
    dip_brackets,
    golden_extremum,
    illinois,
    live_functions,
    sign_brackets,
)
from core.mechanics._sweep import (
    Scene,
    candidate_pairs,
    check_polygon,
    erode_convex,
    event_cs,
    foot_inside,
    make_scene,
    may_meet_edge,
    pair_coefficients,
    pair_inflation,
    part_pose,
    piece_overlap,
    pieces_overlap,
    translation_regimes,
)
from core.mechanics.geometry import fast_linspace, sorted_unique
from core.mechanics.kinematics import EdgeTranslation, translation_at
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Side

__all__ = [
    "JawMotion",
    "JawTrajectory",
    "TrajectoryResult",
    "Translation",
    "combine_trajectories",
    "erode_convex",
    "trajectory_clearance",
    "trajectory_clearances",
]

#: t_X(theta): (k,) theta in radians -> (k,) jaw-frame translation in mm (MECHANICS §3).
Translation = Callable[[Array], Array]


@dataclass(frozen=True, slots=True)
class JawTrajectory:
    """Clearance of one jaw over [0, theta_f] (MECHANICS.md §8).

    Attributes
    ----------
    side : "right" | "left"
    ok : bool
        No collision anywhere on [0, theta_f].
    fail_theta_deg : float | None
        Smallest theta (degrees) of a collision, None when clear.
    intervals_deg : tuple of (from, to) degrees
        Maximal collision intervals: the first only when the sweep stops at the first
        collision (``stop_at_first``, the default), else all of them.
    max_depth_mm : float
        Depth proxy (§8.1) of the first collision interval: max over sampled theta in it
        (``depth_samples`` per inter-event cell, at most 48 poses) and over vertices of
        part ∩ jaw of the larger distance to the two boundaries; 0 when clear.
    events : int
        Number of events found (diagnostic of the §8.2 method).
    blocking : tuple of str
        Jaw pieces the part meets at the first collision (the feature that blocks).
    features : tuple of str
        Every jaw piece the part meets on the cells probed: up to the end of the first
        collision interval (``stop_at_first``), else anywhere on [0, theta_f].
    """

    side: Side
    ok: bool
    fail_theta_deg: float | None
    intervals_deg: tuple[tuple[float, float], ...]
    max_depth_mm: float
    events: int
    blocking: tuple[str, ...] = ()
    features: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """``{"side", "ok", "fail_theta_deg", "intervals", "max_depth_mm", "blocking", "features"}``."""
        return {
            "side": self.side,
            "ok": self.ok,
            "fail_theta_deg": self.fail_theta_deg,
            "intervals": [list(iv) for iv in self.intervals_deg],
            "max_depth_mm": self.max_depth_mm,
            "blocking": list(self.blocking),
            "features": list(self.features),
        }


@dataclass(frozen=True, slots=True)
class TrajectoryResult:
    """Both jaws (the §11 ``trajectory`` node)."""

    right: JawTrajectory
    left: JawTrajectory

    @property
    def ok(self) -> bool:
        return self.right.ok and self.left.ok

    @property
    def fail_theta_deg(self) -> float | None:
        vals = [j.fail_theta_deg for j in (self.right, self.left) if j.fail_theta_deg is not None]
        return min(vals) if vals else None

    def to_dict(self) -> dict[str, Any]:
        """``{"ok", "fail_theta_deg", "jaws", "intervals", "max_depth_mm"}`` (issue 3)."""
        jaws = (self.right, self.left)
        return {
            "ok": self.ok,
            "fail_theta_deg": self.fail_theta_deg,
            "jaws": [j.side for j in jaws if not j.ok],
            "intervals": {j.side: [list(iv) for iv in j.intervals_deg] for j in jaws},
            "max_depth_mm": {j.side: j.max_depth_mm for j in jaws},
            "blocking": {j.side: list(j.blocking) for j in jaws},
        }


def combine_trajectories(right: JawTrajectory, left: JawTrajectory) -> TrajectoryResult:
    """Bundle the two per-jaw results."""
    return TrajectoryResult(right=right, left=left)


#: probes x pieces x part vertices up to which every piece is tested at every jaw cell in one
#: call (small scenes: fewer numpy calls than the per-piece cells)
_DIRECT_MAX = 60_000

#: cells of the first chunk probed by ``_Probes.first_interval`` (doubled per chunk)
_FIRST_CHUNK = 32

#: at most this many poses of the first collision interval for the depth proxy (uniform over the
#: interval when its cells would need more)
_DEPTH_MAX_POSES = 48


def _depth(part_vertices: Array, jaw_union: Any, theta: float, t: float) -> float:
    """Depth proxy of §8.1 at one pose (un-eroded part)."""
    q = part_pose(part_vertices, np.array([theta]), np.array([t]))[0]
    poly = shapely.Polygon(q)
    inter = poly.intersection(jaw_union)
    # keep the areal parts: where the part touches a piece along an edge or at a corner the
    # intersection is a GeometryCollection with lines/points, whose boundary GEOS cannot take
    polys = [g for g in shapely.get_parts(inter) if isinstance(g, shapely.Polygon) and g.area > 0]
    if not polys:
        return 0.0
    pts = shapely.get_coordinates(polys)
    mp = shapely.points(pts)
    d1 = shapely.distance(mp, poly.exterior)
    d2 = shapely.distance(mp, jaw_union.boundary)
    return float(np.max(np.maximum(d1, d2)))


@dataclass(frozen=True, slots=True)
class JawMotion:
    """One jaw and the part's motion in its frame, the input of :func:`trajectory_clearances`.

    Attributes
    ----------
    side : "right" | "left"
        Label of the jaw (reported only).
    pieces : sequence of (k, 2) float, mm
        Convex pieces of J_X in the jaw frame (= W at the final grasp), e.g.
        ``core.mechanics.design.module_polygons``; orientation is normalised to CCW.
    translation : callable
        t_X(theta): (k,) theta in **radians** -> (k,) translation in mm of the part in jaw X's
        frame (MECHANICS §3, ``core.mechanics.kinematics``); must accept arrays.
    breakpoints_deg : sequence of float, degrees
        Regime boundaries in (0, theta_f) where dt/dtheta jumps (contact-edge switches of this
        jaw's contact); values outside are ignored.
    piece_labels : sequence of str, optional
        One name per piece (e.g. "R1", "R2", "plate") for ``blocking``/``features``; default
        "piece k".
    """

    side: Side
    pieces: Sequence[Points2D]
    translation: Translation
    breakpoints_deg: Sequence[float] = ()
    piece_labels: Sequence[str] | None = None


def trajectory_clearance(
    part_vertices: Points2D,
    jaw_pieces: Sequence[Points2D],
    translation: Translation,
    theta_f_deg: float,
    *,
    side: Side,
    breakpoints_deg: Sequence[float] = (),
    depth_samples: int = 3,
    piece_labels: Sequence[str] | None = None,
    stop_at_first: bool = True,
    tol: Tolerances = DEFAULT_TOL,
) -> JawTrajectory:
    """Trajectory clearance of one jaw (MECHANICS.md §8.1 by the §8.2 event method).

    Parameters
    ----------
    part_vertices : (n, 2) float, mm
        Part polygon in the body frame (initial pose), convex, CCW, v_1 = P = 0.
    jaw_pieces, translation, side, breakpoints_deg, piece_labels
        The jaw, as the fields of :class:`JawMotion`.
    theta_f_deg : float, degrees
        Final orientation.
    depth_samples : int
        Poses per colliding inter-event interval at which the depth proxy is evaluated.
    stop_at_first : bool
        As in :func:`trajectory_clearances`.
    tol : Tolerances
        ``tol_pen`` (erosion), ``grid_per_regime``, ``root_xtol_deg``,
        ``min_segment_length`` (identically-zero event functions).

    Returns
    -------
    JawTrajectory
    """
    jaw = JawMotion(side, jaw_pieces, translation, breakpoints_deg, piece_labels)
    return trajectory_clearances(
        part_vertices,
        [jaw],
        theta_f_deg,
        depth_samples=depth_samples,
        stop_at_first=stop_at_first,
        tol=tol,
    )[0]


def _checked(translation: Translation) -> Translation:
    """t_X with its output checked: same shape as theta, finite (a lost contact is an error)."""

    def tr(theta: Array) -> Array:
        out = np.asarray(translation(theta), dtype=np.float64)
        if out.shape != theta.shape:
            raise GeometryError(f"translation returned shape {out.shape}, expected {theta.shape}")
        if not np.isfinite(out).all():
            bad = float(np.degrees(theta[~np.isfinite(out)][0]))
            raise GeometryError(f"t_X is undefined at theta = {bad:.4f} deg (contact lost?)")
        return out

    return tr


#: (theta, cos theta, sin theta) -> t, for a fixed selection of brackets
_TrigTranslation = Callable[[Array, Array, Array], Array]


class _Motion:
    """Translations of the part on the regimes of all jaws of one sweep.

    When every jaw's translation is a :class:`core.mechanics.kinematics.EdgeTranslation` (as
    ``core.mechanics.kinematics`` returns), t is evaluated in closed form from the cos/sin of theta that
    the event functions compute anyway, for any mix of jaws in one call; other callables are
    called per jaw (``t_of``).
    """

    def __init__(
        self,
        translations: Sequence[Translation],
        regs: Sequence[tuple[int, float, float]],
        t_of: Callable[[Array, NDArray[np.intp]], Array],
    ) -> None:
        self.rjaw = np.array([s for s, _, _ in regs], dtype=np.intp)
        self.t_of = t_of
        self.coef: Array | None = None
        if all(isinstance(tr, EdgeTranslation) for tr in translations):
            cols = []
            for s, tr in enumerate(translations):
                assert isinstance(tr, EdgeTranslation)
                mids = np.array([0.5 * (a + b) for r, a, b in regs if r == s])
                cols.append(tr.coefficients(tr.regime(mids)))
            self.coef = np.concatenate(cols, axis=1)  # (5, R): regs are ordered by jaw

    def grid(self, theta: Array, c: Array, s: Array) -> Array:
        """(R, G) translations on the regime grids (checked finite)."""
        if self.coef is None:
            jaw_of = np.repeat(self.rjaw, theta.shape[1])
            return self.t_of(theta.reshape(-1), jaw_of).reshape(theta.shape)
        t = translation_at(self.coef[:, :, None], c, s)
        if not np.isfinite(t).all():
            bad = float(np.degrees(theta[~np.isfinite(t)][0]))
            raise GeometryError(f"t_X is undefined at theta = {bad:.4f} deg (contact lost?)")
        return t

    def for_regimes(self, r: NDArray[np.intp]) -> _TrigTranslation:
        """(theta, c, s) -> t for brackets on regimes ``r`` (k,), not re-checked."""
        if self.coef is None:
            jaw_of = self.rjaw[r]

            def t_cb(th: Array, c: Array, s: Array) -> Array:
                return self.t_of(th, jaw_of)

            return t_cb
        coef = self.coef[:, r]

        def t_cf(th: Array, c: Array, s: Array) -> Array:
            return translation_at(coef, c, s)

        return t_cf


def trajectory_clearances(
    part_vertices: Points2D,
    jaws: Sequence[JawMotion],
    theta_f_deg: float,
    *,
    depth_samples: int = 3,
    stop_at_first: bool = True,
    tol: Tolerances = DEFAULT_TOL,
) -> tuple[JawTrajectory, ...]:
    """Trajectory clearance of several jaws at once (MECHANICS.md §8.1 by the §8.2 event method).

    The same computation as :func:`trajectory_clearance` for each jaw, with the regimes of all
    jaws sampled, bracketed and refined by the same vectorised calls (the pairs of different
    jaws never mix: every vertex/edge pair belongs to one jaw and one of its regimes).

    Parameters
    ----------
    part_vertices : (n, 2) float, mm
        Part polygon in the body frame (initial pose), convex, CCW, v_1 = P = 0.
    jaws : sequence of JawMotion
        The jaws (for a check: right, then left).
    theta_f_deg : float, degrees
        Final orientation.
    depth_samples : int
        Poses per colliding inter-event interval at which the depth proxy is evaluated.
    stop_at_first : bool
        The verdict needs only the first collision: by default each jaw's cells are probed in
        theta order and the probing stops where the first collision interval ends, so
        ``intervals_deg`` holds that interval only and ``features`` the pieces met up to its
        end (docs/mechanics.md, "Trajectory: first collision only"). ``False`` probes every
        cell and reports every maximal collision interval (tests, diagnostics).
    tol : Tolerances
        ``tol_pen``, ``grid_per_regime``, ``root_xtol_deg``, ``min_segment_length``.

    Returns
    -------
    tuple of JawTrajectory, in the order of ``jaws``.

    Raises
    ------
    GeometryError
        Bad theta_f, malformed polygons, label count mismatch, or a translation that is
        undefined (contact lost) on the sampled motion.
    """
    if not (math.isfinite(theta_f_deg) and theta_f_deg > 0.0):
        raise GeometryError(f"theta_f_deg must be positive, got {theta_f_deg!r}")
    part = check_polygon(part_vertices, "part")
    sc = make_scene(part, [j.pieces for j in jaws], tol.tol_pen)
    labels_all = []
    for s, jaw in enumerate(jaws):
        n_p = int(np.count_nonzero(sc.piece_jaw == s))
        labels = (
            [str(x) for x in jaw.piece_labels]
            if jaw.piece_labels is not None
            else [f"piece {k}" for k in range(n_p)]
        )
        if len(labels) != n_p:
            raise GeometryError(f"{len(labels)} piece labels for {n_p} jaw pieces")
        labels_all.append(labels)
    theta_f = math.radians(theta_f_deg)
    xtol = math.radians(tol.root_xtol_deg)
    g = max(int(tol.grid_per_regime), 2)
    trs = [_checked(j.translation) for j in jaws]
    n_jaws = len(jaws)

    def t_of(th: Array, jaw_of: NDArray[np.intp]) -> Array:
        """Translations at th (k,) in the frames of the jaws jaw_of (k,), checked."""
        if n_jaws == 1:
            return trs[0](th)
        out = np.empty_like(th)
        for s in range(n_jaws):
            m = jaw_of == s
            if m.any():
                out[m] = trs[s](th[m])
        return out

    # the (R, G) sample grids of all regimes of all jaws, and the translations on them
    regs = [
        (s, a, b)
        for s, j in enumerate(jaws)
        for a, b in translation_regimes(theta_f, j.breakpoints_deg)
    ]
    rjaw = np.array([s for s, _, _ in regs], dtype=np.intp)
    theta = np.array([fast_linspace(a, b, g + 1) for _, a, b in regs])
    cos_g, sin_g = np.cos(theta), np.sin(theta)
    motion = _Motion([j.translation for j in jaws], regs, t_of)
    t = motion.grid(theta, cos_g, sin_g)
    slack = max(tol.tol_pen, tol.min_segment_length)
    ev_theta, ev_jaw = np.empty(0), np.empty(0, dtype=np.intp)
    ev_piece = np.empty(0, dtype=np.intp)
    kind_p, r_p, i_p, j_p, step = candidate_pairs(sc, theta, t, rjaw, slack, cos_g, sin_g)
    if len(kind_p):
        cf = pair_coefficients(sc, kind_p, i_p, j_p)
        th_p, t_p = theta[r_p].T, t[r_p].T  # (G, P) grid of each pair's regime
        f = event_cs(cf, cos_g[r_p].T, sin_g[r_p].T, t_p)  # (G, P)
        live = live_functions(f, tol.min_segment_length)
        cell, pb = sign_brackets(f, tol.min_segment_length, live)
        pt, pd = dip_brackets(f, tol.min_segment_length, live)
        # sign changes on the grid are refined whatever the edge (on small scenes the root
        # iterations cost less than a foot test that would drop some of them)
        lo_l, hi_l = [th_p[cell, pb]], [th_p[cell + 1, pb]]
        flo_l, fhi_l, idx_l = [f[cell, pb]], [f[cell + 1, pb]], [pb]
        if len(pd):  # dips whose crossing cannot lie on the edge need no extremum search
            infl = pair_inflation(sc, kind_p[pd], r_p[pd], i_p[pd], theta, t, step, slack)
            lo_d, hi_d = th_p[pt - 1, pd], th_p[pt + 1, pd]
            on_edge = may_meet_edge(cf[:, pd], lo_d, hi_d, t_p[pt - 1, pd], t_p[pt + 1, pd], infl)
            pd_k, pt_k = pd[on_edge], pt[on_edge]
            lo_d, hi_d = lo_d[on_edge], hi_d[on_edge]
        else:
            pd_k = pd
        if len(pd_k):  # a possible dip through zero between grid points: find the extremum
            cf_d, t_d = cf[:, pd_k], motion.for_regimes(r_p[pd_k])
            sign = np.sign(f[pt_k, pd_k])

            def fdip(th: Array, cf_d: Array = cf_d, t_d: _TrigTranslation = t_d) -> Array:
                c, s = np.cos(th), np.sin(th)
                return event_cs(cf_d, c, s, t_d(th, c, s))

            x, fx = golden_extremum(fdip, lo_d, hi_d, sign, GOLDEN_ITERS)
            c = np.sign(fx) != sign
            if c.any():
                lo_l += [lo_d[c], x[c]]
                hi_l += [x[c], hi_d[c]]
                flo_l += [f[pt_k - 1, pd_k][c], fx[c]]
                fhi_l += [fx[c], f[pt_k + 1, pd_k][c]]
                idx_l += [pd_k[c], pd_k[c]]
        sel = np.concatenate(idx_l)
        if len(sel):
            jaw_s, cf_s, t_s = rjaw[r_p[sel]], cf[:, sel], motion.for_regimes(r_p[sel])

            def fsel(th: Array) -> Array:
                c, s = np.cos(th), np.sin(th)
                return event_cs(cf_s, c, s, t_s(th, c, s))

            roots = illinois(
                fsel,
                np.concatenate(lo_l),
                np.concatenate(hi_l),
                np.concatenate(flo_l),
                np.concatenate(fhi_l),
                xtol,
            )
            # only crossings of the edge itself change the overlap (line crossings elsewhere do not)
            c_r, s_r = np.cos(roots), np.sin(roots)
            inside = foot_inside(cf_s, c_r, s_r, t_s(roots, c_r, s_r), slack)
            ev_theta, ev_jaw = roots[inside], jaw_s[inside]
            # the piece of each event: of the jaw edge (kind 1) or of the jaw vertex (kind 2)
            k_in = sel[inside]
            one = kind_p[k_in] == 1
            ev_piece = np.empty(len(k_in), dtype=np.intp)
            ev_piece[one] = sc.e_piece[j_p[k_in[one]]]
            ev_piece[~one] = sc.w_piece[i_p[k_in[~one]]]
    # per jaw: cells between all its events
    bounds_l, n_ev = [], []
    for s in range(n_jaws):
        ev = sorted_unique(ev_theta[ev_jaw == s])
        ev = ev[(ev > 0.0) & (ev < theta_f)]
        n_ev.append(len(ev))
        bounds = np.concatenate([[0.0], ev, [theta_f]])
        if len(bounds) > 2:  # merge events closer than the root tolerance
            keep = np.concatenate([[True], np.diff(bounds) > xtol])
            keep[-1] = True
            bounds = bounds[keep]
        bounds_l.append(bounds)
    rows_l: list[tuple[NDArray[np.bool_], int]] = []
    n_rows = sum(len(b) + 1 for b in bounds_l)
    if n_rows * len(sc.pieces) * len(sc.body) <= _DIRECT_MAX:
        # small scenes: every piece at theta = 0, each jaw cell's midpoint and theta_f, one call
        probes_l = [np.concatenate([[0.0], 0.5 * (b[:-1] + b[1:]), [theta_f]]) for b in bounds_l]
        probe_jaw = np.repeat(np.arange(n_jaws, dtype=np.intp), [len(p) for p in probes_l])
        probe = np.concatenate(probes_l)
        hit_all = pieces_overlap(sc, probe, t_of(probe, probe_jaw))
        for s in range(n_jaws):
            rows = hit_all[probe_jaw == s][:, sc.piece_jaw == s]
            n_cells = len(rows) - 2
            if stop_at_first:
                n_cells = _first_interval_cells(rows)
                rows = np.concatenate([rows[: n_cells + 1], rows[-1:]])
            rows_l.append((rows, n_cells))
    else:
        # per piece: cells between that piece's events, probed at theta = 0, their midpoints
        # and theta_f (the overlap with a piece only changes at events of its own pairs, §8.2),
        # evaluated on demand (``_Probes``); the jaw's rows read each piece's status there
        pr = _Probes(sc, _piece_bounds(ev_theta, ev_piece, len(sc.pieces), theta_f, xtol), t_of)
        for s in range(n_jaws):
            mine = np.flatnonzero(sc.piece_jaw == s)
            mids = 0.5 * (bounds_l[s][:-1] + bounds_l[s][1:])
            if stop_at_first:
                rows_l.append(pr.first_interval(mine, mids))
            else:
                rows_l.append((pr.rows(mine, mids), len(mids)))
    out = []
    for s, jaw in enumerate(jaws):
        hit_pieces, n_cells = rows_l[s]
        out.append(
            _classify(
                part,
                sc.pieces,
                sc.piece_jaw == s,
                jaw.side,
                bounds_l[s][: n_cells + 1],
                hit_pieces,
                labels_all[s],
                trs[s],
                n_ev[s],
                depth_samples,
                theta_f,
                stop_at_first,
            )
        )
    return tuple(out)


def _first_interval_cells(rows: NDArray[np.bool_]) -> int:
    """Cells up to the end of the first collision interval (the first cell clear again after a
    hit at theta = 0 or in a cell), all when none ends; ``rows`` as for :func:`_classify`."""
    any_hit: NDArray[np.bool_] = np.asarray(rows.any(axis=1), dtype=bool)
    cells = any_hit[1:-1]
    start = 0
    if not any_hit[0]:
        hits = np.flatnonzero(cells)
        if not len(hits):
            return len(cells)
        start = int(hits[0])
    clear = np.flatnonzero(~cells[start:])
    return start + int(clear[0]) + 1 if len(clear) else len(cells)


@dataclass(frozen=True, slots=True)
class _PieceBounds:
    """Each piece's own cells (bounds ``th`` grouped by piece, theta ascending) and their probes:
    theta = 0 for every piece, the midpoint of every cell, theta_f for every piece, in that
    order (``probe``, ``probe_piece``)."""

    th: Array  # (B,) kept bounds, grouped by piece (0 first, theta_f last in each group)
    pk: NDArray[np.intp]  # (B,) piece of each bound
    cell_probe: NDArray[np.intp]  # (B,) probe index of the cell starting at bound k (-1: last)
    probe: Array  # (K,) probe angles, rad
    probe_piece: NDArray[np.intp]  # (K,)
    n_pieces: int
    span: float  # group stride of the search key (> theta_f)

    def probe_ids(self, pieces: NDArray[np.intp], mids: Array) -> NDArray[np.intp]:
        """(len(mids), len(pieces)) index of the probe giving each piece's status at each of
        ``mids`` (angles strictly inside (0, theta_f))."""
        key = self.pk * self.span + self.th
        q = (pieces[None, :] * self.span + mids[:, None]).reshape(-1)
        pos = np.searchsorted(key, q, side="right") - 1
        out: NDArray[np.intp] = self.cell_probe[pos].reshape(len(mids), len(pieces))
        return out


class _Probes:
    """Overlap of the part with each piece at the probes of :class:`_PieceBounds`, evaluated on
    demand (once each); theta = 0 and theta_f of every piece up front."""

    def __init__(
        self, sc: Scene, pb: _PieceBounds, t_of: Callable[[Array, NDArray[np.intp]], Array]
    ) -> None:
        self.sc, self.pb, self.t_of = sc, pb, t_of
        k, p = len(pb.probe), pb.n_pieces
        self.hit = np.zeros(k, dtype=bool)
        self.known = np.zeros(k, dtype=bool)
        self.f0 = np.concatenate([np.arange(p), np.arange(k - p, k)]).astype(np.intp)
        self._eval(self.f0)

    def _eval(self, ids: NDArray[np.intp]) -> None:
        ids = ids[~self.known[ids]]
        if len(ids) > 1:
            ids = sorted_unique(ids.astype(np.float64)).astype(np.intp)
        if not len(ids):
            return
        th, pc = self.pb.probe[ids], self.pb.probe_piece[ids]
        self.hit[ids] = piece_overlap(self.sc, th, self.t_of(th, self.sc.piece_jaw[pc]), pc)
        self.known[ids] = True

    def _ends(self, pieces: NDArray[np.intp]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        p = self.pb.n_pieces
        return self.hit[pieces], self.hit[len(self.pb.probe) - p + pieces]

    def rows(self, pieces: NDArray[np.intp], mids: Array) -> NDArray[np.bool_]:
        """(2 + len(mids), len(pieces)) status rows: theta = 0, each of ``mids``, theta_f."""
        out = np.empty((len(mids) + 2, len(pieces)), dtype=bool)
        out[0], out[-1] = self._ends(pieces)
        if len(mids):
            ids = self.pb.probe_ids(pieces, mids)
            self._eval(ids.reshape(-1))
            out[1:-1] = self.hit[ids]
        return out

    def first_interval(
        self, pieces: NDArray[np.intp], mids: Array
    ) -> tuple[NDArray[np.bool_], int]:
        """Rows as :meth:`rows` for the cells up to the end of the first collision interval
        (the first cell clear again after a hit), evaluated in chunks of cells in theta order
        and stopped there; and the number of cells covered (all when no collision ends).

        The last row is the theta_f row, meaningful only when every cell is covered."""
        h0, hf = self._ends(pieces)
        started = bool(h0.any())
        done = 0
        chunk = _FIRST_CHUNK
        parts = []
        while done < len(mids):
            sl = slice(done, min(done + chunk, len(mids)))
            ids = self.pb.probe_ids(pieces, mids[sl])
            self._eval(ids.reshape(-1))
            rows = self.hit[ids]
            parts.append(rows)
            any_hit: NDArray[np.bool_] = np.asarray(rows.any(axis=1), dtype=bool)
            done = sl.stop
            clear: NDArray[np.intp] = np.empty(0, dtype=np.intp)
            if started:
                clear = np.flatnonzero(~any_hit)
            else:
                first = np.flatnonzero(any_hit)
                if len(first):
                    started = True
                    f0 = int(first[0])
                    clear = f0 + np.flatnonzero(~any_hit[f0:])
            if len(clear):  # the first interval ends at this cell: stop
                done = sl.start + int(clear[0]) + 1
                parts[-1] = rows[: int(clear[0]) + 1]
                break
            chunk *= 2
        cells = np.concatenate(parts) if parts else np.empty((0, len(pieces)), dtype=bool)
        out = np.empty((len(cells) + 2, len(pieces)), dtype=bool)
        out[0], out[1:-1], out[-1] = h0, cells, hf
        return out, done


def _piece_bounds(
    ev_theta: Array, ev_piece: NDArray[np.intp], n_pieces: int, theta_f: float, xtol: float
) -> _PieceBounds:
    """Cells of every piece between its own events in (0, theta_f), events closer than xtol
    merged as for the jaw (the first of a run is kept), and their probes."""
    inside = (ev_theta > 0.0) & (ev_theta < theta_f)
    ar = np.arange(n_pieces, dtype=np.intp)
    th = np.concatenate([np.zeros(n_pieces), ev_theta[inside], np.full(n_pieces, theta_f)])
    pk = np.concatenate([ar, ev_piece[inside], ar])
    order = np.lexsort((th, pk))
    th, pk = th[order], pk[order]
    new = np.empty(len(th), dtype=bool)
    new[0] = True
    np.not_equal(pk[1:], pk[:-1], out=new[1:])
    last = np.empty(len(th), dtype=bool)
    last[-1] = True
    last[:-1] = new[1:]
    keep = new | last
    keep[1:] |= np.diff(th) > xtol
    th, pk, last = th[keep], pk[keep], last[keep]
    cells = np.flatnonzero(~last)
    mids = 0.5 * (th[cells] + th[cells + 1])
    cell_probe = np.full(len(th), -1, dtype=np.intp)
    cell_probe[cells] = n_pieces + np.arange(len(cells), dtype=np.intp)
    probe = np.concatenate([np.zeros(n_pieces), mids, np.full(n_pieces, theta_f)])
    probe_piece = np.concatenate([ar, pk[cells], ar])
    return _PieceBounds(th, pk, cell_probe, probe, probe_piece, n_pieces, 2.0 * theta_f + 1.0)


def _classify(
    part: Array,
    pieces: Sequence[Array],
    mine: NDArray[np.bool_],
    side: Side,
    bounds: Array,
    hit_pieces: NDArray[np.bool_],
    labels: list[str],
    tr: Translation,
    n_events: int,
    depth_samples: int,
    theta_f: float,
    first_only: bool,
) -> JawTrajectory:
    """One jaw's result from its cells (``bounds``) and the probe overlaps (rows: theta = 0,
    each cell's midpoint, theta_f; columns: this jaw's pieces).

    With ``first_only`` the cells may stop at the end of the first collision interval
    (``bounds[-1] < theta_f``; the theta_f row is then not used) and only that interval is
    reported."""
    complete = bool(bounds[-1] == theta_f)
    hit: NDArray[np.bool_] = np.asarray(hit_pieces.any(axis=1), dtype=bool)
    if not complete:
        hit_pieces = hit_pieces[:-1]
        hit = hit[:-1]
        hit_mid = hit[1:]
    else:
        hit_mid = hit[1:-1]
    rows = np.nonzero(hit)[0]
    first = [labels[k] for k in np.nonzero(hit_pieces[rows[0]])[0]] if len(rows) else []
    every = [labels[k] for k in np.nonzero(hit_pieces.any(axis=0))[0]]
    intervals: list[tuple[float, float]] = []
    cells_hit: list[tuple[float, float]] = []
    for a, b, h in zip(bounds[:-1].tolist(), bounds[1:].tolist(), hit_mid.tolist(), strict=True):
        if not h:
            continue
        cells_hit.append((a, b))
        if intervals and intervals[-1][1] == a:
            intervals[-1] = (intervals[-1][0], b)
        else:
            intervals.append((a, b))
    if hit[0] and not (intervals and intervals[0][0] == 0.0):
        intervals.insert(0, (0.0, 0.0))
    if complete and hit[-1] and not (intervals and intervals[-1][1] == theta_f):
        intervals.append((theta_f, theta_f))
    if first_only:
        intervals = intervals[:1]
    depth = 0.0
    if intervals:  # the depth proxy of the first collision interval only (a diagnostic)
        a0, b0 = intervals[0]
        first_cells = [(a, b) for a, b in cells_hit if a0 <= a and b <= b0]
        samples: list[float] = [0.0] if hit[0] and a0 == 0.0 else []
        per_cell = max(depth_samples, 1)
        if len(first_cells) * per_cell <= _DEPTH_MAX_POSES:
            for a, b in first_cells:
                samples.extend(np.linspace(a, b, per_cell + 2)[1:-1].tolist())
        else:  # every interior point of the interval lies in one of its colliding cells
            samples.extend(np.linspace(a0, b0, _DEPTH_MAX_POSES + 2)[1:-1].tolist())
        union = shapely.union_all(
            [shapely.Polygon(p) for p, m in zip(pieces, mine, strict=True) if m]
        )
        ths = np.asarray(samples, dtype=np.float64)
        ts = tr(ths)
        depth = max(
            (
                _depth(part, union, float(th_s), float(t_s))
                for th_s, t_s in zip(ths, ts, strict=True)
            ),
            default=0.0,
        )
    ivs = tuple((math.degrees(a), math.degrees(b)) for a, b in intervals)
    return JawTrajectory(
        side=side,
        ok=not ivs,
        fail_theta_deg=ivs[0][0] if ivs else None,
        intervals_deg=ivs,
        max_depth_mm=depth,
        events=n_events,
        blocking=tuple(first),
        features=tuple(every),
    )
