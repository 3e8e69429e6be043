"""Design document parsing, round trip and plate defaults (core.mechanics.design, issue 2, MECHANICS §1.6)."""

from __future__ import annotations

import copy
import json
from typing import Any

import numpy as np
import pytest

from core.errors import DesignError
from core.mechanics.design import (
    Design,
    FrictionRange,
    PlateSpec,
    design_to_dict,
    module_polygons,
    parse_design,
    resolve_plate,
)


def test_seed_parses_with_the_given_numbers(seed_design: Design) -> None:
    d = seed_design
    assert d.part.vertices.shape == (5, 2)
    assert d.part.mu_gripper == FrictionRange(0.0875, 0.0875)
    assert d.right.segments.shape == (2, 2, 2)
    assert d.left.segments[1, 1].tolist() == [-6.641, 3.707]
    assert d.toppling_vertex is None and d.pushing_vertex is None
    assert d.min_contact_length == 0.0
    assert not d.part.vertices.flags.writeable


def test_paper_labels_are_declared(seed_paper_design: Design) -> None:
    assert seed_paper_design.toppling_vertex is not None
    assert seed_paper_design.toppling_vertex.tolist() == [33.921, 78.931]
    assert seed_paper_design.pushing_vertex is not None
    assert seed_paper_design.pushing_vertex.tolist() == [-39.767, 42.044]


def test_round_trip_is_exact(seed_design: Design, seed_paper_design: Design) -> None:
    for d in (seed_design, seed_paper_design):
        again = parse_design(json.dumps(design_to_dict(d)))
        assert again == d
        assert design_to_dict(again) == design_to_dict(d)


def test_round_trip_keeps_ranges_plates_and_min_length(seed_doc: dict[str, Any]) -> None:
    doc = copy.deepcopy(seed_doc)
    doc["part"]["mu_surface"] = [0.05, 0.3]
    doc["jaws"]["left"]["plate"] = {"thickness": 12.5, "z_lo": 1.0}
    doc["min_contact_length"] = 2.0
    d = parse_design(doc)
    assert d.part.mu_surface == FrictionRange(0.05, 0.3)
    assert d.left.plate == PlateSpec(thickness=12.5, z_lo=1.0)
    out = design_to_dict(d)
    assert out["jaws"]["left"]["plate"] == {"thickness": 12.5, "z_lo": 1.0}
    assert parse_design(out) == d


def test_bytes_and_str_are_accepted(seed_doc: dict[str, Any]) -> None:
    text = json.dumps(seed_doc)
    assert parse_design(text.encode()) == parse_design(text) == parse_design(seed_doc)


def test_seed_default_plates_match_mechanics_13(seed_design: Design) -> None:
    r = resolve_plate(seed_design, "right")
    assert r.x_front == pytest.approx(51.403, abs=1e-9)
    assert (r.z_lo, r.z_hi) == pytest.approx((16.638, 100.568), abs=1e-9)
    assert (r.thickness, r.depth) == (10.0, 20.0)
    left = resolve_plate(seed_design, "left")
    assert left.x_front == pytest.approx(-53.032, abs=1e-9)
    assert (left.z_lo, left.z_hi) == pytest.approx((1.8535, 108.035), abs=1e-9)


def test_explicit_plate_fields_override_one_by_one(seed_doc: dict[str, Any]) -> None:
    doc = copy.deepcopy(seed_doc)
    doc["jaws"]["right"]["plate"] = {"x_front": 60.0, "depth": 5.0}
    r = resolve_plate(parse_design(doc), "right")
    assert (r.x_front, r.depth) == (60.0, 5.0)
    assert (r.thickness, r.z_lo, r.z_hi) == pytest.approx((10.0, 16.638, 100.568))


def test_plate_default_includes_final_part_vertices(seed_doc: dict[str, Any]) -> None:
    # a short right jaw near the top: x_f is still set by v2' = (46.403, 21.638)
    doc = copy.deepcopy(seed_doc)
    doc["jaws"]["right"]["segments"] = [[[33.921, 78.931], [5.905, 95.568]]]
    r = resolve_plate(parse_design(doc), "right")
    assert r.x_front == pytest.approx(51.403, abs=1e-3)
    assert r.z_lo == pytest.approx(73.931)


