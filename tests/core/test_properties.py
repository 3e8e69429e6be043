"""Property tests: the fast mechanics agree with the brute-force reference (MECHANICS.md §11/§12).

Designs come from tests.support.generators's generators (random convex parts with jaws built per
MECHANICS.md, and scaled/jittered seeds), filtered by the slow reference where admissibility is
needed. The reference runs at a coarse theta step here (CI); the dense 0.01 deg comparison is
benchmarks/accuracy_mechanics.py. Few examples each: the budget of this file is < 90 s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from core.mechanics.design import parse_design
from tests.reference import reference_check
from tests.reference.brute import reference_jaw_at_lambda
from tests.reference.corpus import (
    admitted_random_design,
    admitted_seed_jitter,
    reversed_segments,
    scaled_design,
    well_conditioned,
)
from tests.support.generators import build_jaws_for_part, jitter_seed_design, random_convex_part

STEP = 0.1  # deg, reference sampling in CI
SEEDS = st.integers(min_value=0, max_value=100_000)
FEW = settings(
    max_examples=4,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    derandomize=True,
)


def _rho(d: dict[str, Any]) -> float:
    v = np.asarray(d["part"]["vertices"], dtype=float)
    return float(np.max(np.hypot(v[:, 0], v[:, 1])))


def _raw_design(kind: str, seed: int) -> dict[str, Any]:
    """A generated design, not filtered (admissible or not)."""
    rng = np.random.default_rng(seed)
    if kind == "jitter":
        return jitter_seed_design(rng, scale=float(rng.uniform(0.5, 2.0)), jitter=2.0)
    d = build_jaws_for_part(random_convex_part(rng), rng)
    if (
        kind == "declared"
    ):  # contacts declared: toppling/trajectory run even if identification fails
        d["toppling_vertex"] = max(
            (w for g in d["jaws"]["right"]["segments"] for w in g), key=lambda w: w[1]
        )
        d["pushing_vertex"] = min(
            (w for g in d["jaws"]["left"]["segments"] for w in g), key=lambda w: w[1]
        )
    return d


def _admitted(kind: str, seed: int) -> dict[str, Any]:
    return admitted_seed_jitter(seed) if kind == "jitter" else admitted_random_design(seed)


# ----------------------------------------------------------------------------- generators


@FEW
@given(seed=SEEDS)
def test_generated_parts_and_jaws_pass_validation(seed: int) -> None:
    """random_convex_part / build_jaws_for_part obey MECHANICS.md §1 steps 1-6."""
    d = _raw_design("random", seed)
    ref = reference_check(d, dtheta_deg=1.0, lambda_search=False)
    bad = {"INPUT_PART", "INPUT_COM", "INPUT_THETA", "INPUT_FRICTION", "INPUT_SEGMENT"}
    bad |= {"WRONG_SIDE", "INPUT_PLATE", "INPUT_CONTACT"}
    assert not bad & set(ref["failures"]), ref["validation"]
    snaps = [max(s["snap_mm"]) for s in ref["validation"]["segments"]]
    assert max(snaps) < 1e-9  # built exactly on the edges at theta_f


def test_unjittered_seed_generator_rebuilds_the_canonical_jaws(seed_doc: dict[str, Any]) -> None:
    """jitter_seed_design(scale=1, jitter=0) is the seed J_max (snapped onto its edges)."""
    d = jitter_seed_design(0, scale=1.0, jitter=0.0)
    for side in ("right", "left"):
        got = np.asarray(d["jaws"][side]["segments"], float)
        want = np.asarray(seed_doc["jaws"][side]["segments"], float)
        assert np.allclose(got, want, atol=1e-3)  # Table 1 projected: within 0.0006 mm
    d2 = jitter_seed_design(0, scale=2.0, jitter=0.0)
    assert np.allclose(np.asarray(d2["jaws"]["right"]["segments"]), 2 * got_right(d), atol=1e-9)


def got_right(d: dict[str, Any]) -> Any:
    return np.asarray(d["jaws"]["right"]["segments"], float)


@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=SEEDS, kind=st.sampled_from(["random", "jitter"]))
def test_admitted_designs_are_admitted_at_the_ci_step(seed: int, kind: str) -> None:
    d = _admitted(kind, seed)
    ref = reference_check(d, dtheta_deg=STEP, lambda_search=False)
    assert ref["admissible"], ref["failures"]


# ----------------------------------------------------------------------------- reference invariances


@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=SEEDS, k=st.sampled_from([0.5, 3.0]))
def test_reference_invariant_under_relabelling_and_scaling(seed: int, k: float) -> None:
    """Segment order is a labelling; scaling every length by k scales lambda_max by k."""
    d = admitted_seed_jitter(seed)
    base = reference_check(d, dtheta_deg=0.25, recheck_jmin=False)
    rev = reference_check(reversed_segments(d), dtheta_deg=0.25, recheck_jmin=False)
    big = reference_check(scaled_design(d, k), dtheta_deg=0.25, recheck_jmin=False)
    assert base["failures"] == rev["failures"] == big["failures"]
    assert rev["lambda_max"] == pytest.approx(base["lambda_max"], abs=1e-5)
    assert big["lambda_max"] == pytest.approx(k * base["lambda_max"], abs=1e-5 * k)


# ----------------------------------------------------------------------------- fast vs reference


def _fast_check() -> Any:
    mod = pytest.importorskip("core.mechanics.admissibility")
    return mod.check_admissible


def _fast_class() -> Any:
    mod = pytest.importorskip("core.mechanics.tolerance_class")
    return mod


def _assert_agree(fast: dict[str, Any], ref: dict[str, Any], step: float) -> None:
    assert fast["admissible"] == ref["admissible"]
    assert list(fast["failures"]) == ref["failures"]
    for sec in ("toppling", "trajectory"):
        if ref.get(sec) and fast.get(sec):
            a, b = fast[sec].get("fail_theta_deg"), ref[sec]["fail_theta_deg"]
            assert (a is None) == (b is None), (sec, a, b)
            if a is not None:
                # the reference reports the first failing sample: true onset in (b - step, b]
                assert b - step - 0.02 <= a <= b + 0.02, (sec, a, b)


@settings(max_examples=6, deadline=None, derandomize=True)
@given(seed=SEEDS, kind=st.sampled_from(["random", "jitter", "declared"]))
def test_fast_check_agrees_with_reference(seed: int, kind: str) -> None:
    check_admissible = _fast_check()
    d = _raw_design(kind, seed)
    ref = reference_check(d, dtheta_deg=STEP, lambda_search=False)
    # §11: with a margin within 1e-3 of its scale verdicts may legitimately differ
    assume(well_conditioned(ref, _rho(d)))
    fast = check_admissible(parse_design(d)).to_dict()
    _assert_agree(fast, ref, STEP)
    if ref["admissible"]:
        for key in ("N_A", "N_P", "wedge"):
            assert fast["toppling"]["margins"][key] == pytest.approx(
                ref["toppling"]["margins"][key], abs=5e-3
            )


def test_fast_check_agrees_with_reference_on_both_seeds(
    seed_doc: dict[str, Any],
) -> None:
    check_admissible = _fast_check()
    import json
    from pathlib import Path

    paper = json.loads(
        (Path(__file__).resolve().parents[2] / "samples/seed/design-paper-labels.json").read_text()
    )
    for d in (seed_doc, paper):
        ref = reference_check(d, dtheta_deg=STEP, lambda_search=False)
        fast = check_admissible(parse_design(d)).to_dict()
        _assert_agree(fast, ref, STEP)


def _mutated_seeds() -> list[tuple[str, dict[str, Any]]]:
    import copy
    import json
    from pathlib import Path

    base = json.loads(
        (Path(__file__).resolve().parents[2] / "samples/seed/design.json").read_text()
    )

    def m(fn: Any) -> dict[str, Any]:
        d = copy.deepcopy(base)
        fn(d)
        return d

    def setp(path: list[Any], value: Any) -> Any:
        def fn(d: dict[str, Any]) -> None:
            x = d
            for k in path[:-1]:
                x = x[k]
            x[path[-1]] = value

        return fn

    return [
        ("com_outside", m(setp(["part", "com"], [60.0, 5.0]))),
        ("theta_too_big", m(setp(["part", "theta_f_deg"], 60.0))),
        ("mu_min_gt_max", m(setp(["part", "mu_gripper"], [0.2, 0.1]))),
        ("segment_off_edge", m(setp(["jaws", "right", "segments", 0, 0], [46.403, 22.638]))),
        ("declared_not_endpoint", m(setp(["toppling_vertex"], [20.0, 86.0]))),
        ("declared_on_other_jaw", m(setp(["toppling_vertex"], [-6.641, 3.707]))),
        ("plate_behind", m(setp(["jaws", "right", "plate"], {"x_front": 40.0}))),
        ("min_length", m(setp(["min_contact_length"], 40.0))),
        ("eps_final", m(setp(["part", "vertex_clearance"], 0.5))),
        ("high_mu_g", m(setp(["part", "mu_gripper"], [0.0, 0.41]))),
        ("high_mu_s", m(setp(["part", "mu_surface"], [0.0, 1.3]))),
        (
            "wrong_side",
            m(setp(["jaws", "left", "segments"], [[[46.403, 21.638], [33.921, 78.931]]])),
        ),
    ]


@pytest.mark.parametrize(("name", "doc"), _mutated_seeds(), ids=[n for n, _ in _mutated_seeds()])
def test_fast_agrees_with_reference_on_mutated_seeds(name: str, doc: dict[str, Any]) -> None:
    """Hand-mutated seeds that trigger validation, contact, friction and length codes."""
    check_admissible = _fast_check()
    ref = reference_check(doc, dtheta_deg=0.25, lambda_search=False)
    assert ref["failures"], name  # every mutation breaks the seed
    fast = check_admissible(parse_design(doc)).to_dict()
    _assert_agree(fast, ref, 0.25)


def _jlam_doc(tc_design: Any, lam: float, tol_on_edge: float) -> dict[str, Any]:
    """J(lambda) built by the reference from the class's J_max (tips moved by lam, A/A' fixed,
    plates explicit, contacts declared)."""
    from core.mechanics.design import design_to_dict, resolve_plate

    doc = design_to_dict(tc_design)
    A = np.asarray(doc["toppling_vertex"], float)
    Ap = np.asarray(doc["pushing_vertex"], float)
    for side, c in (("right", A), ("left", Ap)):
        pl = resolve_plate(tc_design, side)
        doc["jaws"][side]["plate"] = {
            "x_front": pl.x_front,
            "thickness": pl.thickness,
            "z_lo": pl.z_lo,
            "z_hi": pl.z_hi,
            "depth": pl.depth,
        }
        segs = []
        for p, q in doc["jaws"][side]["segments"]:
            p, q = np.asarray(p, float), np.asarray(q, float)
            p_tip = bool(np.hypot(*(p - c)) > tol_on_edge)
            q_tip = bool(np.hypot(*(q - c)) > tol_on_edge)
            a, b = reference_jaw_at_lambda(p, q, p_tip, q_tip, lam)
            segs.append([a.tolist(), b.tolist()])
        doc["jaws"][side]["segments"] = segs
    return doc


@settings(max_examples=3, deadline=None, derandomize=True)
@given(seed=SEEDS, kind=st.sampled_from(["random", "jitter"]))
def test_lemma1_every_j_lambda_up_to_lambda_max_is_admissible(seed: int, kind: str) -> None:
    tcm = _fast_class()
    d = _admitted(kind, seed)
    ref = reference_check(d, dtheta_deg=0.25, recheck_jmin=False)
    tc = tcm.tolerance_class(parse_design(d))
    assert tc.lambda_max is not None
    # the fast lambda_max is the reference's (the bound does not depend on theta sampling)
    assert tc.lambda_max == pytest.approx(ref["lambda_max"], abs=1e-4)
    lam_max = float(tc.lambda_max)
    for lam in (0.0, lam_max / 3, 2 * lam_max / 3, lam_max - 1e-5):
        jd = tcm.jaw_at_lambda(tc, lam)
        r = reference_check(jd, dtheta_deg=0.25, lambda_search=False)
        assert r["admissible"], (lam, r["failures"])
    # within the class (A, A', plates fixed) the brute check of J(lambda) flips just above
    probe = reference_check(
        d, dtheta_deg=0.25, lambda_search=False, lambda_probe=(lam_max - 1e-5, lam_max + 1e-4)
    )["lambda_probe"]
    assert probe[0]["codes"] == []
    assert probe[1]["codes"] != []
    assert probe[1]["codes"][0] in tc.binding  # "LENGTH(R1)" or "FORM_CLOSURE"
    if tc.binding == "FORM_CLOSURE":
        # a standalone J(lambda) above lambda_max is a real jaw: it must fail too
        above = _jlam_doc(tc.design, lam_max + 1e-4, 0.05)
        assert not reference_check(above, dtheta_deg=0.25, lambda_search=False)["admissible"]


@settings(max_examples=2, deadline=None, derandomize=True)
@given(seed=SEEDS, k=st.sampled_from([0.5, 2.5]))
def test_fast_lambda_max_invariances(seed: int, k: float) -> None:
    tcm = _fast_class()
    d = admitted_seed_jitter(seed)
    base = tcm.tolerance_class(parse_design(d))
    rev = tcm.tolerance_class(parse_design(reversed_segments(d)))
    big = tcm.tolerance_class(parse_design(scaled_design(d, k)))
    assert base.lambda_max is not None
    assert rev.lambda_max == pytest.approx(base.lambda_max, abs=1e-5)
    assert big.lambda_max == pytest.approx(k * base.lambda_max, abs=1e-5 * k)
    assert base.binding.split("(")[0] == rev.binding.split("(")[0] == big.binding.split("(")[0]
    assert math.isfinite(base.lambda_max)


# seeds of _raw_design("random", seed) whose class is bound by form closure (found by a scan of
# 3000 seeds with the fast tolerance_class: 5 FC-bound, 62 LENGTH-bound, the rest inadmissible)
FC_BOUND_SEEDS = (1136, 2164)


@pytest.mark.parametrize("seed", FC_BOUND_SEEDS)
def test_form_closure_bound_class_agrees_with_reference(seed: int) -> None:
    tcm = _fast_class()
    d = _raw_design("random", seed)
    tc = tcm.tolerance_class(parse_design(d))
    assert tc.binding == "FORM_CLOSURE"
    lam_max = float(tc.lambda_max)
    ref = reference_check(
        d, dtheta_deg=0.25, recheck_jmin=False, lambda_probe=(lam_max - 1e-5, lam_max + 1e-4)
    )
    assert ref["lambda"]["binding"] == "FORM_CLOSURE"
    assert lam_max == pytest.approx(ref["lambda_max"], abs=1e-4)
    assert ref["lambda_probe"][0]["codes"] == []
    assert ref["lambda_probe"][1]["codes"] == ["FORM_CLOSURE"]
    below = tcm.jaw_at_lambda(tc, lam_max - 1e-5)
    assert reference_check(below, dtheta_deg=0.25, lambda_search=False)["admissible"]
    above = _jlam_doc(tc.design, lam_max + 1e-4, 0.05)
    r = reference_check(above, dtheta_deg=0.25, lambda_search=False)
    assert "FORM_CLOSURE" in r["failures"]
