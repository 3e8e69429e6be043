"""The virtual structured-light scanner (core.scan.scanner, issue 12): what it sees is
what the geometry allows, its errors are the ones stated, its truth is the jaw's."""

from __future__ import annotations

import numpy as np
import pytest

from core.scan.nominal import nominal_from_design
from core.scan.scanner import SceneOptions, jaw_to_table, scan_scene
from core.scan.synth import synth_jaw


@pytest.fixture(scope="module")
def jaw(seed_design):
    nom = nominal_from_design(
        seed_design, "right", contact=np.array([5.905, 95.568]), lambda_max=29.318
    )
    return synth_jaw(nom, 14.659)


def _in_w(sc, pts):
    R = np.asarray(sc.truth["pose"]["R"])
    t = np.asarray(sc.truth["pose"]["t"])
    return (pts - t) @ R  # scan = R w + t


def _of(sc, name):
    return sc.points[sc.labels == sc.names.index(name)]


def test_scanned_table_and_faces_lie_on_their_planes_within_the_noise(jaw) -> None:
    sigma = 0.02
    opt = SceneOptions(
        setup="end", objects=("table",), pixels=200, sigma=sigma, registration_error=0.0,
        mixed_pixel_fraction=0.0,
    )  # fmt: skip
    sc = scan_scene(jaw, opt, rng=3)
    w_table = _in_w(sc, _of(sc, "table"))
    # the table top is W y = 0 in this set-up (the jaw stands on its end face y = 0)
    assert len(w_table) > 1000
    assert np.max(np.abs(w_table[:, 1])) < 5 * sigma
    d1 = _in_w(sc, _of(sc, "D1"))
    assert len(d1) > 200
    assert np.max(np.abs(d1[:, 0] - jaw.nominal.x_back)) < 5 * sigma
    assert 0.5 * sigma < np.std(d1[:, 0]) < 1.5 * sigma  # noise along the ray, ~normal here
    r1 = _in_w(sc, _of(sc, "R1"))
    p, q = jaw.segments[0]
    e = (q - p) / np.hypot(*(q - p))
    dist = (r1[:, 0] - p[0]) * e[1] - (r1[:, 2] - p[1]) * e[0]
    assert len(r1) > 200 and np.max(np.abs(dist)) < 6 * sigma


def test_faces_the_geometry_hides_get_no_points(jaw) -> None:
    base = {"pixels": 160, "mixed_pixel_fraction": 0.0}
    # standing on its end face y = 0: that face is on the table
    sc = scan_scene(jaw, SceneOptions(setup="end", **base), rng=1)
    assert sc.count("end0") == 0 and sc.count("D1") > 0
    # standing on D2: D2 is on the table
    sc = scan_scene(jaw, SceneOptions(setup="bottom", views=("front", "back"), **base), rng=1)
    assert sc.count("D2") == 0 and sc.count("R1") > 0
    # a single front view never sees the plate back face D1
    sc = scan_scene(jaw, SceneOptions(setup="end", views=("front",), **base), rng=1)
    assert sc.count("D1") == 0 and sc.count("R1") > 0 and sc.count("front") > 0
    # lying on D1
    sc = scan_scene(jaw, SceneOptions(setup="back", **base), rng=1)
    assert sc.count("D1") == 0 and sc.count("R1") > 0


def test_projector_occlusion_and_grazing_dropout_remove_points(jaw) -> None:
    base = {"setup": "end", "views": ("front",), "pixels": 160, "mixed_pixel_fraction": 0.0}
    near = scan_scene(jaw, SceneOptions(baseline=1e-3, max_incidence_deg=89.9, dropout_start_deg=89.8, **base), rng=2)  # fmt: skip
    shadowed = scan_scene(jaw, SceneOptions(baseline=150.0, max_incidence_deg=89.9, dropout_start_deg=89.8, **base), rng=2)  # fmt: skip
    grazing = scan_scene(jaw, SceneOptions(baseline=1e-3, max_incidence_deg=60.0, dropout_start_deg=50.0, **base), rng=2)  # fmt: skip
    n0, n_sh, n_gr = len(near.points), len(shadowed.points), len(grazing.points)
    assert n_sh < 0.97 * n0  # the projector 150 mm aside shadows part of what the camera sees
    assert n_gr < 0.9 * n0
    # every point the camera gets lies where both the camera and the projector look at less
    # than the stated incidence: the table far out (grazing for this set-up) is thinned
    assert grazing.count("table") < near.count("table")


