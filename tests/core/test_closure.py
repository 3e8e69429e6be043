"""Form closure and EPS_FINAL (MECHANICS.md §9) against the seed (§13) and hand-built cases."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.errors import GeometryError
from core.mechanics._wrench_hull import lp_t_highs as _lp_t_highs
from core.mechanics.closure import (
    eps_final,
    ferrari_canny,
    form_closure,
    lp_t,
    wrench_matrix,
)

SEED = Path(__file__).resolve().parents[2] / "samples" / "seed" / "design.json"


def _seed_contacts() -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Endpoints, inward normals n_i(theta_f) of their nearest edge, rho, edge of each point."""
    doc = json.loads(SEED.read_text())
    v = np.asarray(doc["part"]["vertices"], dtype=float)
    th = math.radians(doc["part"]["theta_f_deg"])
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    vf = v @ rot.T
    n = len(v)
    pts, nrm, edges = [], [], []
    for seg in doc["jaws"]["right"]["segments"] + doc["jaws"]["left"]["segments"]:
        s = np.asarray(seg, dtype=float)
        best = None
        for i in range(n):
            a, b = vf[i], vf[(i + 1) % n]
            u = (b - a) / np.linalg.norm(b - a)
            nn = np.array([-u[1], u[0]])
            dist = float(np.max(np.abs((s - a) @ nn)))
            if best is None or dist < best[0]:
                best = (dist, i, nn)
        assert best is not None and best[0] < 1e-3
        for p in s:
            pts.append(p)
            nrm.append(best[2])
            edges.append(best[1])
    rho = float(np.linalg.norm(v, axis=1).max())
    return np.array(pts), np.array(nrm), rho, np.array(edges)


def test_seed_form_closure_matches_mechanics_13() -> None:
    pts, nrm, rho, _ = _seed_contacts()
    assert rho == pytest.approx(103.25, abs=0.01)
    res = form_closure(pts, nrm, rho)
    assert res.ok
    assert res.rank == 3
    assert res.lp_t == pytest.approx(0.0958, abs=5e-4)
    assert res.margin == pytest.approx(0.1876, abs=5e-4)
    assert res.to_dict() == {"ok": True, "rank": 3, "lp_t": res.lp_t, "margin": res.margin}


def test_seed_verdict_independent_of_moment_reference_point() -> None:
    """§9: any reference point gives the same verdict (moments change by a constant wrench map)."""
    pts, nrm, rho, _ = _seed_contacts()
    for shift in ([10.0, -5.0], [-40.0, 30.0]):
        res = form_closure(pts + np.asarray(shift), nrm, rho)
        assert res.ok


def test_two_parallel_edges_only_is_not_form_closure() -> None:
    """A box squeezed on its two vertical sides only can slide up/down: rank 2, no FC."""
    pts = np.array([[1.0, -0.5], [1.0, 0.5], [-1.0, -0.5], [-1.0, 0.5]])
    nrm = np.array([[-1.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    res = form_closure(pts, nrm, rho=1.2)
    assert not res.ok
    assert res.rank == 2
    assert res.margin <= 0.0
    assert res.margin == pytest.approx(0.0, abs=1e-12)  # 0 lies in the flat hull


def test_square_held_on_four_sides_is_form_closure_and_loses_it_when_one_side_goes() -> None:
    pts = np.array(
        [[1, -0.5], [1, 0.5], [-0.5, 1], [0.5, 1], [-1, 0.5], [-1, -0.5], [0.5, -1], [-0.5, -1]],
        dtype=float,
    )
    nrm = np.repeat(np.array([[-1.0, 0], [0, -1], [1, 0], [0, 1]]), 2, axis=0)
    res = form_closure(pts, nrm, rho=1.5)
    assert res.ok and res.rank == 3 and res.lp_t > 0.05 and res.margin > 0.05
    drop = form_closure(pts[2:], nrm[2:], rho=1.5)  # no contact on the x = +1 side
    assert not drop.ok
    assert drop.lp_t == 0.0 and drop.margin == 0.0  # 0 on the hull boundary: no strict w > 0


def test_ferrari_canny_exact_on_known_hulls() -> None:
    cube = np.array(list(np.ndindex(2, 2, 2)), dtype=float) * 2.0 - 1.0  # [-1, 1]^3
    assert ferrari_canny(cube.T) == pytest.approx(1.0)
    shifted = cube + 3.0  # [2, 4]^3: nearest point (2, 2, 2)
    assert ferrari_canny(shifted.T) == pytest.approx(-2.0 * math.sqrt(3.0))
    face = cube + np.array([2.0, 0.0, 0.0])  # [1, 3] x [-1, 1]^2: nearest face x = 1
    assert ferrari_canny(face.T) == pytest.approx(-1.0)
    square = np.array([[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]], dtype=float)  # flat
    assert ferrari_canny(square.T) == pytest.approx(-1.0)
    segment = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0]])
    assert ferrari_canny(segment.T) == pytest.approx(-math.sqrt(2.0))


