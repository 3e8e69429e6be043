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

from core.errors import InsufficientPointsError
from core.scan._open3d import open3d_core
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points3D

__all__ = ["VoxelCloud", "ransac_plane", "voxel_cloud"]


@dataclass(frozen=True, slots=True)
class VoxelCloud:
    """Cleaned coarse cloud: ``points`` (k, 3) mm and unit ``normals`` (k, 3), unoriented."""

    points: Points3D
    normals: Points3D
    n_removed: int


def voxel_cloud(points: Points3D, tol: Tolerances = DEFAULT_TOL) -> VoxelCloud:
    """Voxel-downsample, remove statistical outliers and estimate normals (§5 step 2).

    A regular stride first keeps at most ``tol.coarse_points`` points (the voxel grid only
    needs coverage), then voxels of ``tol.voxel_size`` mm, statistical outlier removal
    (``outlier_nb``, ``outlier_std``) and normals from neighbours within ``normal_radius``.
    Deterministic (no randomness).
    """
    o3d = open3d_core()

    pts = np.asarray(points, dtype=np.float64)
    step = max(1, int(np.ceil(len(pts) / tol.coarse_points)))
    sub = np.array(pts[::step], dtype=np.float64, order="C")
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
