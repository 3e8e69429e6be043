"""Problem (1) end to end (MECHANICS.md §0, §11, §13) and invariance properties."""

from __future__ import annotations

import copy
import json
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.mechanics.admissibility import check_admissible, motion_snapshots
from core.mechanics.design import Design, parse_design

ISSUE_KEYS = {
    "admissible",
    "failures",
    "validation",
    "contacts",
    "plates",
    "pushing",
    "initiation",
    "toppling",
    "trajectory",
    "form_closure",
    "eps_final_margin",
    "length",
}


def test_seed_is_admissible_with_the_numbers_of_mechanics_13(seed_design: Design) -> None:
    res = check_admissible(seed_design)
    assert res.admissible and res.failures == ()
    a, a2 = res.contacts_used
    assert a is not None and a2 is not None
    assert a.tolist() == pytest.approx([5.905, 95.568], abs=1e-3)
    assert a2.tolist() == pytest.approx([-6.641, 3.707], abs=1e-3)
    assert res.trajectory is not None and res.trajectory.ok
    assert res.form_closure is not None and res.form_closure.ok
    assert res.form_closure.lp_t == pytest.approx(0.0958, abs=1e-4)
    assert res.form_closure.margin == pytest.approx(0.1876, abs=1e-4)
    assert res.eps_final is not None and res.eps_final.margin == pytest.approx(0.0, abs=1e-3)
    assert res.length is not None and res.length.ok
    # length bounds of §13: [a1, a2] two tips 58.637 / 2 = 29.318
    assert res.length.segments["R1"]["lambda_len_mm"] == pytest.approx(29.318, abs=1e-3)


def test_paper_labels_codes(seed_paper_design: Design) -> None:
    res = check_admissible(seed_paper_design)
    assert res.failures == (
        "CONTACT_MISMATCH",
        "INIT_AMBIGUOUS",
        "JAM",
        "LIFTOFF",
        "SEPARATION",
        "TOPPLE_KIN",
        "TRAJ_COLLISION",
    )
    out = res.to_dict()
    assert out["trajectory"]["fail_theta_deg"] == pytest.approx(0.0)
    assert sorted(out["trajectory"]["jaws"]) == ["left", "right"]
    assert out["form_closure"]["ok"] is True


def test_blocking_features_are_named_and_the_quasi_vertex_test_is_a_labelled_diagnostic(
    seed_design: Design, seed_paper_design: Design
) -> None:
    paper = check_admissible(seed_paper_design).to_dict()["trajectory"]
    # the protruding modules [a3, a4] (R2) and [a7, a8] (L2) block, named by segment label
    assert "R2" in paper["blocking"]["right"] and "L2" in paper["blocking"]["left"]
    qv = paper["quasi_vertex"]
    assert "not part of the verdict" in qv["diagnostic"]
    # MECHANICS §8.3: the only crossing of e3's final line is v4 at theta_f, x = 47.21 mm,
    # outside [a3, a4]: the paper's test passes although the exact test collides
    e3 = next(r for r in qv["right"] if r["edge"] == "e3")
    v4 = [c for c in e3["crossings"] if c["vertex"] == "v4"]
    assert e3["ok"] is True and v4 and v4[0]["x_mm"] == pytest.approx(47.21, abs=0.01)
    assert paper["ok"] is False
    seed = check_admissible(seed_design).to_dict()["trajectory"]
    assert seed["ok"] is True and seed["blocking"] == {"right": [], "left": []}
    assert all(r["ok"] for side in ("right", "left") for r in seed["quasi_vertex"][side])


def test_diagnostics_tree_has_the_issue_keys_and_is_strict_json(seed_paper_design: Design) -> None:
    out = check_admissible(seed_paper_design).to_dict()
    assert set(out) >= ISSUE_KEYS
    assert set(out["contacts"]) >= {"used", "identified", "declared", "gaps"}
    assert set(out["contacts"]["used"]) == {"toppling", "pushing"}
    assert set(out["toppling"]) >= {
        "ok",
        "fail_theta_deg",
        "fail_code",
        "intervals",
        "margins",
        "switches",
        "contact_edges",
    }
    assert set(out["trajectory"]) >= {"ok", "fail_theta_deg", "jaws", "intervals", "max_depth_mm"}
    assert set(out["form_closure"]) == {"ok", "rank", "lp_t", "margin"}
    assert out["failures"] == sorted(out["failures"])
    json.dumps(out, allow_nan=False)


