"""Contact identification (MECHANICS.md §2.5) and the rules of §1 step 7."""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.contacts import identify_contact, resolve_contacts
from core.mechanics.design import Design, parse_design
from core.mechanics.validation import validate_design


def _gaps(cr: Any, side: str) -> dict[str, float | None]:
    return {n: g for n, _, g in cr.identified[side].gaps}


def test_seed_gaps_and_identified_contacts(seed_design: Design) -> None:
    cr = resolve_contacts(validate_design(seed_design))
    r, left = _gaps(cr, "right"), _gaps(cr, "left")
    # MECHANICS §13 (a): a1 9.677, a2 = a3 15.358, a4 32.026; a6 9.412, a7 28.674, a8 3.964
    assert r["R1.p"] == pytest.approx(9.677, abs=1e-3)
    assert r["R1.q"] == pytest.approx(15.358, abs=1e-3) == r["R2.p"]
    assert r["R2.q"] == pytest.approx(32.026, abs=1e-3)
    assert left["L1.p"] is None  # a5 above z_top = 96.2
    assert left["L1.q"] == pytest.approx(9.412, abs=1e-3)
    assert left["L2.p"] == pytest.approx(28.674, abs=1e-3)
    assert left["L2.q"] == pytest.approx(3.964, abs=1e-3)
    a, a2 = cr.identified["right"], cr.identified["left"]
    assert a.name == "R2.q" and a2.name == "L2.q"
    assert a.point is not None and a.point.tolist() == pytest.approx([5.905, 95.568], abs=1e-3)
    assert a.runner_up is not None and a.runner_up[0] == pytest.approx(25.445, abs=1e-3)
    assert a.lead == pytest.approx(6.58, abs=0.01)
    assert a2.runner_up is not None and a2.runner_up[0] == pytest.approx(6.180, abs=1e-3)
    assert a2.lead == pytest.approx(2.22, abs=0.01)
    assert cr.issues == () and not cr.stopped
    assert cr.roles == {
        "R1.p": "tip",
        "R1.q": "tip",
        "R2.p": "tip",
        "R2.q": "toppling",
        "L1.p": "tip",
        "L1.q": "tip",
        "L2.p": "tip",
        "L2.q": "pushing",
    }


def test_paper_labels_mismatch_and_shared_corner_is_fixed(seed_paper_design: Design) -> None:
    cr = resolve_contacts(validate_design(seed_paper_design))
    assert sorted(i.code for i in cr.issues) == ["CONTACT_MISMATCH", "CONTACT_MISMATCH"]
    assert not cr.stopped
    assert cr.roles["R1.q"] == cr.roles["R2.p"] == "toppling"  # a2 = a3 is one vertex
    assert cr.used["right"] is not None
    assert cr.used["right"].tolist() == pytest.approx([33.921, 78.931], abs=1e-3)
    out = cr.to_dict()
    assert out["identified"]["toppling"]["endpoint"] == "R2.q"
    assert out["source"] == {"toppling": "declared", "pushing": "declared"}


