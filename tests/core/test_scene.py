"""Scenes: the coarse cloud keeps small faces, the jaw is found among the table, the vise,
the clamps and the clutter (core.scan.cloud, core.scan.scene; issue 12)."""

from __future__ import annotations

import numpy as np

from core.scan.cloud import capped_sample, voxel_cloud
from core.tolerances import DEFAULT_TOL


def _table_and_small_face(n_table: int, n_face: int) -> tuple[np.ndarray, np.ndarray]:
    g = np.random.default_rng(0)
    table = np.c_[g.uniform(0, 150, (n_table, 2)), g.normal(0, 0.02, n_table)]
    # a 10 x 20 mm face standing 5 mm above the table, seen by few points per mm²
    face = np.c_[g.uniform(100, 110, n_face), g.uniform(100, 120, n_face), np.full(n_face, 5.0)]
    return np.vstack([table, face]), np.arange(n_table, n_table + n_face)


def test_capped_sample_keeps_a_small_faces_share_under_a_dense_table() -> None:
    pts, face = _table_and_small_face(1_000_000, 1200)
    keep = capped_sample(pts, 200_000, DEFAULT_TOL.coarse_cell)
    assert 150_000 <= len(keep) <= 202_000  # the cap is met on average (hash thinning)
    kept_face = np.intersect1d(keep, face)
    assert len(kept_face) >= 0.95 * len(face)  # a regular stride of 5 would keep 20 %
    # the voxel cloud then covers the face with about one point per mm² (10 x 20 mm)
    vox = voxel_cloud(pts)
    on_face = np.abs(vox.points[:, 2] - 5.0) < 0.5
    assert on_face.sum() >= 150
    stride = pts[:: int(np.ceil(len(pts) / 200_000))]
    assert np.sum(np.abs(stride[:, 2] - 5.0) < 0.5) <= 0.25 * len(face)  # what a stride keeps


def test_capped_sample_is_the_identity_within_the_budget() -> None:
    pts, _ = _table_and_small_face(5000, 100)
    assert np.array_equal(capped_sample(pts, 10_000, 2.0), np.arange(len(pts)))
