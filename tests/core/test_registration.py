"""Extrusion axis, 2D profile match and datum frame (DESIGN.md §5 step 3)."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import AlignmentError
from core.scan.cloud import voxel_cloud
from core.scan.nominal import nominal_from_design
from core.scan.registration import (
    coarse_pose,
    datum_frame,
    extrusion_axis,
    match_profile,
    profile_basis,
)
from core.scan.synth import SampleOptions, sample_scan, synth_jaw


@pytest.fixture(scope="module")
def nom(seed_design):
    return nominal_from_design(
        seed_design, "right", contact=np.array([5.905, 95.568]), lambda_max=29.318
    )


@pytest.mark.parametrize(
    ("lam", "support", "seed"), [(14.0, True, 1), (0.0, False, 2), (25.0, True, 3)]
)
def test_axis_match_and_datum_recover_the_pose(nom, lam: float, support: bool, seed: int) -> None:
    """End caps (and a support plane) outnumber every wall direction: the axis must still be y."""
    jaw = synth_jaw(nom, lam)
    pts, truth = sample_scan(
        jaw, SampleOptions(n_points=30000, sigma=0.02, support_plane=support), rng=seed
    )
    R, t = np.array(truth["pose"]["R"]), np.array(truth["pose"]["t"])
    vox = voxel_cloud(pts)
    axis, _ = extrusion_axis(vox.normals, points=vox.points, depth=nom.plate.depth)
    assert abs(axis @ (R @ [0.0, 1.0, 0.0])) > np.cos(np.radians(0.2))
    u, v = profile_basis(axis)
    wall = np.abs(vox.normals @ axis) < np.sin(np.radians(5.0))
    m = match_profile(np.c_[vox.points[wall] @ u, vox.points[wall] @ v], nom)
    assert m.inlier_fraction > 0.5
    pose, _, _, (y0, y1) = datum_frame(vox, pts, coarse_pose(axis, m), nom, seed=0)
    # the datum frame maps the scan back to W: compare with the generator's pose
    M = pose.R @ R
    assert np.allclose(M, np.eye(3), atol=1e-3)
    assert abs(M[0, 2]) < 1e-4  # the in-profile rotation comes from D1 (84 mm lever)
    w_true = np.array([40.0, 10.0, 50.0])
    w = pose.R @ (R @ w_true + t) + pose.t
    assert np.allclose(w[[0, 2]], w_true[[0, 2]], atol=0.01)
    assert y1 - y0 == pytest.approx(nom.plate.depth, abs=0.1)


def test_unseen_datum_face_is_an_alignment_error(nom) -> None:
    jaw = synth_jaw(nom, 10.0)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=30000, sigma=0.02, unseen=("D1",)), rng=4)
    vox = voxel_cloud(pts)
    axis, _ = extrusion_axis(vox.normals, points=vox.points, depth=nom.plate.depth)
    u, v = profile_basis(axis)
    wall = np.abs(vox.normals @ axis) < np.sin(np.radians(5.0))
    m = match_profile(np.c_[vox.points[wall] @ u, vox.points[wall] @ v], nom)
    with pytest.raises(AlignmentError, match="D1"):
        datum_frame(vox, pts, coarse_pose(axis, m), nom, seed=0)
