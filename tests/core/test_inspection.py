"""ISO 14253-1 decisions and verdicts on clearly-in / clearly-out jaws (DESIGN.md §4)."""

from __future__ import annotations

import numpy as np
import pytest

from core.mechanics.tolerance_class import tolerance_class
from core.scan.formats import scan_from_points
from core.scan.judgement import Decision, decide
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw


@pytest.mark.parametrize(
    ("value", "lower", "upper", "U", "expected"),
    [
        (0.5, 0.0, 1.0, 0.1, Decision.CONFORM),
        (0.95, 0.0, 1.0, 0.1, Decision.INCONCLUSIVE),
        (1.05, 0.0, 1.0, 0.1, Decision.INCONCLUSIVE),
        (1.2, 0.0, 1.0, 0.1, Decision.NONCONFORM),
        (-0.2, 0.0, 1.0, 0.1, Decision.NONCONFORM),
        (0.0, 0.0, 1.0, 0.0, Decision.CONFORM),
        (0.0, 0.0, 1.0, 1e-3, Decision.INCONCLUSIVE),  # J_max sits on the class boundary
        (0.5, 0.0, 1.0, 0.6, Decision.INCONCLUSIVE),  # U larger than half the zone: never conform
        (None, 0.0, 1.0, 0.1, Decision.INCONCLUSIVE),
    ],
)
def test_decision_rule(value, lower, upper, U, expected) -> None:
    assert decide(value, lower, upper, U) is expected


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _inspect(tclass, side, lam, offsets=None, seed=0):
    jaw = synth_jaw(nominal_from_class(tclass, side), lam, offsets)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=30000, sigma=0.02), rng=seed)
    res = inspect_scan(scan_from_points(pts), tclass, side)
    return res, {c.name: c for c in res.characteristics}


@pytest.mark.parametrize("side", ["right", "left"])
def test_good_jaw_passes_every_characteristic(tclass, side) -> None:
    res, ch = _inspect(tclass, side, tclass.lambda_max / 2)
    assert res.verdict == "pass"
    assert all(c.decision is Decision.CONFORM for c in ch.values())
    kinds = {c.kind for c in ch.values()}
    assert kinds == {"lambda", "vertex_position", "profile", "admissibility"}
    assert res.admissible is True


def test_jmax_itself_is_inconclusive(tclass) -> None:
    res, ch = _inspect(tclass, "right", 0.0, seed=1)
    assert res.verdict == "inconclusive"
    assert {c.decision for n, c in ch.items() if n.startswith("lambda")} <= {
        Decision.INCONCLUSIVE,
        Decision.CONFORM,
    }


def test_tips_beyond_jmax_fail_lambda_and_admissibility(tclass) -> None:
    res, ch = _inspect(tclass, "left", -0.5, seed=2)
    assert res.verdict == "fail"
    assert ch["lambda:L1.p"].decision is Decision.NONCONFORM and ch[
        "lambda:L1.p"
    ].value == pytest.approx(-0.5, abs=0.02)
    assert ch["admissibility"].decision is Decision.NONCONFORM and res.admissible is False
    assert "INPUT_SEGMENT" in ch["admissibility"].reason


def test_tips_past_lambda_max_fail(tclass) -> None:
    # jaw L's own segments allow lambda > lambda_max (bound by R1): the class limit still applies
    res, ch = _inspect(tclass, "left", tclass.lambda_max + 1.5, seed=3)
    assert res.verdict == "fail"
    assert ch["lambda:L1.p"].decision is Decision.NONCONFORM
    assert ch["lambda:L1.p"].value == pytest.approx(tclass.lambda_max + 1.5, abs=0.02)


def test_proud_contact_face_fails_profile_only(tclass) -> None:
    res, ch = _inspect(tclass, "right", tclass.lambda_max / 2, {"R1": (0.2, 0.0)}, seed=4)
    assert res.verdict == "fail"
    assert ch["profile:R1"].decision is Decision.NONCONFORM
    assert ch["profile:R1"].value == pytest.approx(0.2, abs=0.01)
    assert ch["profile:R2"].decision is Decision.CONFORM


def test_tilted_face_moves_the_pushing_vertex(tclass) -> None:
    # a 0.25° tilt of L2 about its midpoint moves A' ~0.15 mm along its horizontal
    res, ch = _inspect(tclass, "left", tclass.lambda_max / 2, {"L2": (0.0, 0.25)}, seed=5)
    assert res.verdict == "fail"
    assert (
        ch["vertex:L2.q"].decision is Decision.NONCONFORM
        and ch["vertex:L2.q"].value > tclass.t_vertex
    )


def test_small_deviation_inside_limits_conforms(tclass) -> None:
    res, ch = _inspect(tclass, "right", tclass.lambda_max / 2, {"R2": (0.02, 0.0)}, seed=6)
    assert ch["profile:R2"].decision is Decision.CONFORM
    # the filtered profile of a face 0.02 mm proud: 0.02 mm, its noise within U (issue 12)
    assert abs(ch["profile:R2"].value - 0.02) <= ch["profile:R2"].U
    assert ch["profile:R2"].details["fit_offset"] == pytest.approx(0.02, abs=0.003)
    assert res.verdict == "pass"


def test_to_dict_has_the_issue_keys(tclass) -> None:
    res, _ = _inspect(tclass, "right", 10.0, seed=7)
    doc = res.to_dict()
    assert {
        "verdict",
        "side",
        "segments",
        "characteristics",
        "admissible",
        "alignment",
        "points_used",
    } <= set(doc)
    assert [s["label"] for s in doc["segments"]] == ["R1", "R2"]
    for s in doc["segments"]:
        assert {"p", "q", "lambda_p", "lambda_q", "profile_dev", "U"} <= set(s)
    assert doc["segments"][1]["lambda_q"] is None  # R2.q is the toppling vertex A, not a tip
    for c in doc["characteristics"]:
        assert {"name", "value", "lower", "upper", "U", "decision"} <= set(c)
    ov = res.overlay_data()
    assert len(ov["points"]) == len(ov["residuals"]) and ov["j_max"] and ov["zones"]
    assert np.isfinite(doc["points_used"])