def test_lp_and_hull_agree_and_basis_enumeration_equals_highs() -> None:
    """t* > 0 <=> epsilon > 0 for full-rank wrench sets; the exact basis LP equals HiGHS."""
    rng = np.random.default_rng(7)
    n_fc = 0
    for _ in range(150):
        k = int(rng.integers(4, 19))  # up to 18 columns: enumeration (<= 16) and HiGHS
        m = rng.normal(size=(3, k)) + rng.normal(size=(3, 1)) * rng.uniform(0.0, 1.5)
        t_fast, t_ref = lp_t(m), _lp_t_highs(m)
        assert t_fast == pytest.approx(t_ref, abs=1e-9)
        eps = ferrari_canny(m)
        assert (t_fast > 1e-9) == (eps > 1e-9)
        n_fc += t_fast > 1e-9
    assert 10 < n_fc < 140  # both outcomes exercised


def test_wrench_matrix_columns() -> None:
    m = wrench_matrix(np.array([[2.0, 1.0]]), np.array([[0.0, 1.0]]), rho=4.0)
    np.testing.assert_allclose(m[:, 0], [0.0, 1.0, 0.5])  # (2,1) x (0,1) = 2


def test_bad_shapes_are_rejected() -> None:
    with pytest.raises(GeometryError):
        form_closure(np.zeros((3, 3)), np.zeros((3, 3)), 1.0)
    with pytest.raises(GeometryError):
        form_closure(np.zeros((3, 2)), np.zeros((2, 2)), 1.0)
    with pytest.raises(GeometryError):
        form_closure(np.zeros((3, 2)), np.zeros((3, 2)), 0.0)


def test_eps_final_on_seed_tips_at_vertices() -> None:
    """Tips on final-pose vertices: distance 0, so eps = 0 passes and any eps > 0 fails (§13)."""
    pts, _, _, edges = _seed_contacts()
    doc = json.loads(SEED.read_text())
    v = np.asarray(doc["part"]["vertices"], dtype=float)
    th = math.radians(25.0)
    vf = v @ np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    starts, ends = vf[edges], vf[(edges + 1) % len(v)]
    ok = eps_final(pts, starts, ends, eps=0.0)
    assert ok.ok
    assert ok.margin == pytest.approx(0.0, abs=1e-3)
    bad = eps_final(pts, starts, ends, eps=0.5)
    assert not bad.ok
    assert bad.margin == pytest.approx(-0.5, abs=1e-3)
    # a8 is the one endpoint away from its edge ends: 4.11 mm from v1' = P along e5
    assert float(np.max(ok.distances)) > 4.0


def test_strict_mode_cross_checks_the_lp_on_the_seed() -> None:
    from core.tolerances import DEFAULT_TOL

    pts, nrm, rho, _ = _seed_contacts()
    res = form_closure(pts, nrm, rho, DEFAULT_TOL.replace(strict=True))
    assert res.ok and res.lp_t == pytest.approx(0.0958, abs=5e-4)


def test_verdict_and_margins_invariant_under_rotation_about_p() -> None:
    """Rotating every contact and normal about P is an orthogonal map of wrench space."""
    pts, nrm, rho, _ = _seed_contacts()
    ref = form_closure(pts, nrm, rho)
    rng = np.random.default_rng(5)
    for ang in rng.uniform(-math.pi, math.pi, 5):
        c, s = math.cos(ang), math.sin(ang)
        rot = np.array([[c, -s], [s, c]])
        res = form_closure(pts @ rot.T, nrm @ rot.T, rho)
        assert res.ok == ref.ok and res.rank == ref.rank
        assert res.lp_t == pytest.approx(ref.lp_t, abs=1e-9)
        assert res.margin == pytest.approx(ref.margin, abs=1e-9)


# ----------------------------------------------------------------- fast path vs references


