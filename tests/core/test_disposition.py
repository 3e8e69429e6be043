"""Disposition of failed inspections (issue 13): rework, re-machine/scrap, functional concession.

Synthetic scans of the seed class with a known defect (core.scan.synth): the action must follow
from the geometry (proud = material in excess = rework with the amount; below the zone or past
lambda_max = material missing) and the mechanics (admissible by Problem (1) = concession for a
lambda or vertex limit, never for a profile).
"""

from __future__ import annotations

import copy

import pytest

from core.mechanics.tolerance_class import tolerance_class
from core.scan.disposition import dispose
from core.scan.formats import scan_from_points
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _result(tclass, side, lam, offsets=None, seed=0):
    jaw = synth_jaw(nominal_from_class(tclass, side), lam, offsets)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=30000, sigma=0.02), rng=seed)
    return inspect_scan(scan_from_points(pts), tclass, side).to_dict()


def _actions(doc):
    return {a["characteristic"]: a for a in doc["disposition"]["actions"]}


@pytest.fixture(scope="module")
def past_lambda_max(tclass):
    """Jaw L machined 1.5 mm past lambda_max: every tip too short, yet admissible."""
    return _result(tclass, "left", tclass.lambda_max + 1.5, seed=3)


def test_passing_jaw_has_no_disposition(tclass) -> None:
    doc = _result(tclass, "right", tclass.lambda_max / 2, seed=1)
    assert doc["verdict"] == "pass"
    assert "disposition" not in doc


def test_proud_face_is_a_rework_with_the_amount(tclass) -> None:
    doc = _result(tclass, "right", tclass.lambda_max / 2, {"R1": (0.2, 0.0)}, seed=4)
    assert doc["verdict"] == "fail" and doc["admissible"] is True
    act = _actions(doc)["profile:R1"]
    assert act["category"] == "rework" and act["face"] == "R1"
    # 0.2 mm proud: 0.2 mm back to the nominal line, 0.2 - (t/2 - U) for the profile to conform
    prof = next(c for c in doc["characteristics"] if c["name"] == "profile:R1")
    assert act["target_mm"] == pytest.approx(0.2, abs=0.01)
    assert act["amount_mm"] == pytest.approx(prof["value"] - (0.05 - prof["U"]), abs=1e-9)
    assert "remove 0.20" in act["instruction"]
    assert doc["disposition"]["overall"] == "rework"


def test_face_below_its_zone_is_material_missing_never_conceded(tclass) -> None:
    doc = _result(tclass, "right", tclass.lambda_max / 2, {"R1": (-0.2, 0.0)}, seed=4)
    # Problem (1) passes (it does not see normal deviations), yet no concession is offered
    assert doc["admissible"] is True
    act = _actions(doc)["profile:R1"]
    assert act["category"] == "remachine_or_scrap"
    assert act["amount_mm"] == pytest.approx(0.15, abs=0.01)  # 0.2 deep, zone half-width 0.05
    assert "never conceded" in act["evidence"]["concession"]


def test_tilted_face_vertex_conceded_profile_not(tclass) -> None:
    doc = _result(tclass, "left", tclass.lambda_max / 2, {"L2": (0.0, 0.25)}, seed=5)
    acts = _actions(doc)
    assert acts["vertex:L2.q"]["category"] == "concession"
    # the tilt puts one end of L2 into the material beyond the zone: metal cannot be added
    assert acts["profile:L2"]["category"] == "remachine_or_scrap"
    dev = acts["profile:L2"]["evidence"]["signed_deviation_mm"]
    assert dev["L2.p"] < -0.05 < 0.05 < dev["L2.q"]
    assert doc["disposition"]["overall"] == "remachine_or_scrap"