def test_validation_stop_keeps_the_tree_shape(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["part"]["theta_f_deg"] = 70.0
    out = check_admissible(parse_design(d)).to_dict()
    assert set(out) >= ISSUE_KEYS
    assert out["failures"] == ["INPUT_THETA"] and out["toppling"] is None
    json.dumps(out, allow_nan=False)


def test_motion_snapshots_put_the_contacts_on_the_part(seed_design: Design) -> None:
    snaps = motion_snapshots(seed_design, [0.0, 12.5, 25.0])
    assert [s["theta_deg"] for s in snaps] == [0.0, 12.5, 25.0]
    last = snaps[-1]
    assert last["t"]["right"] == pytest.approx(0.0, abs=1e-9)
    for s in snaps:
        part = np.array(s["part"])
        for side in ("right", "left"):
            c = np.array(s["contacts"][side])
            # the contact lies on the part boundary: distance to the nearest edge line ~ 0
            e = np.roll(part, -1, axis=0) - part
            rel = c - part
            cr = np.abs(e[:, 0] * rel[:, 1] - e[:, 1] * rel[:, 0]) / np.hypot(e[:, 0], e[:, 1])
            assert cr.min() < 1e-6


def _scaled(doc: dict[str, Any], k: float) -> dict[str, Any]:
    d = copy.deepcopy(doc)
    d["part"]["vertices"] = (np.array(d["part"]["vertices"]) * k).tolist()
    d["part"]["com"] = (np.array(d["part"]["com"]) * k).tolist()
    for side in ("right", "left"):
        d["jaws"][side]["segments"] = (np.array(d["jaws"][side]["segments"]) * k).tolist()
    for key in ("toppling_vertex", "pushing_vertex"):
        if key in d:
            d[key] = (np.array(d[key]) * k).tolist()
    return d


@settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(k=st.floats(0.5, 3.0))
def test_scaling_invariance(seed_doc: dict[str, Any], k: float) -> None:
    """A uniform scale changes no verdict; mm margins scale by k, force margins stay."""
    base = check_admissible(parse_design(seed_doc))
    res = check_admissible(parse_design(_scaled(seed_doc, k)))
    assert res.failures == base.failures
    assert res.toppling is not None and base.toppling is not None
    mb, ms = base.toppling.margins, res.toppling.margins
    assert ms["u_L"] == pytest.approx(k * mb["u_L"], rel=1e-6)
    assert ms["eps"] == pytest.approx(k * mb["eps"], rel=1e-6)
    for key in ("N_A", "N_A'", "N_P", "wedge"):
        assert ms[key] == pytest.approx(mb[key], rel=1e-6, abs=1e-9)
    assert res.pushing is not None and base.pushing is not None
    assert res.pushing.margin_mm == pytest.approx(k * base.pushing.margin_mm, rel=1e-6)


@settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(lo=st.floats(0.0, 0.0875), hi=st.floats(0.0875, 0.39))
def test_friction_range_inside_the_passing_box_passes(
    seed_doc: dict[str, Any], lo: float, hi: float
) -> None:
    """§6/§13: every mu_g range within [0, 0.400] passes toppling (exact corner test)."""
    d = copy.deepcopy(seed_doc)
    d["part"]["mu_gripper"] = [lo, hi]
    res = check_admissible(parse_design(d))
    assert res.toppling is not None and res.toppling.ok


@settings(
    max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(seed=st.integers(0, 10_000))
def test_random_designs_complete_with_a_sorted_json_verdict(seed: int) -> None:
    from hypothesis import assume

    from core.errors import GeometryError
    from tests.support.generators import build_jaws_for_part, random_convex_part

    try:
        doc = build_jaws_for_part(random_convex_part(seed), seed)
    except GeometryError:  # the generator found no visible chain edge for this part
        assume(False)
        return
    out = check_admissible(parse_design(doc)).to_dict()
    assert out["failures"] == sorted(set(out["failures"]))
    assert out["admissible"] == (not out["failures"])
    json.dumps(out, allow_nan=False)


def test_final_grasp_conditions_fail_by_hand(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["left"]["segments"] = d["jaws"]["left"]["segments"][1:]  # only [a7, a8] on L
    res = check_admissible(parse_design(d))
    assert res.failures == ("FORM_CLOSURE",)
    assert res.form_closure is not None and res.form_closure.margin <= 0
    d = copy.deepcopy(seed_doc)
    d["part"]["vertex_clearance"] = 0.1  # the seed's tips sit on vertices (EPS_FINAL, §13)
    assert check_admissible(parse_design(d)).failures == ("EPS_FINAL",)
    d = copy.deepcopy(seed_doc)
    d["min_contact_length"] = 40.0  # [a3, a4] is 32.58 mm long
    res = check_admissible(parse_design(d))
    assert res.failures == ("LENGTH",)
    assert res.length is not None and res.length.segments["R2"]["length_mm"] == pytest.approx(
        32.583, abs=1e-3
    )


def test_contact_lost_by_hand(seed_doc: dict[str, Any]) -> None:
    """A declared A above the part's top at theta = 0 has no contact until V_4 rises to it."""
    v3, v4 = np.array([33.921, 78.931]), np.array([-6.669, 103.035])
    p = (v3 + 0.99 * (v4 - v3)).tolist()  # z = 102.8 mm > z_top = 96.2 mm
    d = copy.deepcopy(seed_doc)
    d["jaws"]["right"]["segments"][1] = [v3.tolist(), p]
    d["toppling_vertex"] = p
    res = check_admissible(parse_design(d))
    assert "CONTACT_LOST" in res.failures
    top = res.to_dict()["toppling"]
    assert top["fail_code"] == "CONTACT_LOST" and top["intervals"]["CONTACT_LOST"][0][0] == 0.0
    # V_4 = 102.8 when r_4 sin(theta + alpha_4) = z: closed form of the interval end
    a = res.contacts_used[0]
    assert a is not None
    z = float(a[1])  # the snapped A
    r4, a4 = float(np.hypot(37.5, 96.2)), float(np.arctan2(96.2, 37.5))
    end = np.degrees(np.arcsin(z / r4) - a4)
    assert top["intervals"]["CONTACT_LOST"][0][1] == pytest.approx(end, abs=1e-6)
    assert res.pushing is None and res.trajectory is None and res.notes


def test_validation_node_lists_edges_snaps_roles_and_lengths(seed_design: Design) -> None:
    segs = {
        s["label"]: s for s in check_admissible(seed_design).to_dict()["validation"]["segments"]
    }
    assert segs["R2"]["edge"] == "e3" and segs["R2"]["roles"] == {"p": "tip", "q": "toppling"}
    assert segs["L2"]["roles"] == {"p": "tip", "q": "pushing"}
    assert segs["R1"]["length_mm"] == pytest.approx(58.637, abs=1e-3)
    assert max(segs["R1"]["snap_mm"]) < 6e-4


@settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    perm_r=st.permutations([0, 1]),
    perm_l=st.permutations([0, 1]),
    flips=st.lists(st.booleans(), min_size=4, max_size=4),
)
def test_segment_order_and_orientation_do_not_matter(
    seed_doc: dict[str, Any], perm_r: list[int], perm_l: list[int], flips: list[bool]
) -> None:
    """Relabelling the modules (order, p/q orientation) changes no verdict and no margin."""
    base = check_admissible(parse_design(seed_doc)).to_dict()
    d = copy.deepcopy(seed_doc)
    segs_r = [d["jaws"]["right"]["segments"][j] for j in perm_r]
    segs_l = [d["jaws"]["left"]["segments"][j] for j in perm_l]
    for j, seg in enumerate(segs_r + segs_l):
        if flips[j]:
            seg.reverse()
    d["jaws"]["right"]["segments"], d["jaws"]["left"]["segments"] = segs_r, segs_l
    out = check_admissible(parse_design(d)).to_dict()
    assert out["failures"] == base["failures"]
    assert out["contacts"]["used"] == base["contacts"]["used"]
    for key, val in base["toppling"]["margins"].items():
        assert out["toppling"]["margins"][key] == pytest.approx(val, abs=1e-9)
    assert out["form_closure"]["margin"] == pytest.approx(base["form_closure"]["margin"], abs=1e-9)


def test_snapshots_with_a_lost_contact_mark_it_undefined(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["pushing_vertex"] = [-6.669, 103.035]  # a5, above the part's top at theta = 0
    design = parse_design(d)
    assert "CONTACT_LOST" in check_admissible(design).failures
    snaps = motion_snapshots(design, [0.0, 25.0])
    assert snaps[0]["t"]["left"] is None and snaps[0]["jaws"]["left"] == []  # t_L undefined
    json.dumps(snaps, allow_nan=False)
    assert snaps[1]["t"]["left"] == pytest.approx(0.0, abs=1e-6)
