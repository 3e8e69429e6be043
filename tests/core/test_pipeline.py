"""Scan -> measured vertices against generator truth; determinism; bad scans (issue 4)."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import AlignmentError, ScanSideError, ScanUnitsError
from core.mechanics.tolerance_class import tolerance_class
from core.scan.formats import scan_from_points
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import InspectOptions, inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _run(tclass, side, lam, opt, seed, offsets=None, options=None):
    jaw = synth_jaw(nominal_from_class(tclass, side), lam, offsets)
    pts, truth = sample_scan(jaw, opt, rng=seed)
    res = inspect_scan(scan_from_points(pts), tclass, side, options=options)
    return res, truth


CASES = [
    # side, lambda, sigma, outliers, unseen, support plane, seed
    ("right", 14.659, 0.01, 0.0, (), False, 1),
    ("right", 14.659, 0.03, 0.01, (), True, 2),
    ("right", 5.0, 0.06, 0.0, (), False, 3),
    ("left", 14.659, 0.03, 0.02, (), True, 4),
    ("left", 20.0, 0.02, 0.0, ("end1",), False, 5),
    ("right", 0.0, 0.02, 0.005, ("top",), True, 6),
]


@pytest.mark.parametrize(("side", "lam", "sigma", "outl", "unseen", "support", "seed"), CASES)
def test_vertices_match_truth(tclass, side, lam, sigma, outl, unseen, support, seed) -> None:
    """Measured vertices within 0.02 mm of truth and within 4 U (k = 2) of it."""
    opt = SampleOptions(
        n_points=30000, sigma=sigma, outlier_fraction=outl, unseen=unseen, support_plane=support
    )
    res, truth = _run(tclass, side, lam, opt, seed)
    assert res.alignment == "datum"
    for pair in res.measured.vertices:
        for mv in pair:
            assert mv.point is not None, mv.reason
            err = float(np.hypot(*(mv.point - np.array(truth["vertices"][mv.label]))))
            u = float(np.sqrt(np.linalg.eigvalsh(mv.cov).max()))
            assert err < 0.02, (mv.label, err)
            assert err < 4 * 2 * u + 0.002, (mv.label, err, u)
    for seg in res.segments:
        for end, lab in ((0, "lambda_p"), (1, "lambda_q")):
            lam_m = getattr(seg, lab)
            key = f"{seg.label}.{'pq'[end]}"
            if key in truth["lambda_i"]:
                assert lam_m == pytest.approx(truth["lambda_i"][key], abs=0.02)


def test_same_scan_same_result(tclass) -> None:
    jaw = synth_jaw(nominal_from_class(tclass, "right"), 10.0)
    pts, _ = sample_scan(
        jaw, SampleOptions(n_points=30000, sigma=0.03, outlier_fraction=0.01), rng=8
    )
    cloud = scan_from_points(pts)
    a = inspect_scan(cloud, tclass, "right").to_dict()
    b = inspect_scan(cloud, tclass, "right").to_dict()
    assert a == b


def test_best_fit_mode_is_reported_and_agrees(tclass) -> None:
    opt = SampleOptions(n_points=30000, sigma=0.02)
    res, _ = _run(tclass, "left", 14.659, opt, 9, options=InspectOptions(alignment="best-fit"))
    assert res.alignment == "best-fit" and res.to_dict()["alignment"] == "best-fit"
    assert res.verdict == "pass"


def test_unseen_contact_face_is_inconclusive_with_reason(tclass) -> None:
    opt = SampleOptions(n_points=30000, sigma=0.02, unseen=("R2",))
    res, _ = _run(tclass, "right", 14.659, opt, 10)
    assert res.verdict == "inconclusive"
    prof = {c.name: c for c in res.characteristics}["profile:R2"]
    assert prof.decision.value == "inconclusive" and "R2" in prof.reason and "unseen" in prof.reason
    assert {c.name: c for c in res.characteristics}["profile:R1"].decision.value == "conform"


def test_other_side_is_rejected(tclass) -> None:
    jaw = synth_jaw(nominal_from_class(tclass, "left"), 14.0)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=30000, sigma=0.02), rng=11)
    with pytest.raises(ScanSideError, match="--side left"):
        inspect_scan(scan_from_points(pts), tclass, "right")


def test_metres_and_garbage_clouds_are_rejected(tclass) -> None:
    jaw = synth_jaw(nominal_from_class(tclass, "right"), 14.0)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=20000, sigma=0.02), rng=12)
    with pytest.raises(ScanUnitsError, match="metres"):
        inspect_scan(scan_from_points(pts / 1000.0), tclass, "right")
    blob = np.random.default_rng(13).normal(0.0, 25.0, (20000, 3))
    with pytest.raises(AlignmentError):
        inspect_scan(scan_from_points(blob), tclass, "right")


def test_small_corner_opening_is_measured_not_mixed(tclass) -> None:
    """lambda = 0.5: the shared corner a2 = a3 opens into two tips 0.74 mm apart in z; each
    must get its own horizontal (mixing them gave a false FAIL once)."""
    opt = SampleOptions(
        n_points=20000, sigma=0.03, outlier_fraction=0.01, unseen=("top",), support_plane=True
    )
    res, truth = _run(tclass, "right", 0.5, opt, 22)
    for pair in res.measured.vertices:
        for mv in pair:
            assert mv.point is not None and mv.method == "horizontal"
            assert float(np.hypot(*(mv.point - np.array(truth["vertices"][mv.label])))) < 0.02
    assert res.verdict == "pass"


def test_unseen_horizontals_leave_tips_unmeasured(tclass) -> None:
    opt = SampleOptions(n_points=20000, sigma=0.03, unseen=("horizontal",))
    res, _ = _run(tclass, "right", 3.0, opt, 24)
    assert res.verdict == "inconclusive"
    tips = {c.name: c for c in res.characteristics if c.kind == "lambda"}
    assert all(c.value is None and "horizontal" in c.reason for c in tips.values())