def test_lambda_past_the_class_but_admissible_is_a_concession_with_evidence(
    past_lambda_max,
) -> None:
    doc = past_lambda_max
    assert doc["verdict"] == "fail" and doc["admissible"] is True
    acts = _actions(doc)
    lam = [a for name, a in acts.items() if name.startswith("lambda:")]
    assert lam and all(a["category"] == "concession" for a in lam)
    ev = acts["lambda:L1.p"]["evidence"]
    assert ev["admissible"] is True and ev["failures"] == []
    assert (ev["toppling_vertex"], ev["pushing_vertex"]) == ("R2.q", "L2.q")
    assert ev["form_closure_margin"] > 0 and ev["segment_length_mm"] > 0
    assert ev["lambda_mm"] - ev["upper_mm"] == pytest.approx(1.5, abs=0.02)
    assert "admissible" in acts["lambda:L1.p"]["instruction"]
    assert doc["disposition"]["overall"] == "concession"


def test_tip_short_beyond_the_class_without_function_is_remachine_or_scrap(
    tclass, past_lambda_max
) -> None:
    # the same jaw, had Problem (1) failed on it: nothing proves it works -> re-machine or scrap
    doc = copy.deepcopy(past_lambda_max)
    adm = next(c for c in doc["characteristics"] if c["kind"] == "admissibility")
    adm.update(value=0.0, decision="nonconform", reason="not admissible: FORM_CLOSURE")
    doc["admissibility"]["failures"] = ["FORM_CLOSURE"]
    disp = dispose(doc, nominal_from_class(tclass, "left"))
    assert disp is not None
    acts = {a.characteristic: a for a in disp.actions}
    assert acts["lambda:L1.p"].category == "remachine_or_scrap"
    assert acts["lambda:L1.p"].amount_mm == pytest.approx(1.5, abs=0.02)
    assert "re-machine (replace) module L1" in acts["lambda:L1.p"].instruction
    assert acts["admissibility"].category == "remachine_or_scrap"
    assert disp.overall == "remachine_or_scrap"


def test_tips_beyond_jmax_are_rework_and_the_failed_function_follows(tclass) -> None:
    doc = _result(tclass, "left", -0.5, seed=2)
    acts = _actions(doc)
    tip = acts["lambda:L1.p"]
    assert tip["category"] == "rework" and tip["face"] == "horizontal through L1.p"
    # 0.5 mm beyond along L1; the horizontal through the tip moves the tip by dz / |e_z|
    ez = tip["evidence"]["dz_per_lambda"]
    assert tip["amount_mm"] == pytest.approx((0.5 + tip["evidence"]["U_mm"]) * ez, abs=0.02)
    assert acts["admissibility"]["category"] == "rework"
    assert "re-inspect" in acts["admissibility"]["instruction"]


def test_profile_and_defect_are_never_conceded_even_when_admissible(
    tclass, past_lambda_max
) -> None:
    doc = copy.deepcopy(past_lambda_max)
    doc["characteristics"] += [
        {"name": "profile:L1", "kind": "profile", "feature": "L1", "value": 0.08, "lower": None,
         "upper": 0.05, "U": 0.006, "decision": "nonconform", "reason": ""},
        {"name": "defect:L2", "kind": "defect", "feature": "L2", "value": 0.4, "lower": None,
         "upper": None, "U": 0.0, "decision": "nonconform", "reason": "dent 0.4 mm2"},
    ]  # fmt: skip
    disp = dispose(doc, nominal_from_class(tclass, "left"))
    assert disp is not None
    acts = {a.characteristic: a for a in disp.actions}
    assert acts["lambda:L1.p"].category == "concession"
    assert acts["profile:L1"].category != "concession"
    assert acts["defect:L2"].category == "remachine_or_scrap"
    assert disp.overall == "remachine_or_scrap"


def test_inconclusive_characteristics_are_listed_for_remeasurement(tclass, past_lambda_max) -> None:
    doc = copy.deepcopy(past_lambda_max)
    doc["characteristics"][-2].update(decision="inconclusive", reason="face unseen")
    disp = dispose(doc, nominal_from_class(tclass, "left"))
    assert disp is not None
    assert disp.remeasure == (doc["characteristics"][-2]["name"],)
