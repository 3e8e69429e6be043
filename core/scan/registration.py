"""Scan-to-jaw registration: extrusion axis, 2D profile match, datum frame (DESIGN.md §5 step 3).

1. Extrusion axis: the direction a maximising the count of voxel normals with
   |n·a| < sin(``tol.axis_angle_deg``) (the side walls), searched over a Fibonacci
   hemisphere and refined by the least eigenvector of Σ n nᵀ over those normals. An
   eigenvector of Σ n nᵀ over *all* normals is wrong: the end caps are almost half the surface.
2. 2D match: the side-wall points projected on the plane ⟂ a are matched to the nominal's
   class-invariant profile lines (:meth:`core.scan.nominal.NominalJaw.invariant_lines`) over the
   discrete symmetries (mirror, 12 start rotations) and refined by point-to-line 2D ICP.
3. Datum frame (ISO 5459, 3-2-1): D1 = plate back (primary, fixes x and the profile's
   in-plane rotation), D2 = plate bottom (secondary, z and the remaining tilt), D3 = the
   side-wall extent along y (tertiary; it never changes the profile). Each plane is found by
   seeded RANSAC on the voxel cloud and decided by least squares on full-density points in
   a band. The frame maps D1 to x = x_front ± t and D2 to z = z_lo (DESIGN.md §2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.errors import AlignmentError
from core.scan.cloud import VoxelCloud, ransac_plane
from core.scan.fitting import FailedFit, PlaneFit
from core.scan.nominal import NominalJaw
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Points3D

Mask = NDArray[np.bool_]

__all__ = [
    "InvariantProfile",
    "Pose",
    "ProfileMatch",
    "apply",
    "coarse_pose",
    "datum_frame",
    "datum_planes",
    "extrusion_axis",
    "icp_2d",
    "invariant_samples",
    "match_profile",
    "profile_basis",
    "wall_extent",
    "y_datum",
]


@dataclass(frozen=True, slots=True)
class Pose:
    """Rigid map scan -> W: ``w = R p + t`` (R (3, 3) proper rotation, t (3,), mm)."""

    R: Array
    t: Array

    def then(self, other: Pose) -> Pose:
        """The composition ``other ∘ self``."""
        return Pose(other.R @ self.R, other.R @ self.t + other.t)


def apply(pose: Pose, pts: Points3D) -> Points3D:
    """(n, 3) points mapped by ``pose`` (column arithmetic: no BLAS threads on big clouds)."""
    p = np.asarray(pts, dtype=np.float64)
    out = np.empty((len(p), 3))
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    R, t = pose.R, pose.t
    for i in range(3):
        col = out[:, i]
        np.multiply(x, R[i, 0], out=col)
        col += R[i, 1] * y
        col += R[i, 2] * z
        col += t[i]
    return out


def _fibonacci_hemisphere(k: int) -> Array:
    i = np.arange(k, dtype=np.float64) + 0.5
    z = i / k  # (0, 1]: the upper hemisphere (sign of a is irrelevant)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    r = np.sqrt(1.0 - z * z)
    return np.asarray(np.c_[r * np.cos(phi), r * np.sin(phi), z], dtype=np.float64)


def _refine_axis(n: Array, a: Array, s: float) -> Array:
    for _ in range(4):
        wall = n[np.abs(n @ a) < s]
        if len(wall) < 10:
            break
        _, v = np.linalg.eigh(wall.T @ wall)
        a_new = v[:, 0]
        a = a_new if a_new @ a >= 0 else -a_new
    return np.asarray(a / np.linalg.norm(a))


def _diversity(n: Array, a: Array, s: float) -> int:
    """Distinct wall directions ⟂ a: runs of 5° bins of the in-plane normal angle holding ≥ 2 %."""
    wall = n[np.abs(n @ a) < s]
    if len(wall) == 0:
        return 0
    u, v = profile_basis(a)
    ang = np.mod(np.arctan2(wall @ v, wall @ u), np.pi)
    hist, _ = np.histogram(ang, bins=36, range=(0.0, np.pi))
    occ = hist >= 0.02 * len(wall)
    if occ.all():
        return 1
    # clusters = runs of occupied bins on the circle of unoriented directions
    return int(np.sum(occ & ~np.roll(occ, 1)))


def extrusion_axis(
    normals: Points3D,
    tol: Tolerances = DEFAULT_TOL,
    *,
    points: Points3D | None = None,
    depth: float | None = None,
) -> tuple[Array, int]:
    """(3,) unit extrusion axis and the number of side-wall normals (§5 step 3).

    The count of normals with |n·a| < sin(axis_angle) is maximised over a Fibonacci
    hemisphere. For a jaw only 20 mm deep that count alone is ambiguous: a direction ⟂ the
    end caps also collects the caps (and a support plane) plus the horizontal faces. So
    the best three separated maxima of that count and the three densest normal clusters
    (an end cap's normal is the axis) are refined, and the one whose perpendicular normals
    show the most distinct wall directions wins (the extruded profile has slanted
    contact faces; a cap-and-horizontals "profile" has two directions), then the count.
    With ``points`` and the nominal ``depth`` (mm), a candidate whose wall points span that
    depth along it (within 25 %) is preferred first: it tells the extrusion from the profile's
    own straight directions when the contact faces are short.
    """
    n = np.asarray(normals, dtype=np.float64)
    s = np.sin(np.radians(tol.axis_angle_deg))
    step = max(1, len(n) // 1500)
    sub = n[::step].astype(np.float32)
    dirs = _fibonacci_hemisphere(tol.axis_candidates).astype(np.float32)
    # |n . d| for every (normal, direction) by in-place column arithmetic (no BLAS threads)
    dots = sub[:, 0:1] * dirs[:, 0]
    dots += sub[:, 1:2] * dirs[:, 1]
    dots += sub[:, 2:3] * dirs[:, 2]
    np.abs(dots, out=dots)
    counts = (dots < s).sum(axis=0)
    par = (dots > np.cos(np.radians(tol.axis_angle_deg))).sum(axis=0)
    dirs = dirs.astype(np.float64)
    picked: list[Array] = []
    for score in (counts, par):  # ridge maxima, and the densest normal clusters (end caps)
        order = np.argsort(-score, kind="stable")
        got = 0
        for i in order:
            d = dirs[i]
            if all(abs(float(d @ p)) < np.cos(np.radians(20.0)) for p in picked):
                picked.append(d)
                got += 1
            if got == 3 or score[i] < 0.3 * score[order[0]]:
                break
    best: tuple[tuple[int, int, int], Array] | None = None
    for d in picked:
        a = _refine_axis(n, d, s)
        wall = np.abs(n @ a) < s
        fits_depth = 0
        if points is not None and depth is not None and wall.sum() > 10:
            lo, hi = np.percentile(np.asarray(points)[wall] @ a, [1.0, 99.0])
            fits_depth = int(abs((hi - lo) - depth) < 0.25 * depth)
        key = (fits_depth, _diversity(n, a, s), int(wall.sum()))
        if best is None or key > best[0]:
            best = (key, a)
    assert best is not None
    return best[1], best[0][2]


def invariant_samples(nominal: NominalJaw, spacing: float = 0.25) -> tuple[Points2D, Points2D]:
    """Samples (k, 2) and unit normals (k, 2) of the class-invariant profile lines (W, mm)."""
    pts, nrm = [], []
    for _, a, b in nominal.invariant_lines():
        d = b - a
        length = float(np.hypot(d[0], d[1]))
        k = max(2, int(length / spacing) + 1)
        t = np.linspace(0.0, 1.0, k)[:, None]
        pts.append(a + t * d)
        nrm.append(np.tile(np.array([-d[1], d[0]]) / length, (k, 1)))
    return np.vstack(pts), np.vstack(nrm)


@dataclass(frozen=True, slots=True)
class ProfileMatch:
    """2D map profile (u, v) -> W (x, z): ``w = M s + c``; det M = ±1 (mirror)."""

    M: Array
    c: Array
    inlier_fraction: float
    rms: float
    coarse_fraction: float = float("nan")


def _rot(th: float) -> Array:
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s], [s, c]])


class InvariantProfile:
    """Exact nearest-point queries against a few line segments (the invariant profile);
    ``exclude``: names of :meth:`NominalJaw.invariant_lines` left out (e.g. the contact
    segments, for the best fit on the non-functional faces)."""

    def __init__(self, nominal: NominalJaw, exclude: frozenset[str] = frozenset()) -> None:
        lines = [ln for ln in nominal.invariant_lines() if ln[0] not in exclude]
        self.names = [ln[0] for ln in lines]
        self.a = np.array([ln[1] for ln in lines], dtype=np.float64)
        self.b = np.array([ln[2] for ln in lines], dtype=np.float64)
        d = self.b - self.a
        self.len2 = np.einsum("ij,ij->i", d, d)
        self.d = d
        nrm = np.c_[-d[:, 1], d[:, 0]]
        self.n = nrm / np.sqrt(self.len2)[:, None]

    def query(self, s: Points2D, thr: float) -> tuple[Array, Array, Array]:
        """(distance, nearest point, segment normal) per point; inf beyond ``thr``."""
        L = np.sqrt(self.len2)
        ex, ez = self.d[:, 0] / L, self.d[:, 1] / L
        rx = s[:, 0:1] - self.a[None, :, 0]
        rz = s[:, 1:2] - self.a[None, :, 1]
        t = rx * ex + rz * ez
        tc = np.clip(t, 0.0, L)
        perp = rx * ez - rz * ex
        d2 = perp * perp + (t - tc) ** 2
        j = np.argmin(d2, axis=1)
        rows = np.arange(len(s))
        dd = np.sqrt(d2[rows, j])
        tj = tc[rows, j]
        proj = self.a[j] + tj[:, None] * np.c_[ex[j], ez[j]]
        dd[dd > thr] = np.inf
        return dd, proj, self.n[j]


def icp_2d(
    src: Points2D,
    target: InvariantProfile,
    M: Array,
    c: Array,
    stages: tuple[float, ...],
    iters: int,
) -> tuple[Array, Array]:
    """Point-to-line 2D ICP against the segments; returns the refined (M, c)."""
    for thr in stages:
        for _ in range(iters):
            s = src @ M.T + c
            d, tp, tn = target.query(s, thr)
            ok = np.isfinite(d)
            if ok.sum() < 10:
                break
            sp, tp, tn = s[ok], tp[ok], tn[ok]
            cen = sp.mean(axis=0)
            q = sp - cen
            r = np.einsum("ij,ij->i", sp - tp, tn)
            jac = np.c_[tn[:, 0] * -q[:, 1] + tn[:, 1] * q[:, 0], tn]
            try:
                sol = np.linalg.solve(jac.T @ jac, -(jac.T @ r))
            except np.linalg.LinAlgError:
                break
            R = _rot(float(sol[0]))
            M = R @ M
            c = R @ (c - cen) + cen + sol[1:]
            if abs(sol[0]) < 1e-7 and np.hypot(sol[1], sol[2]) < 1e-5:
                break
    return M, c


def match_profile(
    prof: Points2D, nominal: NominalJaw, tol: Tolerances = DEFAULT_TOL, *, coarse_only: bool = False
) -> ProfileMatch:
    """Match projected side-wall points (n, 2) to the nominal profile (§5 step 3).

    Tries both mirror states and 8 start rotations (45° apart) with the bounding-box centres
    aligned (and, when the best start matches less than ``tol.match_retry_fraction``, the
    four box corners of the best three, so that clutter attached to the jaw cannot decide the
    start); the best four after a coarse ICP get one fine stage, the best (two if close) are
    refined to the end (``coarse_only``: returns the best coarse start, its fraction within
    1 mm, from a shorter coarse ICP). Deterministic.
    """
    target = InvariantProfile(nominal)
    poly = nominal.polygon()
    tc = 0.5 * (poly.min(axis=0) + poly.max(axis=0))
    p = np.asarray(prof, dtype=np.float64)
    step_c = max(1, len(p) // 400)
    step_f = max(1, len(p) // tol.icp_points)
    coarse, fine = p[::step_c], p[::step_f]
    cands = []
    for mirror in (1.0, -1.0):
        F = np.diag([mirror, 1.0])
        for k in range(8):
            M = _rot(k * np.pi / 4.0) @ F
            s = coarse @ M.T
            lo, hi = np.percentile(s, [1, 99], axis=0)
            c = tc - 0.5 * (lo + hi)
            M, c = icp_2d(coarse, target, M, c, (12.0, 6.0, 3.0), 5 if coarse_only else 8)
            d, _, _ = target.query(coarse @ M.T + c, 1.0)
            cands.append((float(np.mean(np.isfinite(d))), k, mirror, M, c))
    cands.sort(key=lambda x: (x[0], -x[1], x[2]), reverse=True)
    if cands[0][0] < tol.match_retry_fraction:
        # clutter attached to the jaw (a clamp bar) stretches the box: the centre start is
        # off by half the clutter, a corner of the box on the jaw's side is not (issue 12)
        plo, phi = poly.min(axis=0), poly.max(axis=0)
        best0 = cands[0][0]
        for _, k, mirror, _, _ in cands[:3]:
            M0 = _rot(k * np.pi / 4.0) @ np.diag([mirror, 1.0])
            s = coarse @ M0.T
            lo, hi = np.percentile(s, [1, 99], axis=0)
            for cx in (0, 1):
                for cz in (0, 1):
                    corner_t = np.array([(plo, phi)[cx][0], (plo, phi)[cz][1]])
                    corner_s = np.array([(lo, hi)[cx][0], (lo, hi)[cz][1]])
                    M, c = icp_2d(
                        coarse, target, M0, corner_t - corner_s, (12.0, 6.0, 3.0),
                        5 if coarse_only else 8,
                    )  # fmt: skip
                    d, _, _ = target.query(coarse @ M.T + c, 1.0)
                    frac = float(np.mean(np.isfinite(d)))
                    # only a clear gain counts: a symmetric plate fits mirrored nearly as well
                    if frac > best0 + tol.side_margin:
                        cands.append((frac, k, mirror, M, c))
        cands.sort(key=lambda x: (x[0], -x[1], x[2]), reverse=True)
    if coarse_only:
        return ProfileMatch(
            M=cands[0][3],
            c=cands[0][4],
            inlier_fraction=cands[0][0],
            rms=float("nan"),
            coarse_fraction=cands[0][0],
        )
    pre = []
    for i, (frac0, _, _, M, c) in enumerate(cands[:4]):
        if frac0 <= 0.0:
            continue
        M, c = icp_2d(fine, target, M, c, (2.0,), tol.icp_iterations)
        d, _, _ = target.query(fine @ M.T + c, 1.0)
        pre.append((float(np.mean(np.isfinite(d))), -i, M, c))
    pre.sort(key=lambda x: (x[0], x[1]), reverse=True)
    best: ProfileMatch | None = None
    for frac1, _, M, c in pre[:2]:
        if best is not None and frac1 < pre[0][0] - 0.05:
            break
        M, c = icp_2d(fine, target, M, c, (0.8, 0.4), tol.icp_iterations)
        d, _, _ = target.query(fine @ M.T + c, tol.align_inlier_dist)
        inl = np.isfinite(d)
        frac = float(inl.mean())
        rms = float(np.sqrt(np.mean(d[inl] ** 2))) if inl.any() else float("inf")
        if best is None or (frac, -rms) > (best.inlier_fraction, -best.rms):
            best = ProfileMatch(
                M=M, c=c, inlier_fraction=frac, rms=rms, coarse_fraction=cands[0][0]
            )
    if best is None:
        raise AlignmentError("the scan's profile matches the nominal jaw nowhere")
    return best


def profile_basis(axis: Array) -> tuple[Array, Array]:
    """Two unit vectors (u, v) completing ``axis`` to a right-handed frame."""
    k = int(np.argmin(np.abs(axis)))
    e = np.zeros(3)
    e[k] = 1.0
    u = np.cross(axis, e)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    return u, v


def coarse_pose(axis: Array, match: ProfileMatch) -> Pose:
    """Scan -> W pose from the extrusion axis and the 2D match (y offset left at 0)."""
    u, v = profile_basis(axis)
    B = np.array([u, v])  # (2, 3): p -> (u, v)
    xz = match.M @ B  # rows: x-hat and z-hat in scan coordinates
    xh, zh = xz[0], xz[1]
    yh = np.cross(zh, xh)
    R = np.array([xh, yh, zh])
    t = np.array([match.c[0], 0.0, match.c[1]])
    return Pose(R, t)


@dataclass(frozen=True, slots=True)
class DatumFit:
    """A datum plane: the least-squares fit in W (coarse) and the band points it used."""

    name: str
    fit: PlaneFit | FailedFit


def _datum_plane(
    name: str,
    vox_w: Points3D,
    nrm_w: Points3D,
    full_w: Points3D,
    region: Mask,
    region_full: Mask,
    axis: int,
    tol: Tolerances,
    seed: int,
) -> PlaneFit | FailedFit:
    cosmin = np.cos(np.radians(tol.face_normal_deg))
    cand = region & (np.abs(nrm_w[:, axis]) > cosmin)
    if cand.sum() < tol.min_face_points:
        return FailedFit(
            f"datum {name}: {int(cand.sum())} voxel points on the face, too few (unseen?)"
        )
    found = ransac_plane(
        vox_w[cand], distance=tol.ransac_distance, iterations=tol.ransac_iterations, seed=seed
    )
    if found is None:
        return FailedFit(f"datum {name}: RANSAC found no plane")
    plane, _ = found
    n = plane[:3] / np.linalg.norm(plane[:3])
    d = plane[3] / np.linalg.norm(plane[:3])
    pts = full_w[region_full]
    fit: PlaneFit | FailedFit = FailedFit(f"datum {name}: no points in the band")
    sub = pts[:: max(1, len(pts) // 20000)]  # band re-selection on a subsample; last fit: all
    dist = np.abs(sub @ n + d)
    for i in range(3):
        cur = pts if i == 2 else sub
        fit = PlaneFit.from_points(cur[dist <= tol.refit_band], min_points=tol.min_face_points)
        if isinstance(fit, FailedFit):
            return FailedFit(f"datum {name}: {fit.reason}")
        dist = np.abs(fit.signed_distance(pts if i == 1 else sub))
    return fit


def datum_planes(
    vox: VoxelCloud,
    full: Points3D,
    coarse: Pose,
    nominal: NominalJaw,
    *,
    seed: int,
    tol: Tolerances = DEFAULT_TOL,
) -> tuple[PlaneFit | FailedFit, PlaneFit | FailedFit]:
    """The datum planes D1 and D2 fitted in the coarse W frame (DESIGN.md §2, §5 step 3), each
    a :class:`PlaneFit` or a :class:`FailedFit` saying why not (unseen, too few points)."""
    pl = nominal.plate
    vw = apply(coarse, vox.points)
    nw = vox.normals @ coarse.R.T
    fw = apply(coarse, full)
    s_wall = np.sin(np.radians(tol.axis_angle_deg))
    wall = np.abs(nw[:, 1]) < s_wall
    if wall.sum() < 2:
        fail = FailedFit("no side-wall points")
        return fail, fail
    y_lo, y_hi = np.percentile(vw[wall, 1], [0.5, 99.5])

    def zin(p: Array) -> Mask:
        return np.asarray(
            (p[:, 2] > pl.z_lo + tol.corner_trim) & (p[:, 2] < pl.z_hi - tol.corner_trim)
        )

    def yin(p: Array) -> Mask:
        return np.asarray((p[:, 1] > y_lo + tol.end_trim) & (p[:, 1] < y_hi - tol.end_trim))

    xb, xf = nominal.x_back, pl.x_front
    srch = 4.0 * tol.face_search
    d1 = _datum_plane(
        "D1",
        vw,
        nw,
        fw,
        (np.abs(vw[:, 0] - xb) < srch) & zin(vw) & yin(vw),
        (np.abs(fw[:, 0] - xb) < srch) & zin(fw) & yin(fw),
        0,
        tol,
        seed,
    )
    x_lo, x_hi = min(xb, xf) + tol.corner_trim, max(xb, xf) - tol.corner_trim

    def xin(p: Array) -> Mask:
        return np.asarray((p[:, 0] > x_lo) & (p[:, 0] < x_hi))

    d2 = _datum_plane(
        "D2",
        vw,
        nw,
        fw,
        (np.abs(vw[:, 2] - pl.z_lo) < srch) & xin(vw) & yin(vw),
        (np.abs(fw[:, 2] - pl.z_lo) < srch) & xin(fw) & yin(fw),
        2,
        tol,
        seed + 1,
    )
    return d1, d2


def wall_extent(
    y: Array, depth: float | None, tol: Tolerances = DEFAULT_TOL
) -> tuple[float, float]:
    """Robust extent (0.5-99.5 %) of side-wall coordinates ``y`` along the extrusion; with the
    nominal ``depth``, only within the densest slab of that depth (+ the normal radius each
    side), so clutter beside an end face (a vise jaw, a clamp) cannot stretch it."""
    ys = np.sort(np.asarray(y, dtype=np.float64))
    if depth is not None and len(ys) > 2:
        width = depth + 2 * tol.normal_radius
        if ys[-1] - ys[0] > width:
            ends = np.searchsorted(ys, ys + width, side="right")
            i = int(np.argmax(ends - np.arange(len(ys))))
            ys = ys[i : int(ends[i])]
    lo, hi = np.percentile(ys, [0.5, 99.5])
    return float(lo), float(hi)


def y_datum(
    pose: Pose, vox: VoxelCloud, tol: Tolerances = DEFAULT_TOL, depth: float | None = None
) -> tuple[Pose, tuple[float, float]]:
    """D3: the y origin at the end face y = 0 where seen (or the support plane it rests on),
    else at the side-wall extent widened by the normal radius (wall normals bend near the
    edges); returns the pose moved so and the side-wall y extent (0, depth) in W. With the
    nominal ``depth`` the wall extent is taken within the jaw's depth (:func:`wall_extent`)."""
    vw2 = apply(pose, vox.points)
    nw2 = vox.normals @ pose.R.T
    wall = np.abs(nw2[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))
    w0, w1 = wall_extent(vw2[wall, 1], depth, tol)
    cap = np.abs(nw2[:, 1]) > np.cos(np.radians(tol.axis_angle_deg))
    mid = 0.5 * (w0 + w1)
    ends = []
    for sel, fallback, sgn in (
        (cap & (vw2[:, 1] < mid), w0, -1.0),
        (cap & (vw2[:, 1] > mid), w1, 1.0),
    ):
        ys = vw2[sel, 1]
        near = ys[np.abs(ys - fallback) < 2 * tol.normal_radius]
        ends.append(
            float(np.median(near))
            if len(near) >= tol.min_face_points
            else fallback + sgn * tol.normal_radius
        )
    y0, y1 = ends
    return Pose(pose.R, pose.t - np.array([0.0, y0, 0.0])), (0.0, float(y1 - y0))


def datum_frame(
    vox: VoxelCloud,
    full: Points3D,
    coarse: Pose,
    nominal: NominalJaw,
    *,
    seed: int,
    tol: Tolerances = DEFAULT_TOL,
) -> tuple[Pose, PlaneFit, PlaneFit, tuple[float, float]]:
    """Datum alignment D1|D2|D3 (DESIGN.md §2, §5 step 3) when both datum faces are captured.

    Returns the refined scan -> W pose, the D1 and D2 plane fits (in the coarse W frame) and
    the side-wall y extent (y_lo, y_hi) in the final frame. The fallbacks for datum faces
    that were not captured are :func:`core.scan.alignment.align`'s.

    Raises
    ------
    AlignmentError
        D1 or D2 is unseen or cannot be fitted.
    """
    d1, d2 = datum_planes(vox, full, coarse, nominal, seed=seed, tol=tol)
    for fit in (d1, d2):
        if isinstance(fit, FailedFit):
            raise AlignmentError(f"datum alignment failed: {fit.reason}")
    assert isinstance(d1, PlaneFit) and isinstance(d2, PlaneFit)
    d1 = d1.orient(np.array([1.0, 0.0, 0.0]))
    d2 = d2.orient(np.array([0.0, 0.0, 1.0]))
    xh = d1.normal
    zh = d2.normal - (d2.normal @ xh) * xh
    zh /= np.linalg.norm(zh)
    yh = np.cross(zh, xh)
    Rd = np.array([xh, yh, zh])
    # x(D1 centroid) = x_back, z(D2 centroid) = z_lo, y keeps the coarse origin.
    td = np.array([nominal.x_back - xh @ d1.centroid, 0.0, nominal.plate.z_lo - zh @ d2.centroid])
    pose, yr = y_datum(coarse.then(Pose(Rd, td)), vox, tol)
    return pose, d1, d2, yr