def test_module_polygons_are_ccw_trapezoids_and_plate(seed_design: Design) -> None:
    plate = resolve_plate(seed_design, "right")
    polys = module_polygons(seed_design.right.segments, plate, "right")
    assert len(polys) == 3
    for poly in polys:
        x, z = poly[:, 0], poly[:, 1]
        assert np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)) > 0
    trap = {tuple(p) for p in polys[0].tolist()}
    assert trap == {(46.403, 21.638), (33.921, 78.931), (51.403, 78.931), (51.403, 21.638)}
    xs = polys[-1][:, 0]
    assert (xs.min(), xs.max()) == pytest.approx((51.403, 61.403))
    left = module_polygons(seed_design.left.segments, resolve_plate(seed_design, "left"), "left")
    assert left[-1][:, 0].min() == pytest.approx(-63.032)


def _mutate(doc: dict[str, Any], path: list[Any], value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(doc)
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "pointer", "words"),
    [
        (["part", "colour"], "red", "/part/colour", "unknown key"),
        (["extra"], 1, "/extra", "unknown key"),
        (["jaws", "middle"], {}, "/jaws/middle", "unknown key"),
        (["part", "theta_f_deg"], "25", "/part/theta_f_deg", "number"),
        (["part", "theta_f_deg"], True, "/part/theta_f_deg", "boolean"),
        (["part", "com"], [1.0], "/part/com", "point"),
        (["part", "vertices", 2], [1.0, 2.0, 3.0], "/part/vertices/2", "point"),
        (["part", "vertices", 1, 0], float("inf"), "/part/vertices/1/0", "finite"),
        (["part", "mu_gripper"], [0.1, 0.2, 0.3], "/part/mu_gripper", "[min, max]"),
        (["part", "mu_surface"], "low", "/part/mu_surface", "[min, max]"),
        (["jaws", "right", "segments", 0], [[1, 2]], "/jaws/right/segments/0", "segment"),
        (
            ["jaws", "left", "plate"],
            {"x_front": 1, "width": 3},
            "/jaws/left/plate/width",
            "unknown",
        ),
        (["jaws", "left", "plate"], [1, 2], "/jaws/left/plate", "object"),
        (["toppling_vertex"], [1, 2, 3], "/toppling_vertex", "point"),
        (["min_contact_length"], "2", "/min_contact_length", "number"),
    ],
)
def test_malformed_documents_name_the_field(
    seed_doc: dict[str, Any], path: list[Any], value: Any, pointer: str, words: str
) -> None:
    with pytest.raises(DesignError) as info:
        parse_design(_mutate(seed_doc, path, value))
    assert info.value.path == pointer
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_keys_and_bad_json(seed_doc: dict[str, Any]) -> None:
    doc = copy.deepcopy(seed_doc)
    del doc["part"]["com"]
    with pytest.raises(DesignError, match="missing required key 'com'") as info:
        parse_design(doc)
    assert info.value.path == "/part/com"
    with pytest.raises(DesignError, match="not valid JSON"):
        parse_design("{not json")
    with pytest.raises(DesignError, match="non-finite"):
        parse_design(json.dumps(seed_doc).replace("25.0", "NaN"))
    with pytest.raises(DesignError, match="expected an object"):
        parse_design("[1, 2]")
    with pytest.raises(DesignError, match="UTF-8"):
        parse_design(b"\xff\xfe")


def test_geometric_nonsense_parses(seed_doc: dict[str, Any]) -> None:
    """Geometry is judged by validation codes, not by the parser (interfaces.md)."""
    doc = _mutate(seed_doc, ["part", "vertices"], [[0, 0], [1, 0]])
    doc["part"]["mu_gripper"] = [0.5, 0.1]
    d = parse_design(doc)
    assert d.part.vertices.shape == (2, 2)
    assert d.part.mu_gripper == FrictionRange(0.5, 0.1)


def test_assert_jaw_close_names_the_worst_endpoint(seed_design: Design) -> None:
    from tests.support.generators import assert_jaw_close

    assert_jaw_close(seed_design, parse_design(design_to_dict(seed_design)))
    moved = design_to_dict(seed_design)
    moved["jaws"]["left"]["segments"][1][0][1] += 0.01
    with pytest.raises(AssertionError, match=r"L2\.p differs by 0\.01"):
        assert_jaw_close(seed_design, parse_design(moved), tol=1e-3)
    assert_jaw_close(seed_design, parse_design(moved), tol=0.02)
