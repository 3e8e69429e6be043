"""Toppling-phase conditions (MECHANICS.md §2-§6) against the worked example §13."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linprog

from core.mechanics._conditions import regime_points
from core.mechanics.admissibility import check_admissible, toppling_graph_data
from core.mechanics.design import Design, parse_design
from core.mechanics.kinematics import contact_kinematics, edge_abscissa, normal_line_height
from core.mechanics.toppling import ToppleInputs, evaluate_conditions, jam_margin, toppling_check
from core.mechanics.validation import validate_design


def _iv(res: Any, code: str) -> list[list[float]]:
    return res.to_dict()["toppling"]["intervals"].get(code, [])


def test_seed_margins_match_mechanics_13(seed_design: Design) -> None:
    top = check_admissible(seed_design).toppling
    assert top is not None and top.ok and top.fail_theta_deg is None
    m = top.margins
    assert m["u_L"] == pytest.approx(62.76, abs=5e-3)
    assert m["N_A"] == pytest.approx(0.118, abs=1e-3)
    assert m["N_A'"] == pytest.approx(0.301, abs=1e-3)
    assert m["N_P"] == pytest.approx(0.830, abs=1e-3)
    assert m["wedge"] == pytest.approx(0.138, abs=1e-3)
    assert m["eps"] == pytest.approx(0.765, abs=1e-3)  # A passes 0.77 mm below v4 at theta = 0
    assert m["contact"] == pytest.approx(96.20 - 95.568, abs=1e-3)
    assert top.switches == []
    assert [(e["contact"], e["edge"]) for e in top.contact_edges] == [
        ("toppling", "e3"),
        ("pushing", "e5"),
    ]


def test_paper_labels_intervals_match_mechanics_13(seed_paper_design: Design) -> None:
    res = check_admissible(seed_paper_design)
    top = res.toppling
    assert top is not None and top.fail_theta_deg == 0.0 and top.fail_code == "TOPPLE_KIN"
    assert top.switches[0]["theta_deg"] == pytest.approx(4.326, abs=1e-3)
    assert (top.switches[0]["from_edge"], top.switches[0]["to_edge"]) == ("e5", "e4")

    def close(got: list[list[float]], want: list[tuple[float, float]]) -> None:
        assert len(got) == len(want)
        for (a, b), (c, d) in zip(got, want, strict=True):
            assert a == pytest.approx(c, abs=0.01) and b == pytest.approx(d, abs=0.01)

    close(_iv(res, "TOPPLE_KIN"), [(0, 4.326)])
    close(_iv(res, "SEPARATION"), [(0, 4.326), (16.75, 25)])
    close(_iv(res, "LIFTOFF"), [(16.75, 22.54)])
    close(_iv(res, "JAM"), [(16.75, 25)])


def test_kinematics_closed_forms_at_theta_0(seed_paper_design: Design) -> None:
    """u_L(0) = -18.64 with h_A = 45.32, h_A' = 63.96; width 79.63 mm at 0 deg (§13 (b))."""
    vd = validate_design(seed_paper_design)
    g = vd.geometry
    assert g is not None
    za, za2 = 78.931, 42.044
    ha = float(normal_line_height(g.d[2], np.array(g.psi[2]), za))
    ha2 = float(normal_line_height(g.d[4], np.array(g.psi[4]), za2))
    assert (ha, ha2) == pytest.approx((45.32, 63.96), abs=0.01)
    for deg, width in ((0, 79.63), (1, 79.98), (4, 81.28)):
        th = math.radians(deg)
        x = edge_abscissa(g.d[2], np.array(g.psi[2] + th), za) - edge_abscissa(
            g.d[4], np.array(g.psi[4] + th), za2
        )
        assert float(x) == pytest.approx(width, abs=0.01)


def test_h_is_the_derivative_of_t(seed_design: Design) -> None:
    vd = validate_design(seed_design)
    assert vd.geometry is not None
    kin = contact_kinematics(vd.geometry, np.array([5.905, 95.568]), np.array([-6.641, 3.707]))
    t = kin.translation("right")
    th = np.radians(np.array([3.0, 12.0, 21.0]))
    dt = (t(th + 1e-6) - t(th - 1e-6)) / 2e-6
    h = normal_line_height(vd.geometry.d[2], vd.geometry.psi[2] + th, 95.568)
    assert np.allclose(dt, h, rtol=1e-6)
    assert abs(float(t(np.array([vd.geometry.theta_f]))[0])) < 1e-3


