"""J_max synthesis from the part (issue 15): seed round trip, no-jaw failures, invariance."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from core.errors import DesignError
from core.mechanics.admissibility import check_admissible
from core.mechanics.design import design_to_dict, parse_design
from core.mechanics.synthesis import (
    REQUIREMENTS,
    SynthesisResult,
    contact_length,
    parse_part_document,
    synthesize_jaws,
)
from core.mechanics.tolerance_class import ToleranceClass

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "samples" / "seed"


def _part() -> dict:
    return json.loads((SEED / "part.json").read_text())


@pytest.fixture(scope="module")
def seed_result() -> SynthesisResult:
    return synthesize_jaws(_part())


def test_seed_part_document_is_the_seed_design_without_jaws() -> None:
    design = json.loads((SEED / "design.json").read_text())
    del design["jaws"]
    assert design == _part()


def test_seed_design_is_admissible_with_identified_contacts(seed_result: SynthesisResult) -> None:
    res = seed_result
    assert res.found and res.failure is None and res.design is not None
    assert res.design.toppling_vertex is None and res.design.pushing_vertex is None
    check = check_admissible(res.design)
    assert check.admissible, check.failures
    src = check.contacts.to_dict()["source"]
    assert src == {"toppling": "identified", "pushing": "identified"}
    # identified A, A' are endpoints of jaw R / jaw L segments
    a, a2 = check.contacts_used
    assert min(np.hypot(*(res.design.right.segments.reshape(-1, 2) - a).T)) < 1e-9
    assert min(np.hypot(*(res.design.left.segments.reshape(-1, 2) - a2).T)) < 1e-9


def test_seed_contact_length_at_least_canonical_j_max(seed_result: SynthesisResult) -> None:
    canonical = contact_length(parse_design((SEED / "design.json").read_text()))
    assert canonical == pytest.approx(208.017, abs=1e-3)
    assert seed_result.contact_length_mm >= canonical
    assert seed_result.contact_length_mm == pytest.approx(contact_length(seed_result.design))


def test_seed_round_trip_and_tolerance_class(seed_result: SynthesisResult) -> None:
    doc = seed_result.to_dict()
    assert doc["format"] == "jawqc.design-synthesis/1"
    again = parse_design(json.dumps(doc["design"]))
    assert again == seed_result.design
    assert check_admissible(again).admissible
    tc = seed_result.tclass
    assert tc is not None and tc.lambda_max is not None and tc.lambda_max > 0
    assert doc["tolerance_class"]["revision"] == tc.revision
    assert ToleranceClass.from_dict(tc.to_dict()).revision == tc.revision
    assert tc.j_min_check is not None and tc.j_min_check["admissible"]
    # every synthesized module lies on a part edge facing its jaw (no snapping needed)
    for side in ("right", "left"):
        for si in seed_result.check.validation.segments[side]:
            assert max(si.snap) < 1e-9
    assert {s["label"] for s in doc["segments"]} >= {"R1", "L1"}


def test_refinement_keeps_the_returned_design_off_the_boundary(
    seed_result: SynthesisResult,
) -> None:
    # the toppling vertex stays below the part's top at theta = 0 (96.2 mm: CONTACT_LOST above)
    # by at least the guard (1e-3 rho = 0.103 mm along e3, whose final slope is sin 149.3 deg)
    a = seed_result.check.contacts_used[0]
    guard_z = 1e-3 * 103.25 * math.sin(math.radians(124.296 + 25.0))
    assert 95.0 < a[1] < 96.2 - guard_z


def test_invariance_under_rigid_placement_of_the_part_document(
    seed_result: SynthesisResult,
) -> None:
    doc = _part()
    v = np.array(doc["part"]["vertices"], dtype=float)
    c = np.array(doc["part"]["com"], dtype=float)
    beta = math.radians(37.0)
    rot = np.array([[math.cos(beta), -math.sin(beta)], [math.sin(beta), math.cos(beta)]])
    shift = np.array([120.5, -33.25])
    moved = copy.deepcopy(doc)
    moved["part"]["vertices"] = (v @ rot.T + shift).tolist()
    moved["part"]["com"] = (c @ rot.T + shift).tolist()
    res = synthesize_jaws(moved)
    assert res.found
    assert res.normalisation is not None
    assert res.normalisation.rotation_deg == pytest.approx(-37.0)
    np.testing.assert_allclose(res.part.vertices, v, atol=1e-9)
    assert res.contact_length_mm == pytest.approx(seed_result.contact_length_mm, abs=1e-6)
    lengths = [s["length_mm"] for s in res.to_dict()["segments"]]
    ref = [s["length_mm"] for s in seed_result.to_dict()["segments"]]
    np.testing.assert_allclose(lengths, ref, atol=1e-6)


def test_no_admissible_jaw_names_the_requirement() -> None:
    # table friction 1.5 > the seed's pushing limit (1.37 at mu_g = 0, MECHANICS.md §13):
    # every pushing vertex tips the part while it is pushed, whatever the jaws
    doc = _part()
    doc["part"]["mu_surface"] = 1.5
    res = synthesize_jaws(doc)
    assert not res.found and res.design is None and res.failure is not None
    f = res.failure.to_dict()
    assert f["requirement"] in REQUIREMENTS
    assert f["codes"] and sum(f["codes"].values()) >= res.search["checks"] > 0
    assert "PUSH_TIP" in f["codes"] or "PUSH_JAM" in f["codes"]
    assert f["reason"] and f["meaning"] == REQUIREMENTS[f["requirement"]]


def test_invalid_part_is_a_reasoned_failure_not_an_error() -> None:
    doc = _part()
    doc["part"]["com"] = [80.0, 42.3]  # outside the part
    res = synthesize_jaws(doc)
    assert not res.found
    assert res.failure.requirement == "VALID_PART"
    assert "INPUT_COM" in res.failure.validation
    assert "INPUT_COM" in res.failure.reason


def test_part_document_refuses_jaws_and_unknown_keys() -> None:
    design = json.loads((SEED / "design.json").read_text())
    with pytest.raises(DesignError) as e:
        parse_part_document(design)
    assert e.value.path == "/jaws"
    with pytest.raises(DesignError) as e:
        parse_part_document({"part": _part()["part"], "colour": 1})
    assert e.value.path == "/colour"
    with pytest.raises(DesignError) as e:
        parse_part_document('{"part": ')
    assert "not valid JSON" in str(e.value)
    bad = _part()
    bad["part"]["theta_f_deg"] = "25"
    with pytest.raises(DesignError) as e:
        parse_part_document(bad)
    assert e.value.path == "/part/theta_f_deg"


def test_min_contact_length_is_respected() -> None:
    doc = _part()
    doc["min_contact_length"] = 40.0
    res = synthesize_jaws(doc)
    if res.found:
        assert res.design.min_contact_length == 40.0
        for side in ("right", "left"):
            for si in res.check.validation.segments[side]:
                assert si.length >= 40.0 - 1e-9
    else:
        assert res.failure.requirement in REQUIREMENTS


def test_library_does_not_import_test_support() -> None:
    code = (
        "import sys, json\n"
        "from core.mechanics import synthesis\n"
        "print(json.dumps(sorted(m for m in sys.modules if m == 'tests' or m.startswith('tests.'))))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert json.loads(out.stdout) == []
    src = (ROOT / "core/mechanics/synthesis.py").read_text() + (
        ROOT / "core/mechanics/_synthesis.py"
    ).read_text()
    assert "tests.support" not in src and "from tests" not in src


def test_design_to_dict_of_result_is_parseable_design(seed_result: SynthesisResult) -> None:
    d = design_to_dict(seed_result.design)
    assert set(d) >= {"part", "jaws"}
    assert d["jaws"]["right"]["segments"] and d["jaws"]["left"]["segments"]


def test_vertex_clearance_wider_than_every_edge_leaves_no_jaw_side() -> None:
    doc = _part()
    doc["part"]["vertex_clearance"] = 60.0  # > half of every seed edge (the longest is 78.0)
    res = synthesize_jaws(doc)
    assert not res.found and res.failure.requirement == "JAW_SIDE"
    assert res.failure.side in ("right", "left") and "eps = 60" in res.failure.reason


def test_trimming_kernel_keeps_the_free_edges_and_ends_at_the_contact() -> None:
    from core.mechanics._synthesis import chain_edges, rotated_part, trim_jaw
    from core.mechanics.geometry import part_geometry

    part = _part()["part"]
    v = np.array(part["vertices"], dtype=float)
    geom = part_geometry(v, np.array(part["com"]), math.radians(25.0))
    theta = np.linspace(0.0, geom.theta_f, 241)
    rot = rotated_part(geom, theta)
    chain = chain_edges(geom, "right", 0.0, 1.0, 1e-9)
    assert [c.edge for c in chain] == [0, 1, 2]  # e1, e2, e3 face jaw R at 25 deg
    # contact at the canonical a4 on e3 (MECHANICS.md §13)
    e3 = chain[2]
    s_a4 = float(np.dot(np.array([5.905, 95.568]) - e3.p0, e3.u))
    tr = trim_jaw(rot, theta, chain, 2, s_a4, "right", thr=5e-4, dilation=0.05, min_piece=1.0)
    assert tr is not None and tr.contact_piece >= 0
    pieces = {chain[e].edge: (a, b) for e, a, b in tr.pieces}
    # e2 is free over its whole length (the canonical [a1, a2]); on e3 the module ends at a4
    assert pieces[1][0] == pytest.approx(0.0, abs=1e-9)
    assert pieces[1][1] == pytest.approx(chain[1].length, abs=1e-9)
    e, a, b = tr.pieces[tr.contact_piece]
    assert chain[e].edge == 2 and b == pytest.approx(s_a4, abs=1e-9) and a < 0.1
    # the base e1 is swept by the part as it rotates: no module there
    assert 0 not in pieces


def test_an_admitted_design_with_a_negative_force_margin_is_not_returned() -> None:
    # check_admissible admitted the synthesized design of random_convex_part(1, 50) while its
    # toppling margins said N_A = -29.9 W (a pole of the §5.2 forces near 4.0 deg between the
    # sign samples; the reference finds SEPARATION on [3.99, 4.01] deg): the synthesis guard
    from dataclasses import replace

    from core.mechanics.synthesis import _margins_positive

    res = check_admissible(parse_design((SEED / "design.json").read_text()))
    assert res.admissible and _margins_positive(res)
    bad = replace(res.toppling, margins={**res.toppling.margins, "N_A": -29.85})
    assert not _margins_positive(replace(res, toppling=bad))
    assert "MARGIN_SIGN" in REQUIREMENTS
