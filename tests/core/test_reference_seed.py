"""The brute-force reference (tests/reference) reproduces MECHANICS.md §13 on both seeds.

The reference is the oracle of the property tests and of benchmarks/accuracy_mechanics.py, so
it must itself agree with the worked numbers. Sampled at 0.05 deg here (the acceptance runs in
benchmarks/ use 0.01 deg); interval ends are therefore checked to within one sampling step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from core.mechanics.design import Design
from tests.reference import reference_check

STEP = 0.05  # deg


def _close(a: list[float], b: tuple[float, float], atol: float) -> bool:
    return bool(np.allclose(a, b, atol=atol))


@pytest.fixture(scope="module")
def seed_ref(seed_design: Design) -> dict[str, Any]:
    return reference_check(seed_design, dtheta_deg=STEP)


@pytest.fixture(scope="module")
def paper_ref(seed_paper_design: Design) -> dict[str, Any]:
    return reference_check(seed_paper_design, dtheta_deg=STEP)


def test_seed_identifies_a4_a8_with_the_13_gaps(seed_ref: dict[str, Any]) -> None:
    c = seed_ref["contacts"]
    assert _close(c["identified"]["toppling"], (5.905, 95.568), 1e-3)  # a4
    assert _close(c["identified"]["pushing"], (-6.641, 3.707), 1e-3)  # a8
    gaps_r = [g["gap"] for g in c["gaps"]["toppling"]]
    assert np.allclose(gaps_r, [9.677, 15.358, 32.026], atol=1e-3)
    gaps_l = [g["gap"] for g in c["gaps"]["pushing"]]
    assert gaps_l[0] is None  # a5 above z_top = 96.2
    assert np.allclose(gaps_l[1:], [9.412, 28.674, 3.964], atol=1e-3)
    assert c["lead_mm"]["toppling"] == pytest.approx(6.58, abs=0.01)
    assert c["lead_mm"]["pushing"] == pytest.approx(2.22, abs=0.01)


def test_seed_is_admissible_with_the_13_margins(seed_ref: dict[str, Any]) -> None:
    r = seed_ref
    assert r["admissible"] is True and r["failures"] == []
    m = r["toppling"]["margins"]
    assert m["u_L"] == pytest.approx(62.76, abs=0.01)
    assert r["toppling"]["at_zero"]["u_L"] == pytest.approx(64.06, abs=0.01)
    assert m["N_A"] == pytest.approx(0.118, abs=1e-3)
    assert m["N_Ap"] == pytest.approx(0.301, abs=1e-3)
    assert m["N_P"] == pytest.approx(0.830, abs=1e-3)
    assert m["wedge"] == pytest.approx(0.138, abs=1e-3)
    assert m["eps"] == pytest.approx(0.765, abs=1e-3)
    assert r["toppling"]["switches"] == []
    assert r["pushing"]["margin_mm"] == pytest.approx(23.51, abs=0.01)
    assert r["initiation"]["rate_mm_per_rad"] == pytest.approx(62.01, abs=0.01)
    assert r["trajectory"]["ok"] is True
    fc = r["form_closure"]
    assert fc["ok"] and fc["rank"] == 3
    assert fc["lp_t"] == pytest.approx(0.0958, abs=1e-4)
    assert fc["margin"] == pytest.approx(0.1876, abs=1e-4)
    assert r["plates"]["right"]["x_front"] == pytest.approx(51.403)
    assert r["plates"]["left"]["z_lo"] == pytest.approx(1.8535)


def test_seed_lambda_max_binds_on_the_length_of_r1(seed_ref: dict[str, Any]) -> None:
    r = seed_ref
    # §13: 29.318 = 58.637 / 2. Computed from the snapped endpoints (tests/reference/README.md).
    assert r["lambda_max"] == pytest.approx(29.318, abs=1e-3)
    lam = r["lambda"]
    assert lam["binding"] == "LENGTH(R1)"
    assert lam["length_bounds"]["R2"] == pytest.approx(32.583, abs=1e-3)
    assert lam["length_bounds"]["L1"] == pytest.approx(34.696, abs=1e-3)
    # the bisection on the brute admissibility lands on the length bound
    assert r["lambda_max"] == pytest.approx(lam["length_bounds"]["R1"], abs=2e-6)
    assert lam["j_min_recheck"] == {"admissible": True, "failures": [], "same_contacts": True}


def _within(iv: list[list[float]], expect: list[tuple[float, float]], step: float) -> bool:
    if len(iv) != len(expect):
        return False
    # sampled interval [first failing sample, last failing sample] lies within one step of
    # the §13 interval (which is given to 0.01 deg)
    return all(
        abs(a - ea) <= step + 0.006 and abs(b - eb) <= step + 0.006
        for (a, b), (ea, eb) in zip(iv, expect, strict=True)
    )


def test_paper_labels_fail_with_the_13_codes_and_intervals(paper_ref: dict[str, Any]) -> None:
    r = paper_ref
    assert r["admissible"] is False
    assert r["failures"] == [
        "CONTACT_MISMATCH",
        "INIT_AMBIGUOUS",
        "JAM",
        "LIFTOFF",
        "SEPARATION",
        "TOPPLE_KIN",
        "TRAJ_COLLISION",
    ]
    assert _close(r["contacts"]["used"]["toppling"], (33.921, 78.931), 1e-3)  # a2
    assert _close(r["contacts"]["identified"]["toppling"], (5.905, 95.568), 1e-3)  # a4
    assert _close(r["contacts"]["identified"]["pushing"], (-6.641, 3.707), 1e-3)  # a8
    top = r["toppling"]
    sw = [s for s in top["switches"] if s["contact"] == "pushing"]
    assert len(sw) == 1 and (sw[0]["from_edge"], sw[0]["to_edge"]) == (5, 4)
    assert sw[0]["theta_deg"] == pytest.approx(4.326, abs=1e-3)
    iv = top["intervals"]
    assert _within(iv["TOPPLE_KIN"], [(0.0, 4.33)], STEP)
    assert _within(iv["SEPARATION"], [(0.0, 4.33), (16.75, 25.0)], STEP)
    assert _within(iv["LIFTOFF"], [(16.75, 22.54)], STEP)
    assert _within(iv["JAM"], [(16.75, 25.0)], STEP)
    assert top["fail_theta_deg"] == 0.0 and top["fail_code"] == "TOPPLE_KIN"
    z = top["at_zero"]
    assert z["u_L"] == pytest.approx(-18.64, abs=0.01)
    assert z["hA"] == pytest.approx(45.32, abs=0.01)
    assert z["hAp"] == pytest.approx(63.96, abs=0.01)
    assert r["initiation"]["rate_mm_per_rad"] == pytest.approx(-20.68, abs=0.01)


def test_paper_labels_collide_on_both_jaws_from_zero(paper_ref: dict[str, Any]) -> None:
    tr = paper_ref["trajectory"]
    assert tr["fail_theta_deg"] == 0.0
    assert sorted(tr["jaws"]) == ["left", "right"]
    assert tr["max_depth_mm"] == pytest.approx(9.87, abs=0.01)
    assert paper_ref["pushing"]["ok"] and paper_ref["pushing"]["margin_mm"] == pytest.approx(
        21.67, abs=0.01
    )


def test_paper_labels_fc_length_diagnostic_explains_lambda_22(paper_ref: dict[str, Any]) -> None:
    r = paper_ref
    assert r["lambda_max"] is None
    fc = r["form_closure"]
    assert fc["ok"] and fc["lp_t"] == pytest.approx(0.0958, abs=1e-4)
    lam = r["lambda"]
    assert lam["fc_length_diagnostic"] == pytest.approx(23.702, abs=1e-3)
    assert lam["fc_length_binding"] == "LENGTH(L2)"
    assert not math.isnan(lam["fc_length_diagnostic"])
