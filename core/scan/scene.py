"""Find the jaw in a scanned scene (issue 12; DESIGN.md §5 step 3, "Real scans are scenes").

A station's scan holds the surface plate the jaw stands on, the vise or clamps that hold it
and whatever else was in the field of view. Before the size of the scan is judged:

1. **dominant planes** are found by seeded RANSAC on the voxel cloud; a plane whose inliers
   span more than ``tol.scene_plane_factor`` times the jaw's extent cannot be a face of the jaw
   (a support plate, a vise face) and is removed (up to ``tol.scene_max_planes``; smaller
   planes found on the way are kept and left out of the following searches);
2. the rest is split into **connected components** (Open3D DBSCAN, ``tol.scene_cluster_eps``);
3. the component that **matches the nominal** is kept: among the components whose robust
   extent fits the jaw's (the ratio window of the units check), the one with the most voxel
   points, or - where several come close - the best by a caller's score (the coarse profile
   match), so that clutter the size of the jaw cannot be taken for it.

The removed planes are kept (:class:`ScenePlane`, least-squares fitted on their voxel inliers
near the jaw): one that coincides with a datum face the scan did not capture is that datum's
simulator (ISO 5459; :mod:`core.scan.registration`). Deterministic (RANSAC seeded).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from core.errors import ScanUnitsError
from core.scan._open3d import open3d_core
from core.scan.cloud import ransac_plane
from core.scan.formats import check_scan_extent
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points3D

__all__ = [
    "ScenePlane",
    "SceneSplit",
    "check_scene_size",
    "extrusion_component",
    "find_jaw",
    "full_density_mask",
    "isolate_jaw",
]

Mask = NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class ScenePlane:
    """A removed scene plane (scanner frame): unit ``normal`` and ``offset`` with
    n·p + offset = 0, least-squares fitted on ``n_points`` full-density points within 40 mm of
    the jaw (``support``: at most 5000 of them), their ``rms`` and RMS in-plane ``spread``; the
    robust ``extent`` and box ``lo``, ``hi`` of the connected patch that was removed."""

    normal: Array
    offset: float
    n_points: int
    rms: float
    extent: float
    spread: float
    support: Points3D
    lo: Array
    hi: Array

    def on(self, p: Points3D, distance: float, margin: float) -> Mask:
        """Points within ``distance`` of the plane and within ``margin`` of its patch's box."""
        q = np.asarray(p)
        box = np.all((q >= self.lo - margin) & (q <= self.hi + margin), axis=1)
        return np.asarray(box & (np.abs(self.distance(q)) <= distance))

    def distance(self, p: Points3D) -> Array:
        """Signed distance (mm) of (n, 3) points from the plane."""
        return np.asarray(np.asarray(p) @ self.normal + self.offset, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class SceneSplit:
    """The jaw's voxel points in a scene: ``mask`` over the voxel cloud, the removed
    ``planes``, the number of ``components`` found and the kept one's voxel count;
    ``isolated`` is False when nothing was removed (a free-standing, cropped scan)."""

    mask: Mask
    planes: tuple[ScenePlane, ...]
    components: int
    kept: int
    isolated: bool

    def to_dict(self) -> dict[str, object]:
        """JSON-able summary (the result's ``datum.scene``)."""
        return {
            "planes_removed": len(self.planes),
            "plane_extents_mm": [round(p.extent, 1) for p in self.planes],
            "components": self.components,
            "component_voxels": self.kept,
            "isolated": self.isolated,
        }


def check_scene_size(
    points: Points3D, nominal_extent: float, tol: Tolerances = DEFAULT_TOL
) -> float:
    """The ratio of the scan's robust extent to the jaw's, refusing the wrong units first.

    A scan smaller than the jaw allows is judged by :func:`core.scan.formats.check_scan_extent`
    (metres, inches or not this jaw); one larger may be a scene (the jaw on a table) and is
    judged after :func:`isolate_jaw` - except a scene in metres or inches, which is refused
    here (×1000 or ×25.4 brings it to up to ``scene_size_ratio`` times the jaw).
    """
    pts = np.asarray(points, dtype=np.float64)
    ratio = _extent(pts[:: max(1, len(pts) // 50000)], tol.extent_percentile) / nominal_extent
    if ratio >= tol.extent_ratio_lo:
        return ratio
    for factor, unit in ((1000.0, "metres"), (25.4, "inches")):
        if tol.extent_ratio_hi < ratio * factor <= tol.scene_size_ratio:
            raise ScanUnitsError(
                f"the scan is {ratio * nominal_extent:.4g} units across, a scene of "
                f"{ratio * factor:.1f} times the jaw ({nominal_extent:.1f} mm) in {unit}: "
                f"convert it to millimetres (x{factor:g})"
            )
    check_scan_extent(pts, nominal_extent, tol)
    return ratio


def _extent(p: Points3D, q: float) -> float:
    if len(p) < 2:
        return 0.0
    lo, hi = np.percentile(p, [q, 100.0 - q], axis=0)
    return float(np.linalg.norm(hi - lo))


def _fit_plane(p: Points3D) -> tuple[Array, float, float, float]:
    c = p.mean(axis=0)
    q = p - c
    w, v = np.linalg.eigh(q.T @ q)
    n = v[:, 0]
    d = q @ n
    spread = float(np.sqrt(max(w[2], 0.0) / max(len(p), 1)))
    return n, float(-n @ c), float(np.sqrt(np.mean(d * d))), spread


def find_jaw(
    points: Points3D,
    nominal_extent: float,
    *,
    seed: int = 0,
    score: Callable[[Points3D], float] | None = None,
    tol: Tolerances = DEFAULT_TOL,
) -> tuple[Points3D, SceneSplit]:
    """The full-density points of the jaw in a scene, and how they were found.

    The scene is voxelised at ``tol.scene_voxel`` mm (a 400 mm table at the 1 mm voxels of
    the coarse cloud would be 160 000 points), :func:`isolate_jaw` finds the planes and the
    jaw's component, and the full-density points in (or next to) the component's voxels are
    kept, less those on a removed plane. ``score`` ranks candidate components by their
    full-density points (the pipeline: the coarse profile match).
    """
    o3d = open3d_core()

    from core.scan.cloud import capped_sample

    pts = np.asarray(points, dtype=np.float64)
    keep = capped_sample(pts, tol.coarse_points, 2 * tol.scene_voxel)
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(pts[keep])))
        sv = np.asarray(pc.voxel_down_sample(tol.scene_voxel).points, dtype=np.float64)

    def crop(mask: Mask, planes: tuple[ScenePlane, ...]) -> Points3D:
        sel = pts[full_density_mask(pts, sv[mask], tol.scene_voxel)]
        for pl in planes:
            sel = sel[~pl.on(sel, tol.scene_plane_distance, tol.scene_cluster_eps)]
        return sel

    def comp_score(mask: Mask, planes: tuple[ScenePlane, ...]) -> float:
        return 0.0 if score is None else score(crop(mask, planes))

    split = isolate_jaw(
        sv, nominal_extent, seed=seed, score=None if score is None else comp_score, tol=tol
    )
    if not split.isolated:
        return pts, split
    jaw = crop(split.mask, split.planes)
    if len(jaw) == 0:
        return jaw, split
    # refit the removed planes on the full-density points near the jaw: a plane the jaw
    # stands on is a datum simulator there, and its voxel means are biased by the jaw's walls
    lo, hi = jaw.min(axis=0) - 40.0, jaw.max(axis=0) + 40.0
    near = pts[np.all((pts >= lo) & (pts <= hi), axis=1)]
    refit = []
    for pl in split.planes:
        band = tol.scene_plane_distance
        sel = near[pl.on(near, band, tol.scene_cluster_eps)]
        nn, dd = pl.normal, pl.offset
        rms = spread = 0.0
        for _ in range(2):
            if len(sel) < tol.min_face_points:
                break
            sub = sel[:: max(1, len(sel) // 50000)]
            nn, dd, rms, spread = _fit_plane(sub)
            if nn @ pl.normal < 0:
                nn, dd = -nn, -dd
            band = max(3.0 * rms, 0.05)
            sel = near[np.abs(near @ nn + dd) <= band]
        sup = np.ascontiguousarray(sel[:: max(1, len(sel) // 5000)])
        refit.append(ScenePlane(nn, dd, len(sel), rms, pl.extent, spread, sup, pl.lo, pl.hi))
    split = replace(split, planes=tuple(refit))
    return jaw, split


def isolate_jaw(
    points: Points3D,
    nominal_extent: float,
    *,
    seed: int = 0,
    score: Callable[[Mask, tuple[ScenePlane, ...]], float] | None = None,
    tol: Tolerances = DEFAULT_TOL,
) -> SceneSplit:
    """The points (of a voxelised scene) that are the jaw (module docstring).

    ``nominal_extent`` is the J_max solid's bounding-box diagonal (mm); ``score`` (optional)
    ranks candidate components of about the jaw's size (higher is better; e.g. the fraction of
    their profile on the nominal), called only when more than one candidate comes close.
    """

    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    alive = np.ones(n, dtype=bool)
    pool = np.ones(n, dtype=bool)  # points RANSAC may still use
    planes: list[ScenePlane] = []
    limit = tol.scene_plane_factor * nominal_extent
    for i in range(tol.scene_max_planes):
        idx = np.flatnonzero(pool)
        if len(idx) < 4 * tol.min_face_points:
            break
        found = ransac_plane(
            pts[idx], distance=tol.scene_plane_distance, iterations=tol.ransac_iterations,
            seed=seed + 101 + i,
        )  # fmt: skip
        if found is None:
            break
        _, inl = found
        if len(inl) < tol.min_face_points:
            break
        members = idx[inl]
        pool[members] = False
        # the plane's largest connected patch: a set of points that only happen to lie near
        # one plane across the scene (edges of several objects) is no support plate
        lab = _dbscan(pts[members], tol)
        if len(lab) == 0 or lab.max() < 0:
            continue
        big = int(np.argmax(np.bincount(lab[lab >= 0])))
        patch = members[lab == big]
        ext = _extent(pts[patch], tol.extent_percentile)
        if ext <= limit:
            continue  # a face the jaw's size: kept, searched no more
        # a dominant plane: all its pieces go (the jaw and the vise cut a table into several)
        keep = members[lab >= 0]
        n0, d0, _, _ = _fit_plane(pts[patch])
        lo, hi = pts[keep].min(axis=0), pts[keep].max(axis=0)
        box = np.all(
            (pts >= lo - tol.scene_cluster_eps) & (pts <= hi + tol.scene_cluster_eps), axis=1
        )
        on = box & (np.abs(pts @ n0 + d0) <= tol.scene_plane_distance)
        alive &= ~on
        pool &= ~on
        planes.append(ScenePlane(n0, d0, int(on.sum()), 0.0, ext, 0.0, np.zeros((0, 3)), lo, hi))
    if not planes and n:
        lab = _dbscan(pts, tol)
        n_comp = int(lab.max()) + 1 if len(lab) else 0
        if n_comp <= 1:
            return SceneSplit(np.ones(n, dtype=bool), (), max(n_comp, 1), n, False)
    rest = np.flatnonzero(alive)
    lab_rest = _dbscan(pts[rest], tol) if len(rest) else np.zeros(0, dtype=np.int64)
    labels = np.full(n, -1, dtype=np.int64)
    labels[rest] = lab_rest
    n_comp = int(labels.max()) + 1
    sizes = np.bincount(labels[labels >= 0], minlength=max(n_comp, 1))
    cands: list[tuple[int, int]] = []
    for k in np.argsort(-sizes, kind="stable"):
        if sizes[k] < 4 * tol.min_face_points:
            break
        ratio = _extent(pts[labels == k], tol.extent_percentile) / nominal_extent
        if tol.extent_ratio_lo <= ratio <= tol.extent_ratio_hi:
            cands.append((int(k), int(sizes[k])))
    if not cands:
        best = int(np.argmax(sizes)) if n_comp else -1
    elif score is not None and len(cands) > 1 and cands[1][1] > 0.3 * cands[0][1]:
        close = [c for c in cands if c[1] > 0.3 * cands[0][1]][:3]
        removed = tuple(planes)
        best = max(close, key=lambda c: (score(labels == c[0], removed), c[1]))[0]
    else:
        best = cands[0][0]
    mask = labels == best
    return SceneSplit(mask, tuple(planes), n_comp, int(mask.sum()), True)


def _dbscan(p: Points3D, tol: Tolerances, eps: float | None = None) -> NDArray[np.int64]:
    o3d = open3d_core()

    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.ascontiguousarray(p)))
        lab = pc.cluster_dbscan(
            eps=tol.scene_cluster_eps if eps is None else eps,
            min_points=tol.scene_cluster_min,
            print_progress=False,
        )
    return np.asarray(lab, dtype=np.int64)


def extrusion_component(
    points: Points3D, s: Array, wall: Mask, depth: float, tol: Tolerances = DEFAULT_TOL
) -> Mask | None:
    """The jaw's own voxel points once the extrusion axis is known (``s``: coordinate along
    it, ``wall``: side-wall normals): clutter attached beyond an end face (a clamp bar on the
    top end face, connected through it to its stud) is cut off at the jaw's depth, and what
    was connected only through it falls apart. Returns the mask of the largest connected
    component of the points strictly inside the densest ``depth`` slab of the walls (DBSCAN,
    ``tol.scene_cluster_eps``), widened to the points next to it up to 1 mm past the slab's
    ends (the end faces); None when nothing lies outside the slab."""
    sw = np.sort(s[wall])
    if len(sw) < 2 or sw[-1] - sw[0] <= depth + 2 * tol.normal_radius:
        return None
    ends = np.searchsorted(sw, sw + depth, side="right")
    i = int(np.argmax(ends - np.arange(len(sw))))
    lo, hi = float(sw[i]), float(sw[min(int(ends[i]) - 1, len(sw) - 1)])
    inner = np.flatnonzero((s > lo + 0.5) & (s < hi - 0.5))
    if len(inner) < 4 * tol.min_face_points:
        return None
    lab = _dbscan(points[inner], tol)
    if len(lab) == 0 or lab.max() < 0:
        return None
    big = int(np.argmax(np.bincount(lab[lab >= 0])))
    core_pts = points[inner[lab == big]]
    near = full_density_mask(points, core_pts, tol.scene_cluster_eps / 2)
    return np.asarray(near & (s >= lo - 1.0) & (s <= hi + 1.0))


def full_density_mask(points: Points3D, kept_voxels: Points3D, voxel: float) -> Mask:
    """Mask of the full-density ``points`` that lie within a voxel (``voxel`` mm) of one of
    ``kept_voxels`` (its cell or one of the 26 around it): the component at full density."""
    p = np.asarray(points, dtype=np.float64)
    kv = np.asarray(kept_voxels, dtype=np.float64)
    if len(kv) == 0:
        return np.zeros(len(p), dtype=bool)
    vs = float(voxel)
    lo = kv.min(axis=0) - 2 * vs
    dims = (np.floor((kv.max(axis=0) + 2 * vs - lo) / vs) + 1).astype(np.int64)
    grid = np.zeros(tuple(int(d) for d in dims), dtype=bool)
    q = np.floor((kv - lo) / vs).astype(np.int64)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                grid[q[:, 0] + dx, q[:, 1] + dy, q[:, 2] + dz] = True
    inside = np.ones(len(p), dtype=bool)
    cols = []
    for i in range(3):
        qi = np.floor((p[:, i] - lo[i]) / vs).astype(np.int64)
        inside &= (qi >= 0) & (qi < dims[i])
        cols.append(qi)
    out = np.zeros(len(p), dtype=bool)
    ii = np.flatnonzero(inside)
    out[ii] = grid[cols[0][ii], cols[1][ii], cols[2][ii]]
    return out
