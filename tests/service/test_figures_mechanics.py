"""Mechanics pictures: valid SVG with the expected elements (not pixels)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from core.mechanics.admissibility import motion_snapshots, toppling_graph_data
from core.mechanics.design import parse_design
from core.mechanics.tolerance_class import ToleranceClass, tolerance_class
from service.figures import mechanics

ROOT = Path(__file__).resolve().parents[2]
SVG_NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def seed_class() -> ToleranceClass:
    return tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))


def _ids(svg: str) -> set[str]:
    root = ET.fromstring(svg)
    assert root.tag == f"{SVG_NS}svg"
    return {el.get("id", "") for el in root.iter()}


def _text(svg: str) -> str:
    root = ET.fromstring(svg)
    return " ".join(t for el in root.iter(f"{SVG_NS}text") for t in el.itertext())


def test_class_figure_has_part_both_jaw_states_contacts_and_title(
    seed_class: ToleranceClass,
) -> None:
    svg = mechanics.class_figure_svg(seed_class)
    ids = _ids(svg)
    assert "part" in ids
    assert {"jmax-right-0", "jmax-right-2", "jmax-left-1"} <= ids  # modules and the plate
    assert {"jmin-right-0", "jmin-right-1", "jmin-left-0", "jmin-left-1"} <= ids
    assert {"contact-A", "contact-A2"} <= ids
    text = _text(svg)
    assert "29.3183" in text and "LENGTH(R1)" in text
    for label in ("R1", "R2", "L1", "L2"):
        assert label in text


def test_empty_class_figure_says_so() -> None:
    tc = tolerance_class(
        parse_design((ROOT / "samples" / "seed" / "design-paper-labels.json").read_text())
    )
    svg = mechanics.class_figure_svg(tc)
    assert "jmin-right-0" not in _ids(svg)
    assert "not admissible" in _text(svg) and "23.702" in _text(svg)


def test_toppling_graph_has_the_fig5_elements(seed_class: ToleranceClass) -> None:
    data = toppling_graph_data(seed_class.design)
    svg = mechanics.toppling_graph_svg(data)
    ids = _ids(svg)
    assert {"H", "F", "z_A", "maxV", "wedge-band-0"} <= ids
    assert {f"V-v{j}" for j in range(1, 6)} <= ids
    assert "z_A = 95.57 mm" in _text(svg)


def test_motion_snapshots_one_panel_per_theta(seed_class: ToleranceClass) -> None:
    snaps = motion_snapshots(seed_class.design, [0.0, 12.5, 25.0])
    svg = mechanics.motion_svg(snaps)
    ids = _ids(svg)
    assert {"part-0", "part-1", "part-2"} <= ids
    assert {"jaw-0-right-0", "jaw-2-left-2"} <= ids
    text = _text(svg)
    for th in ("0.0°", "12.5°", "25.0°"):
        assert th in text


def test_svg_is_deterministic(seed_class: ToleranceClass) -> None:
    assert mechanics.class_figure_svg(seed_class) == mechanics.class_figure_svg(seed_class)


def test_write_class_figures(seed_class: ToleranceClass, tmp_path: Path) -> None:
    paths = mechanics.write_class_figures(seed_class, tmp_path)
    assert sorted(p.name for p in paths) == sorted(mechanics.FIGURE_FILES)
    for p in paths:
        ET.fromstring(p.read_text())


def test_invalid_design_draws_the_class_figure_and_reports_the_rest(tmp_path: Path) -> None:
    import json

    doc = json.loads((ROOT / "samples" / "seed" / "design.json").read_text())
    doc["part"]["vertices"][2] = [20.0, 5.0]  # not convex: INPUT_PART
    tc = tolerance_class(parse_design(doc))
    skipped: list[tuple[str, str]] = []
    paths = mechanics.write_class_figures(tc, tmp_path, skipped=skipped)
    assert [p.name for p in paths] == ["tolerance-class.svg"]
    assert sorted(n for n, _ in skipped) == ["motion.svg", "toppling-graph.svg"]
    assert "not admissible" in _text(paths[0].read_text())
