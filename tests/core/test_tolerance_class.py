"""Problem (2), the tolerance class (MECHANICS.md §10, §13) and its class file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from core.errors import ClassFileError, GeometryError
from core.mechanics.admissibility import check_admissible
from core.mechanics.design import Design, parse_design
from core.mechanics.geometry import part_geometry
from core.mechanics.tolerance_class import (
    CLASS_FORMAT,
    ClassSegment,
    ToleranceClass,
    _fc_length_bound,
    class_revision,
    jaw_at_lambda,
    tolerance_class,
)

SAMPLES = Path(__file__).resolve().parents[2] / "samples" / "seed"


def _design(name: str) -> Design:
    return parse_design((SAMPLES / name).read_text())


@pytest.fixture(scope="module")
def seed_class() -> ToleranceClass:
    return tolerance_class(_design("design.json"))


@pytest.fixture(scope="module")
def paper_class() -> ToleranceClass:
    return tolerance_class(_design("design-paper-labels.json"))


def _lengths(d: Design) -> list[float]:
    return [float(np.hypot(*(q - p))) for js in (d.right, d.left) for p, q in js.segments]


def test_seed_lambda_max_is_the_length_of_r1_over_two(seed_class: ToleranceClass) -> None:
    tc = seed_class
    assert tc.admissible
    assert tc.binding == "LENGTH(R1)"
    # §13: 58.637 / 2 = 29.318 (29.31846 from the unsnapped Table-1 endpoints; the model
    # snaps endpoints onto their edges first, which shortens R1 by 0.3 um: 29.31830)
    assert tc.lambda_max == pytest.approx(29.3183, abs=2e-4)
    r1 = next(s for s in tc.segments if s.label == "R1")
    assert r1.roles == ("tip", "tip")
    assert tc.lambda_max == pytest.approx(r1.length / 2, abs=1e-12)
    assert tc.length_bounds["R2"] == pytest.approx(32.583, abs=1e-3)
    assert tc.length_bounds["L1"] == pytest.approx(34.696, abs=1e-3)
    assert tc.lambda_fc_length_diagnostic is None


def test_seed_contacts_and_roles(seed_class: ToleranceClass) -> None:
    tc = seed_class
    np.testing.assert_allclose(tc.toppling_vertex, [5.905, 95.568], atol=1e-3)  # a4
    np.testing.assert_allclose(tc.pushing_vertex, [-6.641, 3.707], atol=1e-3)  # a8
    roles = {s.label: s.roles for s in tc.segments}
    assert roles == {
        "R1": ("tip", "tip"),
        "R2": ("tip", "toppling"),
        "L1": ("tip", "tip"),
        "L2": ("tip", "pushing"),
    }
    # J_max in the class declares the used contacts and carries explicit plates
    assert tc.design.toppling_vertex is not None and tc.design.pushing_vertex is not None
    assert tc.design.right.plate is not None and tc.design.right.plate.x_front == pytest.approx(
        51.403
    )
    assert tc.design.left.plate is not None and tc.design.left.plate.z_lo == pytest.approx(1.8535)


def test_seed_j_min_segments_and_self_check(seed_class: ToleranceClass) -> None:
    tc = seed_class
    assert tc.j_min is not None
    lengths = _lengths(tc.j_min)
    assert lengths[0] == pytest.approx(2e-6, abs=1e-9)
    np.testing.assert_allclose(lengths[1:], [3.27, 10.76, 18.09], atol=0.01)
    assert tc.j_min.toppling_vertex is None and tc.j_min.pushing_vertex is None
    assert tc.j_min_check is not None
    assert tc.j_min_check["admissible"] is True
    assert tc.j_min_check["same_contacts"] is True
    assert tc.j_min_check["failures"] == []


def test_paper_labels_class_is_empty_with_the_fc_length_diagnostic(
    paper_class: ToleranceClass,
) -> None:
    tc = paper_class
    assert not tc.admissible
    assert tc.lambda_max is None and tc.binding is None and tc.j_min is None
    assert {"CONTACT_MISMATCH", "TOPPLE_KIN", "TRAJ_COLLISION"} <= set(tc.check.failures)
    assert tc.lambda_fc_length_diagnostic == pytest.approx(23.702, abs=1e-3)  # [a7, a8] / 2
    assert tc.diagnostic_binding == "LENGTH(L2)"
    d = tc.to_dict()
    assert d["lambda_max"] is None and d["j_min"] is None and d["admissible"] is False


def test_lemma_1_every_lambda_below_lambda_max_is_admissible(seed_class: ToleranceClass) -> None:
    """Random J(lambda), lambda in [0, lambda_max), checked as standalone designs (§10)."""
    tc = seed_class
    assert tc.lambda_max is not None
    rng = np.random.default_rng(3)
    lams = [0.0, *rng.uniform(0.0, tc.lambda_max, 4).tolist(), tc.lambda_max - 1e-3]
    for lam in lams:
        d = jaw_at_lambda(tc, lam, declare_contacts=False)
        res = check_admissible(d)
        assert res.admissible, (lam, res.failures)
        np.testing.assert_allclose(res.contacts_used[0], tc.toppling_vertex, atol=1e-6)
        np.testing.assert_allclose(res.contacts_used[1], tc.pushing_vertex, atol=1e-6)


def test_lambda_beyond_the_length_bound_cannot_be_built(seed_class: ToleranceClass) -> None:
    tc = seed_class
    assert tc.lambda_max is not None
    with pytest.raises(GeometryError, match="R1"):
        jaw_at_lambda(tc, tc.lambda_max + 1e-4)
    with pytest.raises(GeometryError):
        jaw_at_lambda(tc, -0.1)


def test_min_contact_length_lowers_lambda_and_a_shorter_jaw_fails_length() -> None:
    doc = json.loads((SAMPLES / "design.json").read_text())
    doc["min_contact_length"] = 2.0
    tc = tolerance_class(parse_design(doc))
    assert tc.binding == "LENGTH(R1)"
    r1 = next(s for s in tc.segments if s.label == "R1")
    assert tc.lambda_max == pytest.approx((r1.length - 2.0) / 2, abs=1e-12)
    assert tc.j_min is not None and tc.j_min_check is not None
    assert tc.j_min_check["admissible"] is True
    assert min(_lengths(tc.j_min)) == pytest.approx(2.0, abs=1e-5)


def test_form_closure_binds_before_length_on_a_pinwheel() -> None:
    """Square held on four sides; each segment shrinks toward a pinwheel corner: FC is lost at
    lambda = 0.9 (all contact moments then share one sign) while the lengths allow 1.8."""
    geom = part_geometry(
        np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]) - 1.0 + 1.0,
        np.array([1.0, 1.0]),
        0.1,
    )

    def seg(label: str, p, q, n) -> ClassSegment:
        return ClassSegment(
            label,
            "right",
            0,
            np.array(p, float),
            np.array(q, float),
            ("toppling", "tip"),
            np.array(n, float),
        )

    segs = (
        seg("R1", [-1.0, -0.9], [-1.0, 0.9], [1.0, 0.0]),
        seg("R2", [1.0, 0.9], [1.0, -0.9], [-1.0, 0.0]),
        seg("R3", [-0.9, 1.0], [0.9, 1.0], [0.0, -1.0]),
        seg("R4", [0.9, -1.0], [-0.9, -1.0], [0.0, 1.0]),
    )
    bound = _fc_length_bound(
        segs, geom, 0.0, tol=__import__("core.tolerances").tolerances.DEFAULT_TOL
    )
    assert bound.binding == "FORM_CLOSURE"
    assert bound.lambda_len == pytest.approx(1.8)
    assert bound.value == pytest.approx(0.9, abs=2e-6)


def test_class_file_round_trip_is_bit_identical(seed_class: ToleranceClass) -> None:
    doc = seed_class.to_dict()
    assert doc["format"] == CLASS_FORMAT
    assert len(doc["revision"]) == 64 and doc["revision"] == class_revision(doc)
    text = json.dumps(doc, indent=2)
    back = ToleranceClass.from_dict(text)
    assert back.to_dict() == doc
    assert back.revision == seed_class.revision
    assert back.lambda_max == seed_class.lambda_max and back.binding == "LENGTH(R1)"
    assert back.check.admissible
    # J(lambda) from the loaded class equals J(lambda) from the computed one
    a, b = jaw_at_lambda(back, 10.0), jaw_at_lambda(seed_class, 10.0)
    np.testing.assert_array_equal(a.right.segments, b.right.segments)
    np.testing.assert_array_equal(a.left.segments, b.left.segments)


def test_revision_depends_on_every_input() -> None:
    d = _design("design.json")
    r0 = tolerance_class(d).revision
    assert tolerance_class(d, t_vertex=0.05).revision != r0
    assert tolerance_class(d, scanner_sigma=0.03).revision != r0
    assert tolerance_class(d).revision == r0  # deterministic


def test_tampered_class_files_are_rejected(seed_class: ToleranceClass) -> None:
    doc = seed_class.to_dict()
    bad = json.loads(json.dumps(doc))
    bad["lambda_max"] = 40.0
    with pytest.raises(ClassFileError, match="revision"):
        ToleranceClass.from_dict(bad)
    bad = json.loads(json.dumps(doc))
    bad["revision"] = "0" * 64
    with pytest.raises(ClassFileError, match="revision"):
        ToleranceClass.from_dict(bad)
    bad = json.loads(json.dumps(doc))
    bad["design"]["jaws"]["right"]["segments"][0][0][0] += 0.01
    with pytest.raises(ClassFileError):
        ToleranceClass.from_dict(bad)
    bad = dict(doc, format="jawqc.tolerance-class/0")
    with pytest.raises(ClassFileError, match="format"):
        ToleranceClass.from_dict(bad)
    bad = dict(doc, extra=1)
    with pytest.raises(ClassFileError, match="unknown"):
        ToleranceClass.from_dict(bad)
    with pytest.raises(ClassFileError, match="JSON"):
        ToleranceClass.from_dict("{not json")


def test_jaw_at_lambda_from_a_design_equals_from_its_class(seed_class: ToleranceClass) -> None:
    d = jaw_at_lambda(_design("design.json"), 5.0)
    c = jaw_at_lambda(seed_class, 5.0)
    np.testing.assert_allclose(d.right.segments, c.right.segments, atol=1e-12)
    np.testing.assert_allclose(d.left.segments, c.left.segments, atol=1e-12)
    # tips moved by exactly 5 mm, the contacts stayed
    moved = np.hypot(*(c.right.segments[1, 0] - seed_class.design.right.segments[1, 0]))
    assert moved == pytest.approx(5.0)
    np.testing.assert_array_equal(c.right.segments[1, 1], seed_class.design.right.segments[1, 1])
    assert math.isclose(
        float(np.hypot(*(c.right.segments[0, 1] - c.right.segments[0, 0]))),
        next(s.length for s in seed_class.segments if s.label == "R1") - 10.0,
    )


def test_form_closure_binds_on_the_seed_without_r1() -> None:
    """Seed minus [a1, a2]: J_max admissible, FC (not length) bounds lambda; lambda just above
    lambda_max is not admissible (FORM_CLOSURE), just below it is."""
    doc = json.loads((SAMPLES / "design.json").read_text())
    del doc["jaws"]["right"]["segments"][0]
    tc = tolerance_class(parse_design(doc))
    assert tc.admissible and tc.binding == "FORM_CLOSURE"
    assert tc.lambda_max is not None and tc.lambda_max < min(tc.length_bounds.values())
    assert tc.j_min_check is not None and tc.j_min_check["admissible"] is True
    below = check_admissible(jaw_at_lambda(tc, tc.lambda_max - 2e-6, declare_contacts=False))
    above = check_admissible(jaw_at_lambda(tc, tc.lambda_max + 1e-5, declare_contacts=False))
    assert below.admissible
    assert above.failures == ("FORM_CLOSURE",)


@pytest.mark.parametrize("s", [0.5, 2.0])
def test_lambda_max_scales_with_the_design(s: float, seed_class: ToleranceClass) -> None:
    """Scaling part, COM and jaws by s scales lambda_max by s and keeps the binding."""
    doc = json.loads((SAMPLES / "design.json").read_text())
    doc["part"]["vertices"] = [[x * s, z * s] for x, z in doc["part"]["vertices"]]
    doc["part"]["com"] = [c * s for c in doc["part"]["com"]]
    for side in ("right", "left"):
        doc["jaws"][side]["segments"] = [
            [[x * s, z * s] for x, z in seg] for seg in doc["jaws"][side]["segments"]
        ]
    tc = tolerance_class(parse_design(doc))
    assert tc.binding == seed_class.binding
    assert tc.lambda_max is not None and seed_class.lambda_max is not None
    assert tc.lambda_max == pytest.approx(s * seed_class.lambda_max, rel=1e-9)
    assert tc.j_min_check is not None and tc.j_min_check["admissible"] is True


def test_part_and_design_names_label_the_file_without_changing_the_revision(
    seed_class: ToleranceClass,
) -> None:
    named = seed_class.labelled(part_name="gear blank 7", design_name="seed J_max rev B")
    doc = named.to_dict()
    assert (doc["part_name"], doc["design_name"]) == ("gear blank 7", "seed J_max rev B")
    # the labels are not inputs of Problem (2): the same content keeps its revision
    assert named.revision == seed_class.revision == class_revision(doc)
    back = ToleranceClass.from_dict(json.dumps(doc))
    assert (back.part_name, back.design_name) == ("gear blank 7", "seed J_max rev B")
    assert back.to_dict() == doc
    # an old class file (no labels) still loads, with no names
    old = seed_class.to_dict()
    assert "part_name" not in old and ToleranceClass.from_dict(old).part_name is None


def test_a_label_that_is_not_a_string_is_rejected(seed_class: ToleranceClass) -> None:
    doc = seed_class.to_dict() | {"part_name": 7}
    with pytest.raises(ClassFileError, match="part_name must be a non-empty string"):
        ToleranceClass.from_dict(doc)