def _reference_lp_t(m: np.ndarray) -> float:
    """max(t*, 0) by scipy linprog (HiGHS), built here independently of core.mechanics.closure."""
    from scipy.optimize import linprog

    k = m.shape[1]
    c = np.zeros(k + 1)
    c[-1] = -1.0  # maximise t
    a_eq = np.vstack([np.hstack([m, np.zeros((3, 1))]), np.append(np.ones(k), 0.0)])
    a_ub = np.hstack([-np.eye(k), np.ones((k, 1))])  # t - w_j <= 0
    bounds = [(0.0, None)] * (k + 1)  # t >= 0: the reported value is max(t*, 0)
    tight = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
    res = None
    for options in (tight, None):  # HiGHS' default 1e-7 tolerances move t* by ~1e-7 relative
        res = linprog(
            c,
            A_ub=a_ub,
            b_ub=np.zeros(k),
            A_eq=a_eq,
            b_eq=[0, 0, 0, 1],
            bounds=bounds,
            options=options,
        )
        if res.status in (0, 2):  # solved / infeasible (0 outside the hull)
            break
    assert res is not None
    if res.status != 0:  # infeasible, or HiGHS "model status unknown, primal infeasible"
        assert res.status == 2 or "primal_status is Infeasible" in res.message, res.message
        return 0.0
    return max(-float(res.fun), 0.0)


def _reference_epsilon(m: np.ndarray) -> float:
    """Ferrari-Canny epsilon from scipy ConvexHull facets; outside: brute-force distance."""
    from scipy.spatial import ConvexHull

    pts = m.T
    hull = ConvexHull(pts)
    offsets = hull.equations[:, 3]
    if (offsets < 0.0).all():
        return float(np.min(-offsets))
    best = math.inf
    for tri in pts[hull.simplices]:  # exact distance to each facet triangle, via a tiny QP
        a, b, c = tri
        e = np.column_stack([b - a, c - a])
        best = min(best, *(float(np.linalg.norm(x)) for x in tri))
        for p0, p1 in ((a, b), (b, c), (c, a)):
            d = p1 - p0
            s = float(np.clip(-(p0 @ d) / (d @ d), 0.0, 1.0))
            best = min(best, float(np.linalg.norm(p0 + s * d)))
        uv = np.linalg.lstsq(e, -a, rcond=None)[0]
        if uv.min() >= 0.0 and uv.sum() <= 1.0:
            best = min(best, float(np.linalg.norm(a + e @ uv)))
    return -best


def _random_contacts(seed: int, kind: str) -> tuple[np.ndarray, np.ndarray, float]:
    """Jaw-like contact sets: segment endpoints sharing their edge normal (MECHANICS §9)."""
    rng = np.random.default_rng(seed)
    nseg = int(rng.integers(2, 9))
    if kind == "polygon":  # segments on the edges of a random convex polygon, normals inward
        ang = np.sort(rng.uniform(0.0, 2.0 * math.pi, int(rng.integers(3, 10))))
        v = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(20.0, 100.0)
        pts, nrm = [], []
        for _ in range(nseg):
            e = int(rng.integers(len(v)))
            a, b = v[e], v[(e + 1) % len(v)]
            u = (b - a) / np.linalg.norm(b - a)
            s = np.sort(rng.uniform(0.0, 1.0, 2))
            if rng.random() < 0.3:  # tiny segment: two nearly coincident wrench columns
                s[1] = s[0] + 10.0 ** rng.uniform(-9.0, -4.0)
            pts += [a + s[0] * (b - a), a + s[1] * (b - a)]
            nrm += [np.array([-u[1], u[0]])] * 2
        return np.array(pts), np.array(nrm), float(np.linalg.norm(v, axis=1).max())
    th = rng.uniform(0.0, 2.0 * math.pi, nseg).repeat(2)
    if kind == "axis":  # normals on the axes: many exactly coplanar wrench columns
        th = np.round(th / (math.pi / 2.0)) * (math.pi / 2.0)
    pts = rng.normal(size=(2 * nseg, 2)) * rng.uniform(1.0, 50.0)
    return pts, np.c_[np.cos(th), np.sin(th)], float(rng.uniform(5.0, 60.0))


@settings(max_examples=30, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), kind=st.sampled_from(["polygon", "free", "axis"]))
def test_fast_form_closure_equals_linprog_and_convex_hull(seed: int, kind: str) -> None:
    """The batched triple-plane path gives the LP and hull values of the references (1e-9)."""
    pts, nrm, rho = _random_contacts(seed, kind)
    res = form_closure(pts, nrm, rho)
    m = wrench_matrix(pts, nrm, rho)
    assert res.lp_t == pytest.approx(_reference_lp_t(m), rel=1e-9, abs=1e-12)
    assert lp_t(m) == pytest.approx(res.lp_t, rel=1e-9, abs=1e-12)
    if np.linalg.svd(m.T - m.T.mean(axis=0), compute_uv=False)[-1] > 1e-6:  # full-dim hull
        ref = _reference_epsilon(m)
        assert res.margin == pytest.approx(ref, rel=1e-9, abs=1e-12)
        assert ferrari_canny(m) == pytest.approx(ref, rel=1e-9, abs=1e-12)
    assert res.ok == (res.rank == 3 and res.lp_t > 1e-9 and res.margin > 1e-9)
