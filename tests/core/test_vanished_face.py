"""Near-vanished contact faces (issue 12): a face too short to fit whose neighbouring faces
place its ends is measured from them (``lambda/tip-1``), so a tip far out of class is a FAIL
the scan proves; an occluded face of ordinary length stays unmeasured (inconclusive)."""

from __future__ import annotations

import pytest

from core.mechanics.tolerance_class import tolerance_class
from core.scan.formats import scan_from_points
from core.scan.judgement import Decision
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _run(tclass, side, lam, *, n=30000, unseen=(), seed=3):
    jaw = synth_jaw(nominal_from_class(tclass, side), lam)
    pts, truth = sample_scan(jaw, SampleOptions(n_points=n, sigma=0.02, unseen=unseen), rng=seed)
    res = inspect_scan(scan_from_points(pts), tclass, side)
    return res, {c.name: c for c in res.characteristics}, truth


@pytest.mark.parametrize("n", [30000, 100000])
def test_lambda_31_leaves_r2_1_6_mm_long_and_fails(tclass, n) -> None:
    """The issue's case: lambda = 31 > lambda_max = 29.3 leaves R2 1.58 mm long."""
    res, ch, truth = _run(tclass, "right", 31.0, n=n)
    lam = ch["lambda:R2.p"]
    assert lam.method == "lambda/tip-1" and lam.details["vertex_method"] == "neighbours"
    assert lam.decision is Decision.NONCONFORM and res.verdict == "fail"
    assert abs(lam.value - truth["lambda_i"]["R2.p"]) <= lam.U
    assert 0.0 < lam.U < 0.05
    a = ch["vertex:R2.q"]  # A, placed by its own horizontal and the face's offset
    assert a.method == "vertex/tip-1" and a.value <= a.U + 0.005
    prof = ch["profile:R2"]
    assert prof.decision is Decision.INCONCLUSIVE and "too short to fit" in prof.reason


def test_both_faces_vanished_is_still_aligned_and_fails(tclass) -> None:
    res, ch, truth = _run(tclass, "right", 30.2)
    assert res.verdict == "fail"
    assert ch["lambda:R2.p"].decision is Decision.NONCONFORM
    assert abs(ch["lambda:R2.p"].value - truth["lambda_i"]["R2.p"]) <= ch["lambda:R2.p"].U


def test_an_occluded_face_of_ordinary_length_stays_unmeasured(tclass) -> None:
    """R2 unseen at lambda_max/2: its neighbours are ~17 mm apart, so they prove nothing."""
    res, ch, _ = _run(tclass, "right", tclass.lambda_max / 2, unseen=("R2",))
    assert ch["lambda:R2.p"].value is None and ch["lambda:R2.p"].method == "lambda/fit-1"
    assert ch["lambda:R2.p"].decision is Decision.INCONCLUSIVE
    assert res.verdict == "inconclusive"


def test_a_short_face_with_no_points_of_its_own_stays_unmeasured(tclass) -> None:
    """lambda = 31 but R2 itself unseen (e.g. facing the table): the horizontals alone prove
    nothing about the face, so its tip is inconclusive, never a FAIL made up from them."""
    _, ch, _ = _run(tclass, "right", 31.0, unseen=("R2",))
    assert ch["lambda:R2.p"].value is None
    assert ch["lambda:R2.p"].decision is Decision.INCONCLUSIVE