def test_declared_correct_contacts_pass(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["toppling_vertex"], d["pushing_vertex"] = [5.905, 95.568], [-6.641, 3.707]
    res = check_admissible(parse_design(d))
    assert res.admissible and res.failures == ()


def test_declared_contact_not_an_endpoint(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["toppling_vertex"] = [20.0, 87.0]
    res = check_admissible(parse_design(d))
    assert res.failures == ("CONTACT_MISMATCH", "INPUT_CONTACT")
    assert res.toppling is None  # stop


def test_declared_contact_on_the_other_jaw(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["pushing_vertex"] = [5.905, 95.568]  # a4 belongs to jaw R
    res = check_admissible(parse_design(d))
    assert res.failures == ("CONTACT_MISMATCH", "WRONG_SIDE")


def test_face_touch_first_is_ambiguous_and_stops(seed_doc: dict[str, Any]) -> None:
    # without [a7, a8], v5 meets the slanted face [a5, a6] (f = 6.18) before a6 (9.41)
    d = copy.deepcopy(seed_doc)
    d["jaws"]["left"]["segments"] = d["jaws"]["left"]["segments"][:1]
    res = check_admissible(parse_design(d))
    assert res.failures == ("INPUT_CONTACT_AMBIGUOUS",)
    assert res.toppling is None
    reason = res.to_dict()["contacts"]["identified"]["pushing"]["reason"]
    assert "not at a segment endpoint" in reason
    # declaring it lets the evaluation continue (diagnostics), verdict still negative
    d["pushing_vertex"] = [-39.767, 42.044]
    res = check_admissible(parse_design(d))
    assert "INPUT_CONTACT_AMBIGUOUS" in res.failures and res.toppling is not None


def test_no_endpoint_within_part_height(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    a5 = [-6.669, 103.035]
    p = [a5[0] + 0.05 * (-48.032 - a5[0]), a5[1] + 0.05 * (26.813 - a5[1])]  # z = 99.2 > 96.2
    d["jaws"]["left"]["segments"] = [[a5, p]]
    res = check_admissible(parse_design(d))
    assert res.failures == ("INPUT_CONTACT_AMBIGUOUS",)
    assert "height range" in res.to_dict()["contacts"]["identified"]["pushing"]["reason"]


def test_two_endpoints_tying_is_ambiguous(seed_doc: dict[str, Any]) -> None:
    """§2.5 "two endpoints tying within tau_id": jaw R ends R1 at the height of v3 (57.2 mm) on e2
    and R2 on e3 where its approach gap equals R1.q's (found by bisection, 25.445 mm): both touch
    first, so A is not unique (INPUT_CONTACT_AMBIGUOUS naming both, and the check stops)."""
    doc = copy.deepcopy(seed_doc)
    r1 = [[46.402959, 21.638055], [38.655041, 57.2]]
    r2 = [[33.920565, 78.930636], [16.966686, 88.998716]]
    doc["jaws"]["right"]["segments"] = [r1, r2]
    cr = resolve_contacts(validate_design(parse_design(doc)))
    gaps = _gaps(cr, "right")
    assert gaps["R1.q"] == pytest.approx(gaps["R2.q"], abs=1e-3)
    res = check_admissible(parse_design(doc))
    assert res.failures == ("INPUT_CONTACT_AMBIGUOUS",)
    msg = [i.message for i in cr.issues if i.code == "INPUT_CONTACT_AMBIGUOUS"]
    assert msg == ["endpoints R1.q, R2.q of jaw right touch first within tau_id = 0.001 mm"]
    assert res.toppling is None and res.trajectory is None  # step 7 stops the check
    # half a millimetre further along e3 R2.q leads by ~0.5 mm: identified, no ambiguity
    (x0, z0), (x1, z1) = r2
    k = 1.0 + 0.5 / math.hypot(x1 - x0, z1 - z0)  # extend R2 along e3 by 0.5 mm
    doc["jaws"]["right"]["segments"] = [r1, [r2[0], [x0 + k * (x1 - x0), z0 + k * (z1 - z0)]]]
    ok = resolve_contacts(validate_design(parse_design(doc)))
    assert ok.identified["right"].name == "R2.q"
    assert not [i for i in ok.issues if i.code == "INPUT_CONTACT_AMBIGUOUS"]


def test_resolve_contacts_equals_identify_contact_per_jaw(seed_doc: dict[str, Any]) -> None:
    """The shared sweep of resolve_contacts (part abscissae at both jaws' candidate heights at
    once) gives each jaw the result of identify_contact alone, on the seed and on a face-touch
    and a tie design."""
    docs = [copy.deepcopy(seed_doc) for _ in range(3)]
    docs[1]["jaws"]["left"]["segments"] = docs[1]["jaws"]["left"]["segments"][:1]
    docs[2]["jaws"]["right"]["segments"] = [
        [[46.402959, 21.638055], [38.655041, 57.2]],
        [[33.920565, 78.930636], [16.966686, 88.998716]],
    ]
    for doc in docs:
        vd = validate_design(parse_design(doc))
        cr = resolve_contacts(vd)
        for side in ("right", "left"):
            a, b = cr.identified[side], identify_contact(vd, side)
            assert (a.name, a.reason, a.f_star, a.runner_up) == (
                b.name,
                b.reason,
                b.f_star,
                b.runner_up,
            )
            assert [(n, g) for n, _, g in a.gaps] == [(n, g) for n, _, g in b.gaps]


# --- issue 10 item 1: a moving tip within tol_on_edge of A never displaces A -----------------

#: The seed with R2 shortened to its last 10 mm (issue 10 item 1): LENGTH(R2) binds with one
#: tip (R2.p) moving toward A = R2.q.
SHORT_R2 = [[14.503211, 90.462045], [5.905, 95.568]]


def _short_r2(seed_doc: dict[str, Any]) -> Design:
    doc = copy.deepcopy(seed_doc)
    doc["jaws"]["right"]["segments"][1] = SHORT_R2
    return parse_design(doc)


def test_tip_within_tol_on_edge_of_a_does_not_displace_a(seed_doc: dict[str, Any]) -> None:
    from core.mechanics.tolerance_class import jaw_at_lambda, tolerance_class

    tc = tolerance_class(_short_r2(seed_doc))
    assert tc.binding == "LENGTH(R2)"
    a = tc.toppling_vertex
    assert a is not None and math.hypot(a[0] - 5.905, a[1] - 95.568) < 1e-3
    # 9.952 ... 9.996 collided before the fix: the tip R2.p (first member of A's group) was used
    for lam in (9.951, 9.96, 9.97, 9.98, 9.99, 9.996, 9.9999):
        d = jaw_at_lambda(tc, lam, declare_contacts=False)
        idf = identify_contact(validate_design(d), "right")
        assert idf.name == "R2.q", (lam, idf.name)
        res = check_admissible(d)
        assert res.admissible, (lam, res.failures)
        used = res.contacts_used[0]
        assert used is not None and math.hypot(*(used - a)) == 0.0


def test_reference_identification_agrees_on_the_short_r2_design(seed_doc: dict[str, Any]) -> None:
    from core.mechanics.tolerance_class import tolerance_class
    from tests.reference import reference_check

    design = _short_r2(seed_doc)
    ref = reference_check(design, dtheta_deg=0.25, recheck_jmin=False)
    fast = tolerance_class(design)
    assert ref["admissible"] and fast.lambda_max is not None
    # the reference grouped endpoints as the fast code did and found 9.950000 before the fix
    assert ref["lambda"]["binding"] == "LENGTH(R2)"
    assert abs(ref["lambda_max"] - fast.lambda_max) <= 2e-6