def test_forces_equal_a_direct_solve(seed_design: Design) -> None:
    vd = validate_design(seed_design)
    g = vd.geometry
    assert g is not None
    mu = 0.3
    inp = ToppleInputs(
        g,
        95.568,
        3.707,
        seed_design.part.mu_gripper.__class__(mu, mu),
        seed_design.part.mu_surface,
        0.0,
    )
    th = np.radians(np.array([2.0, 13.0]))
    n = len(th)
    ev = evaluate_conditions(
        inp, th, np.full(n, 2), np.full(n, 4), np.ones(n), np.ones(n), np.ones(n), np.ones(n)
    )
    for j, t in enumerate(th):
        rows = []
        for e, z in ((2, 95.568), (4, 3.707)):
            phi = g.psi[e] + t
            u, nn = (
                np.array([math.cos(phi), math.sin(phi)]),
                np.array([-math.sin(phi), math.cos(phi)]),
            )
            x = float(edge_abscissa(g.d[e], np.array(phi), z))
            f = nn - mu * u
            rows.append((f, x * f[1] - z * f[0]))
        ms = 0.0875
        m = np.array(
            [
                [rows[0][0][0], rows[1][0][0], -ms],
                [rows[0][0][1], rows[1][0][1], 1.0],
                [rows[0][1], rows[1][1], 0.0],
            ]
        )
        xc = g.com[0] * math.cos(t) - g.com[1] * math.sin(t)
        n_a, n_a2, n_p = np.linalg.solve(m, [0.0, 1.0, xc])
        # one corner of the (degenerate) box: the min over corners is that value
        assert ev["N_A"][j] == pytest.approx(n_a, rel=1e-9)
        assert ev["N_A'"][j] == pytest.approx(n_a2, rel=1e-9)
        assert ev["N_P"][j] == pytest.approx(n_p, rel=1e-9)


def _lp(w: np.ndarray) -> float:
    wm = w.T
    c = np.r_[np.zeros(6), np.ones(3)]
    a = np.block([[wm, -np.eye(3)], [-wm, -np.eye(3)]])
    r = linprog(
        c,
        A_ub=a,
        b_ub=np.zeros(6),
        A_eq=np.r_[np.ones(6), np.zeros(3)][None],
        b_eq=[1.0],
        bounds=[(0, None)] * 9,
        method="highs",
    )
    return float(r.fun)


def test_closed_form_jam_margin_equals_the_lp() -> None:
    rng = np.random.default_rng(5)
    w = rng.normal(size=(60, 6, 3))
    w[:30] += rng.normal(size=(30, 1, 3)) * 2.0  # half of them far from the origin
    got = jam_margin(w)
    want = np.array([_lp(x) for x in w])
    assert np.max(np.abs(got - want)) < 1e-9
    assert np.sum(want < 1e-9) > 5 and np.sum(want > 0.1) > 5  # both regimes exercised


@pytest.mark.parametrize(
    ("theta", "h3", "f", "wedge"),
    [
        (0.0, 51.85, 58.67, (47.5, 57.9)),
        (5.0, 57.83, 64.16, (53.7, 63.5)),
        (10.0, 63.40, 69.19, (59.6, 68.6)),
        (15.0, 68.53, 73.74, (65.0, 73.3)),
        (20.0, 73.18, 77.76, (70.0, 77.4)),
        (24.9, 77.24, 81.17, (74.4, 80.9)),
    ],
)
def test_toppling_graph_table_of_mechanics_13(
    seed_design: Design, theta: float, h3: float, f: float, wedge: tuple[float, float]
) -> None:
    g = toppling_graph_data(seed_design, n_theta=2)  # exercises the API
    assert len(g["theta_deg"]) == 2
    from core.mechanics.admissibility import graph_bands

    vd = validate_design(seed_design)
    assert vd.geometry is not None
    a, a2 = np.array([5.905, 95.568]), np.array([-6.641, 3.707])
    kin = contact_kinematics(vd.geometry, a, a2)
    p = seed_design.part
    inp = ToppleInputs(vd.geometry, 95.568, 3.707, p.mu_gripper, p.mu_surface, 0.0)
    out = graph_bands(kin, inp, np.radians([theta]))
    assert out["H"][0] == pytest.approx(h3, abs=0.01)
    assert out["F"][0] == pytest.approx(f, abs=0.02)  # the table's F comes from 0.01 mm scans
    ((lo, hi),) = out["wedge_bands"][0]
    assert (lo, hi) == pytest.approx(wedge, abs=0.06)


def test_paper_labels_graph_columns(seed_paper_design: Design) -> None:
    g = toppling_graph_data(seed_paper_design, n_theta=6)  # theta = 0, 5, ..., 25
    assert g["H"][0] == pytest.approx(91.65, abs=0.01)
    assert g["F"][0] == pytest.approx(98.62, abs=0.02)
    assert g["H"][2] == pytest.approx(63.57, abs=0.01)
    assert g["F"][2] == pytest.approx(72.31, abs=0.02)
    assert g["max_V"][0] == pytest.approx(96.2)


