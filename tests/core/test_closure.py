"""Form closure and EPS_FINAL (MECHANICS.md §9) against the seed (§13) and hand-built cases."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from core.closure import (
    _lp_t_highs,
    eps_final,
    ferrari_canny,
    form_closure,
    lp_t,
    wrench_matrix,
)
from core.errors import GeometryError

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
