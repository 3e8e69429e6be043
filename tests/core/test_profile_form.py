"""Profile with form (DESIGN.md §4, issue 12): the filtered extracted profile, local defects,
the measurand parameters of the class and the method names.

Scans come from core.scan.synth in the W frame (no pose), so a burr or dent can be put on a
contact face by moving the points of a patch of it along its outward normal.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from core.errors import ClassFileError
from core.mechanics.tolerance_class import ToleranceClass, tolerance_class
from core.scan.form import GAUSS_ALPHA
from core.scan.formats import scan_from_points
from core.scan.judgement import Decision
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw
from core.tolerances import DEFAULT_MEASURAND, MeasurandParams


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _scan(tclass, side, *, n=100_000, seed=1, patch=None, outliers=0.005):
    """A J(lambda_max/2) scan in W; ``patch`` = (segment k, height mm, half-size mm) puts a
    square bump (+ burr) or pit (- dent) in the middle of contact face k at y = 10 mm."""
    nom = nominal_from_class(tclass, side)
    jaw = synth_jaw(nom, tclass.lambda_max / 2)
    pts, _ = sample_scan(
        jaw, SampleOptions(n_points=n, sigma=0.02, outlier_fraction=outliers, pose=False), rng=seed
    )
    if patch is not None:
        k, h, half = patch
        p, q = jaw.segments[k]
        e = (q - p) / np.hypot(*(q - p))
        nn = nom.outward_normal(k)
        xz = pts[:, [0, 2]]
        d, t = (xz - p) @ nn, (xz - p) @ e
        mid = 0.5 * np.hypot(*(q - p))
        sel = (np.abs(d) < 0.1) & (np.abs(t - mid) < half) & (np.abs(pts[:, 1] - 10.0) < half)
        assert sel.sum() > 10
        pts[sel, 0] += h * nn[0]
        pts[sel, 2] += h * nn[1]
    return pts


def _chars(res):
    return {c.name: c for c in res.characteristics}


@pytest.mark.parametrize(("side", "height"), [("right", 0.25), ("left", -0.25)])
def test_a_quarter_millimetre_burr_or_dent_fails(tclass, side, height) -> None:
    """A 0.25 mm burr (dent) of 3 x 3 mm on a contact face: defect characteristic, FAIL."""
    res = inspect_scan(scan_from_points(_scan(tclass, side, patch=(0, height, 1.5))), tclass, side)
    ch = _chars(res)
    lab = "R1" if side == "right" else "L1"
    assert res.verdict == "fail"
    d = ch[f"defect:{lab}"]
    assert d.kind == "defect" and d.decision is Decision.NONCONFORM
    assert d.method == "defect/filtered-1" and d.lower is None and d.upper is None
    det = d.details
    assert det["kind"] == ("burr" if height > 0 else "dent or chip")
    assert np.sign(det["height"]) == np.sign(height) and 0.05 < abs(det["height"]) <= 0.25
    assert det["y"] == pytest.approx(10.0, abs=1.0)
    seg = tclass.design.right.segments if side == "right" else tclass.design.left.segments
    nom = nominal_from_class(tclass, side)
    p, q = nom.segments[0]
    assert det["t"] == pytest.approx(0.5 * np.hypot(*(q - p)), abs=1.5)  # the middle of the face
    assert min(det["length"], det["width"]) >= 1.0 and det["area"] > 1.0
    assert len(seg) == nom.m
    prof = ch[f"profile:{lab}"]
    assert prof.decision is Decision.NONCONFORM and prof.value > tclass.t_profile / 2
    # the other face is untouched and conforms, no defect on it
    other = "R2" if side == "right" else "L2"
    assert ch[f"profile:{other}"].decision is Decision.CONFORM
    assert f"defect:{other}" not in ch


def test_good_jaw_profile_reports_filter_fit_offset_and_tilt(tclass) -> None:
    res = inspect_scan(scan_from_points(_scan(tclass, "right", seed=4)), tclass, "right")
    ch = _chars(res)
    assert res.verdict == "pass"
    assert not [n for n in ch if n.startswith("defect:")]
    for lab in ("R1", "R2"):
        c = ch[f"profile:{lab}"]
        assert c.method == "profile/filtered-1"
        det = c.details
        assert "ISO 16610-21" in det["filter"] and det["cutoff_mm"] == DEFAULT_MEASURAND.cutoff_mm
        assert det["end_trim_mm"] == DEFAULT_MEASURAND.end_trim_mm
        assert det["evaluated_length"] > 10.0
        assert abs(det["fit_offset"]) < 0.005 and abs(det["fit_tilt_deg"]) < 0.02
        # the true profile is 0: the value is scanner noise left by the filter, within U
        assert c.value <= c.U
    assert {c.method for c in ch.values()} == {
        "lambda/fit-1", "vertex/fit-1", "profile/filtered-1", "admissibility/problem1-1",
    }  # fmt: skip
    doc = res.to_dict()
    assert all("method" in c for c in doc["characteristics"])


def test_isolated_outliers_are_not_defects(tclass) -> None:
    """5 % outliers (spikes 0.5-3 mm off the faces): dropped, never a defect."""
    res = inspect_scan(
        scan_from_points(_scan(tclass, "left", seed=5, outliers=0.05)), tclass, "left"
    )
    ch = _chars(res)
    assert not [n for n in ch if n.startswith("defect:")]
    assert all(ch[f"profile:L{i}"].decision is Decision.CONFORM for i in (1, 2))
    assert sum(ch[f"profile:L{i}"].details["outliers_dropped"] for i in (1, 2)) > 10


def test_a_tilted_face_fails_the_profile_without_a_defect(tclass) -> None:
    """A whole face out of the zone is a profile nonconformity, not a local defect."""
    nom = nominal_from_class(tclass, "right")
    jaw = synth_jaw(nom, tclass.lambda_max / 2, {"R1": (0.0, 0.3)})
    pts, _ = sample_scan(jaw, SampleOptions(n_points=100_000, sigma=0.02), rng=2)
    ch = _chars(inspect_scan(scan_from_points(pts), tclass, "right"))
    assert ch["profile:R1"].decision is Decision.NONCONFORM
    assert abs(ch["profile:R1"].details["fit_tilt_deg"]) == pytest.approx(0.3, abs=0.02)
    assert "defect:R1" not in ch


def test_measurand_parameters_are_class_limits(seed_design, tclass) -> None:
    """Stated parameters are in the class file and its revision; a class without them keeps
    its revision and is judged with the defaults."""
    assert tclass.measurand is None and tclass.measurand_params == DEFAULT_MEASURAND
    assert "measurand" not in tclass.to_dict()["limits"]
    mp = MeasurandParams(cutoff_mm=2.5, section_cutoff_mm=8.0, end_trim_mm=1.5, min_defect_mm=0.5)
    stated = tolerance_class(seed_design, measurand=mp)
    doc = stated.to_dict()
    assert doc["limits"]["measurand"] == mp.to_dict()
    assert stated.revision != tclass.revision
    back = ToleranceClass.from_dict(doc)
    assert back.measurand == mp and back.revision == stated.revision
    assert nominal_from_class(back, "right").measurand == mp
    # the same values as the defaults, stated, are still a different (explicit) revision
    assert tolerance_class(seed_design, measurand=DEFAULT_MEASURAND).revision != tclass.revision
    from core.mechanics.tolerance_class import class_revision

    bad = dict(doc, limits=dict(doc["limits"], measurand=dict(mp.to_dict(), cutoff_mm=-1.0)))
    bad["revision"] = class_revision(bad)
    with pytest.raises(ClassFileError, match="cutoff_mm"):
        ToleranceClass.from_dict(bad)


def test_end_trim_and_cutoff_are_used(seed_design) -> None:
    mp = dataclasses.replace(DEFAULT_MEASURAND, end_trim_mm=3.0, cutoff_mm=2.5)
    tc = tolerance_class(seed_design, measurand=mp)
    pts = _scan(tc, "right", seed=3)
    ch = _chars(inspect_scan(scan_from_points(pts), tc, "right"))
    ref = _chars(inspect_scan(scan_from_points(pts), tolerance_class(seed_design), "right"))
    for lab in ("R1", "R2"):
        a, b = ch[f"profile:{lab}"].details, ref[f"profile:{lab}"].details
        assert a["cutoff_mm"] == 2.5 and a["end_trim_mm"] == 3.0
        assert a["evaluated_length"] == pytest.approx(b["evaluated_length"] - 4.0, abs=0.05)


def test_gaussian_alpha_is_the_iso_value() -> None:
    # ISO 16610-21: alpha = sqrt(ln 2 / pi) = 0.4697 (50 % transmission at the cut-off)
    assert abs(GAUSS_ALPHA - 0.4697) < 1e-4
