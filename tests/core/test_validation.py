"""Validation codes of MECHANICS.md §1: every code, order and stop rules, snapping, plates."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from core.mechanics.validation import validate_design


def _doc(seed_doc: dict[str, Any], **part: Any) -> dict[str, Any]:
    d = copy.deepcopy(seed_doc)
    d["part"].update(part)
    return d


def _codes(doc: dict[str, Any]) -> tuple[str, ...]:
    return check_admissible(parse_design(doc)).failures


def test_seed_is_valid_and_snaps_within_a_micron(seed_design: Any) -> None:
    vd = validate_design(seed_design)
    assert vd.issues == () and not vd.stopped
    edges = {s.label: s.edge for side in ("right", "left") for s in vd.segments[side]}
    assert edges == {"R1": 1, "R2": 2, "L1": 3, "L2": 4}  # e2, e3, e4, e5
    snaps = [d for side in ("right", "left") for s in vd.segments[side] for d in s.snap]
    assert max(snaps) < 6e-4  # MECHANICS §13: all within 0.0006 mm of their edges


@pytest.mark.parametrize(
    ("vertices", "words"),
    [
        ([[0, 0], [51.2, 0], [37.5, 96.2], [64.1, 57.2], [-32.2, 44.6]], "convex"),
        ([[0, 0], [-32.2, 44.6], [37.5, 96.2], [64.1, 57.2], [51.2, 0]], "v2"),
        ([[1, 0], [51.2, 0], [64.1, 57.2], [37.5, 96.2], [-32.2, 44.6]], "v1"),
        ([[0, 0], [51.2, 0], [51.2, 0], [37.5, 96.2], [-32.2, 44.6]], "repeated"),
        ([[0, 0], [25.6, 0], [51.2, 0], [37.5, 96.2], [-32.2, 44.6]], "above the table"),
        ([[0, 0], [51.2, 0], [64.1, 57.2], [50.8, 76.7], [37.5, 96.2], [-32.2, 44.6]], "collinear"),
        ([[0, 0], [51.2, 0]], "at least 3"),
    ],
)
def test_input_part(seed_doc: dict[str, Any], vertices: list[list[float]], words: str) -> None:
    vd = validate_design(parse_design(_doc(seed_doc, vertices=vertices)))
    assert "INPUT_PART" in vd.codes and vd.stopped
    assert any(words in i.message for i in vd.issues if i.code == "INPUT_PART")


def test_collinear_case_is_really_collinear() -> None:
    # (50.8, 76.7) is the midpoint of v3->v4 of the seed: guard the parametrised case above
    a, b, p = np.array([64.1, 57.2]), np.array([37.5, 96.2]), np.array([50.8, 76.7])
    d, e = b - a, p - a
    assert abs(d[0] * e[1] - d[1] * e[0]) < 1e-9


@pytest.mark.parametrize("com", [[70.0, 42.3], [-5.0, 10.0], [52.0, 1.0]])
def test_input_com(seed_doc: dict[str, Any], com: list[float]) -> None:
    assert _codes(_doc(seed_doc, com=com)) == ("INPUT_COM",)


@pytest.mark.parametrize("theta", [0.0, -3.0, 54.2, 90.0, 180.0])
def test_input_theta(seed_doc: dict[str, Any], theta: float) -> None:
    # theta_land = 54.17 deg for the seed (MECHANICS §13)
    assert _codes(_doc(seed_doc, theta_f_deg=theta)) == ("INPUT_THETA",)


@pytest.mark.parametrize(
    ("field", "value"),
    [("mu_gripper", [0.3, 0.1]), ("mu_surface", -0.1), ("vertex_clearance", -1.0)],
)
def test_input_friction(seed_doc: dict[str, Any], field: str, value: Any) -> None:
    assert _codes(_doc(seed_doc, **{field: value})) == ("INPUT_FRICTION",)


def test_negative_min_length_is_input_friction(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["min_contact_length"] = -1.0
    assert _codes(d) == ("INPUT_FRICTION",)


def test_group_1_to_3b_is_evaluated_fully_then_stops(seed_doc: dict[str, Any]) -> None:
    d = _doc(seed_doc, com=[70.0, 42.3], mu_gripper=[0.3, 0.1], theta_f_deg=60.0)
    res = check_admissible(parse_design(d))
    assert res.failures == ("INPUT_COM", "INPUT_FRICTION", "INPUT_THETA")
    assert res.contacts is None and res.toppling is None  # stop: nothing else evaluated
    out = res.to_dict()
    assert out["admissible"] is False and out["validation"]["stopped"] is True


def test_segment_off_edge_names_edge_and_distance(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["right"]["segments"][1][1] = [5.905, 96.568]  # a4 lifted 1 mm
    vd = validate_design(parse_design(d))
    msgs = [i.message for i in vd.issues if i.code == "INPUT_SEGMENT"]
    assert vd.codes == ("INPUT_SEGMENT",) and vd.stopped
    assert "R2" in msgs[0] and "e3" in msgs[0] and "0.8" in msgs[0]


def test_degenerate_and_empty_segments(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["right"]["segments"][1] = [[5.905, 95.568], [5.905, 95.568]]
    assert _codes(d) == ("INPUT_SEGMENT",)
    d = copy.deepcopy(seed_doc)
    d["jaws"]["left"]["segments"] = []
    assert _codes(d) == ("INPUT_SEGMENT",)


def test_wrong_side_segment(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["left"]["segments"].append(d["jaws"]["right"]["segments"][1])
    vd = validate_design(parse_design(d))
    assert vd.codes == ("WRONG_SIDE",) and vd.stopped
    assert "L3" in vd.issues[0].message and "e3" in vd.issues[0].message


@pytest.mark.parametrize(
    ("plate", "words"),
    [
        ({"x_front": 40.0}, "behind the plate front"),
        ({"z_lo": 0.0}, "above the table"),
        ({"z_lo": 50.0, "z_hi": 40.0}, "must exceed"),
        ({"thickness": 0.0}, "positive"),
    ],
)
def test_input_plate_does_not_stop(
    seed_doc: dict[str, Any], plate: dict[str, float], words: str
) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["right"]["plate"] = plate
    res = check_admissible(parse_design(d))
    assert "INPUT_PLATE" in res.failures
    assert any(words in i.message for i in res.validation.issues)
    assert res.toppling is not None  # no stop (§1.6)


def test_explicit_default_plate_is_valid(seed_doc: dict[str, Any]) -> None:
    d = copy.deepcopy(seed_doc)
    d["jaws"]["right"]["plate"] = {
        "x_front": 51.403,
        "thickness": 10,
        "z_lo": 16.638,
        "z_hi": 100.568,
    }
    assert _codes(d) == ()


def test_resolved_plates_equal_core_design_resolve_plate(seed_doc: dict[str, Any]) -> None:
    """Validation resolves the plates itself (reusing the final-pose vertices); every field equals
    core.mechanics.design.resolve_plate (DESIGN §2 defaults, explicit fields overriding one by one)."""
    from core.mechanics.design import resolve_plate
    from tests.support.generators import jitter_seed_design

    rng = np.random.default_rng(5)
    docs = [copy.deepcopy(seed_doc)]
    docs += [
        jitter_seed_design(rng, scale=float(rng.uniform(0.5, 2.0)), jitter=2.0) for _ in range(8)
    ]
    partial = copy.deepcopy(seed_doc)
    partial["jaws"]["right"]["plate"] = {"thickness": 4.0, "z_hi": 130.0}
    partial["jaws"]["left"]["plate"] = {"x_front": -70.0, "depth": 12.0}
    docs.append(partial)
    for doc in docs:
        d = parse_design(doc)
        vd = validate_design(d)
        for side in ("right", "left"):
            got, want = vd.plates[side], resolve_plate(d, side)
            assert got is not None
            for f in ("x_front", "thickness", "z_lo", "z_hi", "depth"):
                assert getattr(got, f) == pytest.approx(getattr(want, f), abs=1e-12), (side, f)
    assert vd.plates["right"].thickness == 4.0 and vd.plates["left"].x_front == -70.0


def test_scalar_shortcuts_equal_the_array_values(seed_design: Any) -> None:
    """The float shortcuts of validation and part_geometry give the arrays' values exactly:
    endpoint_xz is the snapped endpoints (same order as endpoints()), d is cross2(v, e / l),
    rho is max r, and the final-pose vertices are R(theta_f) v."""
    from core.mechanics.geometry import cross2, rotate

    vd = validate_design(seed_design)
    for side in ("right", "left"):
        assert vd.endpoint_xz[side] == [tuple(p.tolist()) for _, p in vd.endpoints(side)]
        names = [n for n, _ in vd.endpoints(side)]
        labels = [s.label for s in vd.segments[side]]
        assert names == [f"{lab}.{e}" for lab in labels for e in ("p", "q")]
    g = vd.geometry
    assert g is not None
    v = g.vertices
    e = np.concatenate((v[1:], v[:1])) - v
    assert np.array_equal(g.d, cross2(v, e / g.length[:, None]))
    assert g.rho == float(g.r.max()) and g.x2 == float(v[1, 0])
    assert np.array_equal(g.final_vertices(), rotate(v, g.theta_f))
    assert not g.d.flags.writeable and not g.final_vertices().flags.writeable
