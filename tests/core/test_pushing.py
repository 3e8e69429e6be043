"""Pushing phase (MECHANICS.md §7) and initiation (§5.5)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import Design, parse_design


def test_seed_pushing_and_initiation(seed_design: Design, seed_paper_design: Design) -> None:
    res = check_admissible(seed_design)
    assert res.pushing is not None and res.pushing.ok
    assert res.pushing.margin_mm == pytest.approx(23.51, abs=5e-3)
    assert res.initiation is not None and res.initiation.rate == pytest.approx(62.01, abs=5e-3)
    paper = check_admissible(seed_paper_design)
    assert paper.pushing is not None and paper.pushing.ok
    assert paper.pushing.margin_mm == pytest.approx(21.67, abs=5e-3)
    assert paper.initiation is not None and not paper.initiation.ok
    assert paper.initiation.rate == pytest.approx(-20.68, abs=5e-3)
    assert "INIT_AMBIGUOUS" in paper.failures


@pytest.mark.parametrize(("mu_g", "limit"), [(0.0, 1.366), (0.0875, 1.174), (0.2, 0.970)])
def test_push_tip_limits_table_friction(
    seed_doc: dict[str, Any], mu_g: float, limit: float
) -> None:
    """§13: PUSH_TIP limits mu_s,max to 1.366 (mu_g = 0), 1.174 (0.0875), 0.970 (0.2)."""

    def codes(ms_max: float) -> tuple[str, ...]:
        d = copy.deepcopy(seed_doc)
        d["part"]["mu_gripper"] = [0.0, mu_g]
        d["part"]["mu_surface"] = [0.0, ms_max]
        res = check_admissible(parse_design(d))
        assert res.pushing is not None
        return res.pushing.codes

    assert codes(limit - 0.002) == ()
    assert codes(limit + 0.002) == ("PUSH_TIP",)


def test_pushing_margin_is_the_worst_combination(seed_design: Design) -> None:
    res = check_admissible(seed_design)
    assert res.pushing is not None
    combos = res.pushing.combos
    assert len(combos) == 2  # mu_s is a single value: 2 cone edges
    x2 = 51.2
    assert res.pushing.margin_mm == pytest.approx(
        min(min(c["x_N_mm"], x2 - c["x_N_mm"]) for c in combos)
    )
    for c in combos:
        assert c["den"] > 0 and c["N"] > 0


def test_push_jam_and_push_lift_by_hand(seed_design: Design) -> None:
    """A' on e5 (normal at 35.8 deg): a steep friction cone tilts the push force past 90 deg."""
    from core.mechanics.design import FrictionRange
    from core.mechanics.pushing import pushing_check
    from core.mechanics.validation import validate_design

    geom = validate_design(seed_design).geometry
    assert geom is not None
    jam = pushing_check(geom, 4, 3.707, FrictionRange(0.0, 10.0), FrictionRange(0.0875, 0.0875))
    assert "PUSH_JAM" in jam.codes  # cos(phi) + mu_s sin(phi) <= 0 at phi = 35.8 + 84.3 deg
    lift = pushing_check(geom, 4, 3.707, FrictionRange(0.0, 10.0), FrictionRange(1.0, 1.0))
    assert "PUSH_LIFT" in lift.codes  # den > 0 but cos(phi) < 0: N < 0
    ok = pushing_check(geom, 4, 3.707, FrictionRange(0.0875, 0.0875), FrictionRange(0.0875, 0.0875))
    assert ok.ok and ok.margin_mm == pytest.approx(23.51, abs=5e-3)


# --- issue 10 item 4: the tip test where friction corners jam or lift -------------------------


def test_push_tip_is_found_when_corners_jam_or_lift(seed_doc: dict[str, Any]) -> None:
    from tests.reference import reference_check

    doc = copy.deepcopy(seed_doc)
    doc["part"]["mu_gripper"] = [0, 5]
    doc["part"]["mu_surface"] = [0, 5]
    design = parse_design(doc)
    ref = reference_check(design, dtheta_deg=1.0, lambda_search=False, recheck_jmin=False)
    assert "PUSH_TIP" in ref["pushing"]["fail_codes"]
    res = check_admissible(design)
    assert res.pushing is not None
    # every corner jams or lifts, yet equilibria between them tip the part (before: not tested)
    assert set(res.pushing.codes) == {"PUSH_JAM", "PUSH_LIFT", "PUSH_TIP"}
    assert set(res.pushing.codes) == set(ref["pushing"]["fail_codes"])


@pytest.mark.parametrize(
    ("phi_n", "half", "mus"),
    [
        (0.9, 0.75, [0.0, 5.0]),
        (0.9, 1.37, [0.3, 2.0]),
        (-0.2, 0.5, [0.0875, 1.5]),
        (2.0, 1.2, [1.0, 3.0]),
    ],
)
def test_tip_extremes_bound_every_sampled_equilibrium(
    phi_n: float, half: float, mus: list[float]
) -> None:
    """x_N over a dense grid of feasible (phi, mu_s) lies within the vertex extremes, and the
    extremes are approached (the vertex set is the exact hull of x_N's range)."""
    import math

    import numpy as np

    from core.mechanics.pushing import _tip_extremes

    x_c, x_p, z = 21.9, -6.6, 3.7
    ext = _tip_extremes(phi_n - half, phi_n + half, mus, x_c, x_p, z)
    phi, mu = np.meshgrid(np.linspace(phi_n - half, phi_n + half, 801), np.linspace(*mus, 201))
    den = np.cos(phi) + mu * np.sin(phi)
    ok = (den > 0) & (np.cos(phi) / np.where(den == 0, 1, den) > 0)
    x = (x_c + mu * (z + (x_c - x_p) * np.tan(phi)))[ok]
    assert bool(ok.any()) == bool(ext)
    if not ext:
        return
    lo, hi = min(ext), max(ext)
    assert x.min() >= lo - 1e-9 and x.max() <= hi + 1e-9
    for bound, got in ((lo, x.min()), (hi, x.max())):
        if math.isfinite(bound):
            assert abs(got - bound) <= 0.05 * max(1.0, abs(bound))
        else:
            assert abs(got) > 100.0
