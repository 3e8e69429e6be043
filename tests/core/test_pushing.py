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
