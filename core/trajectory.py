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
vectorised Illinois iteration to ``tol.root_xtol_deg``. The overlap is tested (separating-axis test of
the convex eroded part against each convex jaw piece) at theta = 0, at theta_f and
at the midpoint of every inter-event interval. With the erosion the contact pair
(A against its own contact edge) is a constant tol_pen, never a root; for
tol_pen = 0 functions that vanish on a whole regime (|f| <= tol.min_segment_length
on its grid) are dropped, which is the §8.2 exclusion.

Dips: two roots of one function inside one grid cell (a vertex entering and leaving
between samples) show no sign change; at every discrete extremum toward zero a
vectorised golden-section search on the two adjacent cells finds the extremum and,
if it crosses zero, splits the pair into two brackets.

The scene, overlap test and root machinery live in ``core.sweep``. The quasi-vertex test of
the paper (§8.3) lives in ``core.quasi_vertex`` (a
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
from core.geometry import _linspace, _sorted_unique
from core.sweep import (
    _GOLDEN_ITERS,
    _brackets,
    _candidate_pairs,
    _check_polygon,
    _coeffs,
    _dips,
    _event_values,
    _foot_inside,
    _golden_extremum,
    _illinois,
    _may_meet_edge,
    _overlap,
    _pair_inflation,
    _pose,
    _regimes,
    _scene,
    erode_convex,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Side

__all__ = [
    "JawTrajectory",
    "TrajectoryResult",
    "Translation",
    "combine_trajectories",
    "erode_convex",
    "trajectory_clearance",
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
        Maximal collision intervals.
    max_depth_mm : float
        Depth proxy (§8.1): max over sampled theta and over vertices of
        part ∩ jaw of the larger distance to the two boundaries; 0 when clear.
    events : int
        Number of events found (diagnostic of the §8.2 method).
    blocking : tuple of str
        Jaw pieces the part meets at the first collision (the feature that blocks).
    features : tuple of str
        Every jaw piece the part meets somewhere on [0, theta_f].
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


def _depth(part_vertices: Array, jaw_union: Any, theta: float, t: float) -> float:
    """Depth proxy of §8.1 at one pose (un-eroded part)."""
    q = _pose(part_vertices, np.array([theta]), np.array([t]))[0]
    poly = shapely.Polygon(q)
    inter = poly.intersection(jaw_union)
    if inter.is_empty or inter.area <= 0.0:
        return 0.0
    pts = shapely.get_coordinates(inter.boundary)
    if len(pts) == 0:
        return 0.0
    mp = shapely.points(pts)
    d1 = shapely.distance(mp, poly.exterior)
    d2 = shapely.distance(mp, jaw_union.boundary)
    return float(np.max(np.maximum(d1, d2)))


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
    tol: Tolerances = DEFAULT_TOL,
) -> JawTrajectory:
    """Trajectory clearance of one jaw (MECHANICS.md §8.1 by the §8.2 event method).

    Parameters
    ----------
    part_vertices : (n, 2) float, mm
        Part polygon in the body frame (initial pose), convex, CCW, v_1 = P = 0.
    jaw_pieces : sequence of (k, 2) float, mm
        Convex pieces of J_X in the jaw frame (= W at the final grasp), e.g.
        ``core.design.module_polygons``; orientation is normalised to CCW.
    translation : callable
        t_X(theta): (k,) theta in **radians** -> (k,) translation in mm of the part
        in jaw X's frame (MECHANICS §3, ``core.kinematics``); must accept arrays.
    theta_f_deg : float, degrees
        Final orientation.
    side : "right" | "left"
        Label of the jaw (reported only).
    breakpoints_deg : sequence of float, degrees
        Regime boundaries in (0, theta_f) where dt/dtheta jumps (contact-edge
        switches of this jaw's contact); values outside are ignored.
    depth_samples : int
        Poses per colliding inter-event interval at which the depth proxy is
        evaluated.
    piece_labels : sequence of str, optional
        One name per jaw piece (e.g. "R1", "R2", "plate") for ``blocking``/``features``;
        default "piece k".
    tol : Tolerances
        ``tol_pen`` (erosion), ``grid_per_regime``, ``root_xtol_deg``,
        ``min_segment_length`` (identically-zero event functions).

    Returns
    -------
    JawTrajectory
    """
    if not (math.isfinite(theta_f_deg) and theta_f_deg > 0.0):
        raise GeometryError(f"theta_f_deg must be positive, got {theta_f_deg!r}")
    part = _check_polygon(part_vertices, "part")
    sc = _scene(part, jaw_pieces, tol.tol_pen)
    theta_f = math.radians(theta_f_deg)
    xtol = math.radians(tol.root_xtol_deg)
    g = max(int(tol.grid_per_regime), 2)

    def tr(theta: Array) -> Array:
        out = np.asarray(translation(theta), dtype=np.float64)
        if out.shape != theta.shape:
            raise GeometryError(f"translation returned shape {out.shape}, expected {theta.shape}")
        if not np.isfinite(out).all():
            bad = float(np.degrees(theta[~np.isfinite(out)][0]))
            raise GeometryError(f"t_X is undefined at theta = {bad:.4f} deg (contact lost?)")
        return out

    regimes = _regimes(theta_f, breakpoints_deg)
    grids = [_linspace(a, b, g + 1) for a, b in regimes]
    all_theta = np.concatenate(grids)
    all_t = tr(all_theta)
    events: list[Array] = []
    offset = 0
    slack = max(tol.tol_pen, tol.min_segment_length)
    for grid in grids:
        k = len(grid)
        tg = all_t[offset : offset + k]
        offset += k
        kind_p, i_p, j_p, step_p = _candidate_pairs(sc, grid, tg, slack)
        if len(kind_p) == 0:
            continue
        cf = _coeffs(sc, kind_p, i_p, j_p)
        f = _event_values(cf, grid[:, None], tg[:, None])  # (G, P)
        cell, pb = _brackets(f, tol.min_segment_length)
        lo_l, hi_l, flo_l, fhi_l, idx_l = [], [], [], [], []
        if len(cell):
            lo_l.append(grid[cell])
            hi_l.append(grid[cell + 1])
            flo_l.append(f[cell, pb])
            fhi_l.append(f[cell + 1, pb])
            idx_l.append(pb)
        pt, pd = _dips(f, tol.min_segment_length)
        if len(pt):  # a dip whose crossing cannot lie on the edge needs no extremum search
            on_edge = _may_meet_edge(
                sc,
                kind_p[pd],
                i_p[pd],
                j_p[pd],
                grid[pt - 1],
                grid[pt + 1],
                tg[pt - 1],
                tg[pt + 1],
                _pair_inflation(sc, kind_p[pd], i_p[pd], grid, tg, step_p, slack),
            )
            pt, pd = pt[on_edge], pd[on_edge]
        if len(pt):  # a possible dip through zero between grid points: find the extremum
            cf_d = cf[:, pd]
            lo, hi = grid[pt - 1], grid[pt + 1]
            sign = np.sign(f[pt, pd])

            def fdip(th: Array, cf_d: Array = cf_d) -> Array:
                return _event_values(cf_d, th, tr(th))

            x, fx = _golden_extremum(fdip, lo, hi, sign, _GOLDEN_ITERS)
            crossed = np.sign(fx) != sign
            if crossed.any():
                c = crossed
                lo_l += [lo[c], x[c]]
                hi_l += [x[c], hi[c]]
                flo_l += [f[pt - 1, pd][c], fx[c]]
                fhi_l += [fx[c], f[pt + 1, pd][c]]
                idx_l += [pd[c], pd[c]]
        if not lo_l:
            continue
        sel = np.concatenate(idx_l)
        cf_s = cf[:, sel]

        def fsel(th: Array, cf_s: Array = cf_s) -> Array:
            return _event_values(cf_s, th, tr(th))

        roots = _illinois(
            fsel,
            np.concatenate(lo_l),
            np.concatenate(hi_l),
            np.concatenate(flo_l),
            np.concatenate(fhi_l),
            xtol,
        )
        # only crossings of the edge itself change the overlap (line crossings elsewhere do not)
        inside = _foot_inside(sc, kind_p[sel], i_p[sel], j_p[sel], roots, tr(roots), slack)
        events.append(roots[inside])
    ev = _sorted_unique(np.concatenate(events)) if events else np.empty(0)
    ev = ev[(ev > 0.0) & (ev < theta_f)]
    bounds = np.concatenate([[0.0], ev, [theta_f]])
    if len(bounds) > 2:  # merge events closer than the root tolerance
        keep = np.concatenate([[True], np.diff(bounds) > xtol])
        keep[-1] = True
        bounds = bounds[keep]
    mids = 0.5 * (bounds[:-1] + bounds[1:])
    probe = np.concatenate([[0.0], mids, [theta_f]])
    hit_pieces = _overlap(sc, probe, tr(probe))
    hit: NDArray[np.bool_] = np.asarray(hit_pieces.any(axis=1), dtype=bool)
    hit_mid = hit[1:-1]
    labels = (
        [str(x) for x in piece_labels]
        if piece_labels is not None
        else [f"piece {k}" for k in range(len(sc.pieces))]
    )
    if len(labels) != len(sc.pieces):
        raise GeometryError(f"{len(labels)} piece labels for {len(sc.pieces)} jaw pieces")
    rows = np.nonzero(hit)[0]
    first = [labels[k] for k in np.nonzero(hit_pieces[rows[0]])[0]] if len(rows) else []
    every = [labels[k] for k in np.nonzero(hit_pieces.any(axis=0))[0]]
    intervals: list[tuple[float, float]] = []
    cells_hit: list[tuple[float, float]] = []
    for a, b, h in zip(bounds[:-1], bounds[1:], hit_mid, strict=True):
        if not h:
            continue
        cells_hit.append((float(a), float(b)))
        if intervals and intervals[-1][1] == a:
            intervals[-1] = (intervals[-1][0], float(b))
        else:
            intervals.append((float(a), float(b)))
    if hit[0] and not (intervals and intervals[0][0] == 0.0):
        intervals.insert(0, (0.0, 0.0))
    if hit[-1] and not (intervals and intervals[-1][1] == theta_f):
        intervals.append((theta_f, theta_f))
    depth = 0.0
    if intervals:
        union = shapely.union_all([shapely.Polygon(p) for p in sc.pieces])
        samples: list[float] = [0.0] if hit[0] else []
        for a, b in cells_hit:
            samples.extend(np.linspace(a, b, max(depth_samples, 1) + 2)[1:-1].tolist())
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
        events=len(ev),
        blocking=tuple(first),
        features=tuple(every),
    )
