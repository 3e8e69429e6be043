"""Open3D adapter for the coarse stages (DESIGN.md §5 step 2, STYLE.md Open3D note).

Only the *voxel* cloud is cleaned and gets normals: on 1 M points statistical outlier
removal and normal estimation would cost seconds, and the full-density points enter only
the band-limited least-squares refits of :mod:`core.scan.fitting`. Open3D (its compiled core,
:mod:`core.scan._open3d`) is loaded inside the functions. Its RANSAC is seeded
(``o3d.utility.random.seed``) and only *finds* faces; the decision is a deterministic refit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.errors import InsufficientPointsError
from core.scan._open3d import open3d_core
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points3D

__all__ = ["VoxelCloud", "capped_sample", "ransac_plane", "subset", "voxel_cloud"]


@dataclass(frozen=True, slots=True)
class VoxelCloud:
    """Cleaned coarse cloud: ``points`` (k, 3) mm and unit ``normals`` (k, 3), unoriented."""

    points: Points3D
    normals: Points3D
    n_removed: int


def capped_sample(
    points: Points3D, budget: int, cell: float, max_cells: int = 8_000_000
) -> NDArray[np.int64]:
    """Indices of at most ~``budget`` points that keep every region's share (issue 12).

    The scan's bounding box is cut into cubic cells of ``cell`` mm (larger when that would
    exceed ``max_cells``); every cell keeps at most ``c`` of its points, ``c`` the largest cap
    whose total stays within ``budget``. A dense table or end cap therefore gives up points
    first, and a small face seen by few points (a 10 x 20 mm datum D2) keeps all of them - a
    regular stride thins every face alike. Within a cell the kept points are an evenly spread,
    deterministic subset (Knuth's multiplicative hash of the point index against the cell's keep
    fraction). Returns sorted int64 indices (all points when ``len(points) <= budget``).
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n <= budget:
        return np.arange(n, dtype=np.int64)
    probe = p[:: max(1, n // 20000)]  # the box from a probe; cells clip the rest
    lo = probe.min(axis=0)
    span = np.maximum(probe.max(axis=0) - lo, 1e-9)
    c = float(cell)
    while float(np.prod(np.floor(span / c) + 1)) > max_cells:
        c *= 1.5
    dims = (np.floor(span / c) + 1).astype(np.int64)
    flat = np.zeros(n, dtype=np.int64)
    for i in range(3):  # column by column: no (n, 3) temporaries
        qi = ((p[:, i] - lo[i]) * (1.0 / c)).astype(np.int32)
        np.clip(qi, 0, int(dims[i]) - 1, out=qi)
        if i:
            flat *= int(dims[i])
        flat += qi
    counts = np.bincount(flat, minlength=int(np.prod(dims)))
    occ = np.sort(counts[counts > 0])
    # the largest cap c with sum(min(count, c)) <= budget (occ sorted ascending): with c
    # between occ[j] and occ[j + 1] the total is csum[j] + c (m - j - 1)
    csum = np.cumsum(occ)
    m = len(occ)
    tot_at = csum - occ + occ * (m - np.arange(m))  # total with c = occ[j]
    ok = np.flatnonzero(tot_at <= budget)
    if len(ok) == 0:
        cap = budget / m
    else:
        j = int(ok[-1])
        cap = float(occ[j]) if j == m - 1 else (budget - float(csum[j])) / (m - j - 1)
        cap = max(cap, float(occ[j]))
    frac = cap / counts[flat]
    # Knuth's multiplicative hash of the index: an evenly spread, deterministic sequence
    u = np.arange(n, dtype=np.uint32) * np.uint32(2654435761)
    return np.asarray(np.flatnonzero(u < frac * 4294967296.0), dtype=np.int64)


def voxel_cloud(points: Points3D, tol: Tolerances = DEFAULT_TOL) -> VoxelCloud:
    """Voxel-downsample, remove statistical outliers and estimate normals (§5 step 2).

    At most ``tol.coarse_points`` points are kept first by :func:`capped_sample` (cells of
    ``tol.coarse_cell`` mm: every face keeps its share, issue 12), then voxels of
    ``tol.voxel_size`` mm, statistical outlier removal (``outlier_nb``, ``outlier_std``) and
    normals from neighbours within ``normal_radius``. Deterministic (no randomness).
    """
    o3d = open3d_core()

    pts = np.asarray(points, dtype=np.float64)
    keep = capped_sample(pts, tol.coarse_points, tol.coarse_cell)
    sub = np.array(pts if len(keep) == len(pts) else pts[keep], dtype=np.float64, order="C")
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(sub))
        vox = pc.voxel_down_sample(tol.voxel_size)
        n_vox = len(vox.points)
        clean, _ = vox.remove_statistical_outlier(tol.outlier_nb, tol.outlier_std)
        if len(clean.points) < tol.min_face_points * 4:
            raise InsufficientPointsError(
                f"only {len(clean.points)} voxel points after cleaning: the scan is too sparse"
            )
        clean.estimate_normals(
            o3d.geometry.KDTreeSearchParamHybrid(radius=tol.normal_radius, max_nn=20)
        )
    vp = np.asarray(clean.points, dtype=np.float64).copy()
    vn = np.asarray(clean.normals, dtype=np.float64).copy()
    vp.setflags(write=False)
    vn.setflags(write=False)
    return VoxelCloud(vp, vn, n_vox - len(vp))


def subset(vox: VoxelCloud, mask: np.ndarray) -> VoxelCloud:
    """The voxel points (and normals) where ``mask`` is true (a scene's jaw component)."""
    vp = np.ascontiguousarray(vox.points[mask])
    vn = np.ascontiguousarray(vox.normals[mask])
    vp.setflags(write=False)
    vn.setflags(write=False)
    return VoxelCloud(vp, vn, vox.n_removed)


def ransac_plane(
    points: Points3D, *, distance: float, iterations: int, seed: int
) -> tuple[Array, Array] | None:
    """Seeded Open3D RANSAC plane (``segment_plane``) on (k, 3) points.

    Returns (plane [a, b, c, d] with unit normal, inlier indices) or None when fewer than
    three points are given.
    """
    o3d = open3d_core()

    p = np.array(points, dtype=np.float64, order="C")
    if len(p) < 3:
        return None
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        o3d.utility.random.seed(seed)
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p))
        plane, inl = pc.segment_plane(
            distance_threshold=distance, ransac_n=3, num_iterations=iterations, probability=1.0
        )
    return np.asarray(plane, dtype=np.float64), np.asarray(inl, dtype=np.int64)