def _with_mu(doc: dict[str, Any], mg: Any, ms: Any = 0.0875) -> Any:
    d = copy.deepcopy(doc)
    d["part"]["mu_gripper"], d["part"]["mu_surface"] = mg, ms
    return check_admissible(parse_design(d))


def test_friction_range_threshold_of_mechanics_13(seed_doc: dict[str, Any]) -> None:
    assert _with_mu(seed_doc, [0.0, 0.400], [0.0, 1.1]).toppling.ok  # type: ignore[union-attr]
    res = _with_mu(seed_doc, [0.0, 0.41])
    assert _iv(res, "LIFTOFF") == [pytest.approx([23.37, 25.0], abs=0.03)]
    assert "SEPARATION" not in res.failures  # mu_s = 0.0875 fixed: no pole of Delta on [0, 25]
    # just above the threshold mu_g,max = 0.4003 LIFTOFF appears at theta_f
    res = _with_mu(seed_doc, [0.0, 0.4004])
    assert res.failures == ("LIFTOFF",) and _iv(res, "LIFTOFF")[0][1] == pytest.approx(25.0)
    assert _with_mu(seed_doc, [0.0, 0.4002]).admissible


def test_separation_pole_with_frictionless_table_corner(seed_doc: dict[str, Any]) -> None:
    """With mu_s,min = 0 in the box, Delta of the (0.41, 0.41, 0) corner crosses zero at 24.31 deg:
    the intended-motion forces blow up and change sign (SEPARATION; docs/mechanics.md §F)."""
    res = _with_mu(seed_doc, [0.0, 0.41], [0.0, 1.1])
    assert _iv(res, "SEPARATION") == [pytest.approx([24.313, 25.0], abs=0.01)]
    crit = res.to_dict()["toppling"]["critical_friction"]["SEPARATION"]
    assert (crit["mu_A"], crit["mu_A'"], crit["mu_s"]) == (0.41, 0.41, 0.0)
    assert crit["N"] < 0


def test_eps_moving_forbids_switches(seed_paper_design: Design, seed_doc: dict[str, Any]) -> None:
    import core.mechanics.design as cd

    d = cd.design_to_dict(seed_paper_design)
    d["part"]["vertex_clearance"] = 0.5
    res = check_admissible(parse_design(d))
    ivs = _iv(res, "EPS_MOVING")
    assert any(a <= 4.326 <= b for a, b in ivs)  # the switch over v5 at 4.326 deg


def test_regime_grid_and_roots_are_robust_to_grid_size(seed_paper_design: Design) -> None:
    from core.tolerances import DEFAULT_TOL

    vd = validate_design(seed_paper_design)
    assert vd.geometry is not None
    kin = contact_kinematics(vd.geometry, np.array([33.921, 78.931]), np.array([-39.767, 42.044]))
    p = seed_paper_design.part
    inp = ToppleInputs(vd.geometry, 78.931, 42.044, p.mu_gripper, p.mu_surface, 0.0)
    a = toppling_check(kin, inp, DEFAULT_TOL.replace(grid_per_regime=64))
    b = toppling_check(kin, inp, DEFAULT_TOL.replace(grid_per_regime=200))
    for code, ivs in a.intervals.items():
        assert len(ivs) == len(b.intervals[code])
        for x, y in zip(ivs, b.intervals[code], strict=True):
            assert x == pytest.approx(y, abs=1e-6)


def test_strict_self_checks_pass_on_both_seeds(
    seed_design: Design, seed_paper_design: Design, strict_tol: Any
) -> None:
    """tol.strict re-derives forces by direct solves and m_jam by the LP (no GeometryError)."""
    for d in (seed_design, seed_paper_design):
        assert check_admissible(d, strict_tol).failures == check_admissible(d).failures


def _checked_inputs(d: Design) -> tuple[Any, ToppleInputs]:
    """check_admissible(d) and the ToppleInputs of its used contacts (A, A')."""
    res = check_admissible(d)
    a, a2 = res.contacts_used
    assert a is not None and a2 is not None and res.validation.geometry is not None
    p = d.part
    inp = ToppleInputs(
        res.validation.geometry,
        float(a[1]),
        float(a2[1]),
        p.mu_gripper,
        p.mu_surface,
        p.vertex_clearance,
    )
    return res, inp