def test_mixed_pixels_float_between_surfaces(jaw) -> None:
    sc = scan_scene(jaw, SceneOptions(setup="end", pixels=160, mixed_pixel_fraction=1.0), rng=4)
    mixed = _in_w(sc, _of(sc, "mixed"))
    assert len(mixed) > 20
    none = scan_scene(jaw, SceneOptions(setup="end", pixels=160, mixed_pixel_fraction=0.0), rng=4)
    assert none.count("mixed") == 0
    # a mixed pixel is a blend of two depths: it lies on no surface, neither jaw nor table
    import open3d as o3d

    from core.scan.synth import jaw_mesh

    V, T = jaw_mesh(jaw)
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(V.astype(np.float32)), o3d.core.Tensor(T.astype(np.uint32)))
    d_jaw = scene.compute_distance(o3d.core.Tensor(mixed.astype(np.float32))).numpy()
    off = (d_jaw > 0.2) & (np.abs(mixed[:, 1]) > 0.2)  # W y = 0 is the table top here
    assert np.mean(off) > 0.8
    surf = _in_w(none, _of(none, "D1"))
    assert np.all(np.abs(surf[:, 0] - jaw.nominal.x_back) < 0.2)


def test_registration_error_moves_views_apart(jaw) -> None:
    base = {"setup": "end", "pixels": 160, "mixed_pixel_fraction": 0.0, "sigma": 0.002}
    exact = scan_scene(jaw, SceneOptions(registration_error=0.0, **base), rng=5)
    moved = scan_scene(jaw, SceneOptions(registration_error=0.05, **base), rng=5)
    for sc, lo, hi in ((exact, 0.0, 0.01), (moved, 0.015, 1.0)):
        d1 = _in_w(sc, _of(sc, "D1"))
        spread = np.percentile(np.abs(d1[:, 0] - jaw.nominal.x_back), 95)
        assert lo <= spread <= hi, spread
    errs = [v["registration"]["translation_mm"] for v in moved.truth["scanner"]["views"]]
    assert len(errs) == 3 and np.std(errs) > 0


def test_randomness_only_from_the_rng_and_truth_is_the_jaws(jaw) -> None:
    opt = SceneOptions(setup="bottom", objects=("table", "vise", "clamp", "clutter"), pixels=120)
    a = scan_scene(jaw, opt, rng=7)
    b = scan_scene(jaw, opt, rng=7)
    c = scan_scene(jaw, opt, rng=8)
    assert np.array_equal(a.points, b.points) and not np.array_equal(a.points[:50], c.points[:50])
    assert a.truth["lambda_i"] == jaw.lambdas
    assert a.truth["vertices"] == {k: v.tolist() for k, v in jaw.vertices.items()}
    for name in ("table", "vise", "clamp", "clutter"):
        assert a.count(name) > 0, name
    assert a.truth["n_points"] == len(a.points)
    assert a.truth["scanner"]["setup"] == "bottom"


@pytest.mark.parametrize("setup", ["end", "bottom", "back"])
def test_the_jaw_rests_on_the_table(jaw, setup: str) -> None:
    from core.scan.synth import jaw_mesh

    R, t = jaw_to_table(jaw, setup, 0.7)
    V, _ = jaw_mesh(jaw, (R, t))
    assert np.min(V[:, 2]) == pytest.approx(0.0, abs=1e-9)
    down = {"end": 1, "bottom": 2, "back": 0}[setup]
    low = np.abs(V[:, 2]) < 1e-9
    # the face on the table is the one named: all its vertices are at z = 0
    W = (V - t) @ R
    vals = W[low, down]
    assert np.ptp(vals) < 1e-9


def test_bad_options_are_refused(jaw) -> None:
    with pytest.raises(ValueError, match="vise"):
        scan_scene(jaw, SceneOptions(setup="end", objects=("vise",), pixels=40), rng=0)
    with pytest.raises(ValueError, match="unknown view"):
        scan_scene(jaw, SceneOptions(views=("sideways",), pixels=40), rng=0)
    with pytest.raises(ValueError, match="under the table"):
        scan_scene(jaw, SceneOptions(setup="end", views=("end0",), pixels=40), rng=0)
