"""The synthetic scan generator and its truth (issue 4, STYLE.md §15)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from shapely.geometry import Polygon

from core.scan.nominal import nominal_from_design
from core.scan.synth import SampleOptions, sample_scan, synth_jaw, write_sample


@pytest.fixture(scope="module")
def noms(seed_design):
    return {
        "right": nominal_from_design(
            seed_design, "right", contact=np.array([5.905, 95.568]), lambda_max=29.318
        ),
        "left": nominal_from_design(
            seed_design, "left", contact=np.array([-6.641, 3.707]), lambda_max=29.318
        ),
    }


@pytest.mark.parametrize("side", ["right", "left"])
def test_truth_lambdas_equal_the_state(noms, side: str) -> None:
    jaw = synth_jaw(noms[side], 7.5)
    assert len(jaw.lambdas) == 3  # three tips, one fixed contact vertex
    for lam in jaw.lambdas.values():
        assert lam == pytest.approx(7.5, abs=1e-9)
    assert Polygon(jaw.polygon).is_valid


def test_face_offset_moves_the_face_along_its_normal(noms) -> None:
    nom = noms["right"]
    jaw = synth_jaw(nom, 10.0, {"R1": (0.2, 0.0)})
    n = nom.outward_normal(0)
    for end in (0, 1):
        d = (jaw.segments[0, end] - nom.segments[0, 0]) @ n
        assert d == pytest.approx(0.2, abs=1e-9)
    # horizontals keep their heights
    assert jaw.segments[0, 0, 1] == pytest.approx(nom.state(10.0)[0, 0, 1])


def test_closed_corner_truth_is_the_line_intersection(noms) -> None:
    jaw = synth_jaw(noms["right"], 0.0)
    np.testing.assert_allclose(jaw.vertices["R1.q"], jaw.vertices["R2.p"], atol=1e-9)


def test_sampling_pose_noise_support_and_unseen(noms, tmp_path) -> None:
    jaw = synth_jaw(noms["right"], 5.0)
    opt = SampleOptions(
        n_points=20000, sigma=0.05, outlier_fraction=0.02, unseen=("D2",), support_plane=True
    )
    pts, truth = sample_scan(jaw, opt, rng=7)
    R, t = np.array(truth["pose"]["R"]), np.array(truth["pose"]["t"])
    assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    w = (pts - t) @ R  # back to W
    assert len(pts) > 20000  # surface + outliers + support plane
    # no points on the unseen plate bottom D2 (z = z_lo, x within the plate)
    pl = noms["right"].plate
    on_d2 = (
        (np.abs(w[:, 2] - pl.z_lo) < 0.1)
        & (w[:, 0] > pl.x_front + 0.5)
        & (w[:, 0] < noms["right"].x_back - 0.5)
    )
    assert on_d2.sum() < 20  # only stray outliers
    again, _ = sample_scan(jaw, opt, rng=7)
    assert np.array_equal(pts, again)
    paths = write_sample(jaw, pts, truth, tmp_path, "j", ("ply", "stl"))
    doc = json.loads(paths[-1].read_text())
    assert doc["format"] == "jawqc.scan-truth/1" and set(doc["vertices"]) == {
        "R1.p",
        "R1.q",
        "R2.p",
        "R2.q",
    }