def test_single_regime_evaluation_equals_the_per_point_evaluation(
    seed_design: Design, seed_paper_design: Design
) -> None:
    """The fast path that evaluates a live regime with its edges and signs as constants gives
    bitwise the values of the general per-point evaluation (every condition and margin row),
    on every regime of both seed variants (the paper labels have a switch at 4.33 deg)."""
    from core.mechanics._conditions import ALL_PARTS, evaluate_regime, regime_points
    from core.tolerances import DEFAULT_TOL

    checked = 0
    for d in (seed_design, seed_paper_design):
        res, inp = _checked_inputs(d)
        assert res.kinematics is not None
        for reg in res.kinematics.regimes:
            if reg.lost:
                continue
            th = np.linspace(reg.lo, reg.hi, 33)
            fast = evaluate_regime(inp, reg, th, DEFAULT_TOL, ALL_PARTS)
            slow = evaluate_conditions(inp, *regime_points(reg, th), tol=DEFAULT_TOL)
            for key, val in fast.items():
                np.testing.assert_array_equal(val, slow[key], err_msg=key)
            checked += 1
    assert checked >= 3


def test_stacked_rows_are_the_named_condition_functions_and_margins(
    seed_design: Design, seed_paper_design: Design
) -> None:
    """toppling_check reads the fail tests and the margins from the stacked (NROWS, p) array of
    the evaluation; its rows must be exactly the named condition functions g_<CODE> (in
    TOPPLING_CODES order) and the margin functions, on the regime-wise and the per-point path."""
    from core.mechanics._conditions import ALL_PARTS, NROWS, evaluate_grids
    from core.mechanics.toppling import _MARGIN_KEYS, _MARGIN_ROWS, TOPPLING_CODES
    from core.tolerances import DEFAULT_TOL

    for d in (seed_design, seed_paper_design):
        res, inp = _checked_inputs(d)
        assert res.kinematics is not None
        live = [r for r in res.kinematics.regimes if not r.lost]
        grids = [np.linspace(r.lo, r.hi, 9) for r in live]
        cases = [([r], [g]) for r, g in zip(live, grids, strict=True)] + [(live, grids)]
        for regs, grs in cases:  # one regime each, then all regimes per point (paper labels)
            buf = np.full((NROWS, sum(len(g) for g in grs)), np.nan)
            ev = evaluate_grids(inp, regs, grs, DEFAULT_TOL, ALL_PARTS, buf)
            for j, code in enumerate(TOPPLING_CODES):
                np.testing.assert_array_equal(buf[j], ev["g_" + code], err_msg=code)
            for name, key in _MARGIN_KEYS.items():
                np.testing.assert_array_equal(buf[_MARGIN_ROWS[name]], ev[key], err_msg=name)
            assert not np.isnan(buf).any()  # every row is written on the full evaluation


_POLE_DESIGN = Path(__file__).parent / "data" / "issue10_pole_random50.json"


def test_a_force_sign_interval_between_a_pole_and_a_root_inside_one_grid_cell_fails() -> None:
    """Issue 10: the J_max synthesis (before its MARGIN_SIGN guard, 0e5b9db) returned this design
    for random_convex_part(1, 50); check_admissible admitted it with contacts undeclared while
    its own margins said N_A = -29.9 W. Delta and Delta_A both change sign inside the grid cell
    around 4.0 deg, so Delta_A Delta is positive at both cell ends; the brute-force reference
    (0.05 deg samples) finds SEPARATION at 4.0 deg. The force signs are now evaluated on every
    piece between consecutive roots of the numerators and the denominator (MECHANICS §5.6)."""
    from tests.reference.brute import reference_check

    d = parse_design(_POLE_DESIGN.read_text())
    res = check_admissible(d)
    assert not res.admissible
    assert res.toppling is not None and res.toppling.fail_code == "SEPARATION"
    ref = reference_check(d, lambda_search=False, recheck_jmin=False)
    assert not ref["admissible"] and "SEPARATION" in ref["failures"]
    assert ref["toppling"]["fail_code"] == "SEPARATION"
    # the reference samples every 0.05 deg: its first failing sample is within one step
    assert res.toppling.fail_theta_deg == pytest.approx(ref["fail_theta_deg"], abs=0.05)
    (sep,) = _iv(res, "SEPARATION")
    assert sep[0] < 4.0 < sep[1] and sep[1] - sep[0] < 0.05
    # independent of the check: the forces solved at the middle of each reported interval
    _, inp = _checked_inputs(d)
    assert res.kinematics is not None
    for code, key in (("SEPARATION", ("N_A", "N_A'")), ("LIFTOFF", ("N_P",))):
        for a, b in _iv(res, code):
            t = math.radians(0.5 * (a + b))
            reg = next(r for r in res.kinematics.regimes if r.lo <= t <= r.hi and not r.lost)
            ev = evaluate_conditions(inp, *regime_points(reg, np.array([t])))
            assert min(float(ev[k][0]) for k in key) < 0.0, (code, a, b)
