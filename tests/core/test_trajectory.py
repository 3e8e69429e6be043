"""Trajectory clearance (MECHANICS.md §8) against the seed (§13) and a dense shapely sweep.

The translation t_X(theta) comes from core.mechanics.kinematics (the production wiring); a hand-written
contact-point kinematics of MECHANICS §3 (t_X = x_A - X_i(theta, z_A),
X_i = (d_i + z cos phi_i) / sin phi_i on the contact edge i(theta)) cross-checks it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import shapely

from core.mechanics.design import Design, module_polygons, parse_design, resolve_plate
from core.mechanics.geometry import part_geometry
from core.mechanics.kinematics import contact_kinematics
from core.mechanics.quasi_vertex import quasi_vertex_jaw, quasi_vertex_test
from core.mechanics.trajectory import combine_trajectories, erode_convex, trajectory_clearance
from core.tolerances import DEFAULT_TOL

SAMPLES = Path(__file__).resolve().parents[2] / "samples" / "seed"
A_ID, AP_ID = (5.905, 95.568), (-6.641, 3.707)  # identified a4, a8
A_PAPER, AP_PAPER = (33.921, 78.931), (-39.767, 42.044)  # paper's a2, a6


def _design(name: str) -> Design:
    return parse_design((SAMPLES / name).read_text())


def contact_translation(
    vertices: np.ndarray, contact: tuple[float, float], side: str
) -> tuple[Callable[[np.ndarray], np.ndarray], list[float]]:
    """t_X(theta) (theta in rad) and the contact-edge switch angles (deg) in (0, 90)."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    x_c, z_c = contact
    e = np.roll(v, -1, axis=0) - v
    psi = np.arctan2(e[:, 1], e[:, 0])
    d = v[:, 0] * np.sin(psi) - v[:, 1] * np.cos(psi)
    r = np.linalg.norm(v, axis=1)
    alpha = np.arctan2(v[:, 1], v[:, 0])

    def t(theta: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        h = r[None, :] * np.sin(theta[:, None] + alpha[None, :])
        h_next = np.roll(h, -1, axis=1)
        phi = psi[None, :] + theta[:, None]
        if side == "right":
            on = (np.sin(phi) > 0) & (h <= z_c) & (z_c <= h_next)
        else:
            on = (np.sin(phi) < 0) & (h_next <= z_c) & (z_c <= h)
        i = np.argmax(on, axis=1)
        ph = psi[i] + theta
        return x_c - (d[i] + z_c * np.cos(ph)) / np.sin(ph)

    switches = []
    for j in range(n):
        if 0 < z_c <= r[j]:
            a = math.asin(z_c / r[j])
            for th in (a - alpha[j], math.pi - a - alpha[j]):
                deg = math.degrees((th + math.pi) % (2 * math.pi) - math.pi)
                if 0.0 < deg < 90.0:
                    switches.append(deg)
    return t, sorted(switches)


def kinematics_translation(design: Design, a, a2, side: str):
    """t_X and its switch angles (deg) from core.mechanics.kinematics."""
    geom = part_geometry(
        design.part.vertices, design.part.com, math.radians(design.part.theta_f_deg)
    )
    kin = contact_kinematics(geom, np.asarray(a, float), np.asarray(a2, float))
    return kin.translation(side), [math.degrees(x) for x in kin.switch_angles_for(side)]


def _run(design: Design, side: str, contact: tuple[float, float], pieces=None, tol=DEFAULT_TOL):
    js = design.right if side == "right" else design.left
    if pieces is None:
        pieces = module_polygons(js.segments, resolve_plate(design, side), side)
    pair = (A_ID, AP_ID) if contact in (A_ID, AP_ID) else (A_PAPER, AP_PAPER)
    t, bps = kinematics_translation(design, *pair, side)
    res = trajectory_clearance(
        design.part.vertices,
        pieces,
        t,
        design.part.theta_f_deg,
        side=side,
        breakpoints_deg=bps,
        tol=tol,
    )
    return res, pieces, t


def dense_collisions(vertices, pieces, t, theta_f_deg, step_deg, tol_pen=DEFAULT_TOL.tol_pen):
    """Brute force of §8.1: eroded part vs the jaw union at every sampled theta (deg)."""
    body = shapely.Polygon(vertices).buffer(-tol_pen, join_style="mitre")
    ring = np.asarray(body.exterior.coords)
    jaw = shapely.union_all([shapely.Polygon(p) for p in pieces])
    thetas = np.arange(0.0, theta_f_deg + 1e-12, step_deg)
    th = np.radians(thetas)
    ts = t(th)
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    xs = c * ring[None, :, 0] - s * ring[None, :, 1] + ts[:, None]
    zs = s * ring[None, :, 0] + c * ring[None, :, 1]
    polys = shapely.polygons(np.stack([xs, zs], axis=-1))
    hits = shapely.intersects(polys, jaw)
    if hits.any():
        hits[hits] = shapely.area(shapely.intersection(polys[hits], jaw)) > 1e-12
    return thetas, hits


def test_kinematics_translation_matches_the_contact_point_formula() -> None:
    d = _design("design-paper-labels.json")
    theta = np.radians(np.linspace(0.0, 25.0, 101))
    for side, c in (("right", A_PAPER), ("left", AP_PAPER)):
        t_core, bps_core = kinematics_translation(d, A_PAPER, AP_PAPER, side)
        t_here, _ = contact_translation(d.part.vertices, c, side)
        np.testing.assert_allclose(t_core(theta), t_here(theta), atol=1e-9)
    assert bps_core == [pytest.approx(4.326, abs=1e-3)]  # A' switches e5 -> e4 (§13)


def test_seed_identified_contacts_clear_on_both_jaws() -> None:
    d = _design("design.json")
    right, _, _ = _run(d, "right", A_ID)
    left, _, _ = _run(d, "left", AP_ID)
    assert right.ok and left.ok
    assert right.fail_theta_deg is None and right.intervals_deg == () and right.max_depth_mm == 0
    both = combine_trajectories(right, left).to_dict()
    assert both["ok"] is True and both["jaws"] == [] and both["fail_theta_deg"] is None


def test_paper_labels_collide_from_theta_zero_on_both_jaws() -> None:
    d = _design("design-paper-labels.json")
    right, _, t_r = _run(d, "right", A_PAPER)
    left, _, _ = _run(d, "left", AP_PAPER)
    assert not right.ok and not left.ok
    assert right.fail_theta_deg == 0.0 and left.fail_theta_deg == 0.0
    # both collide over (almost) the whole motion; the depth proxy reaches 9.87 mm (§13)
    assert right.intervals_deg[0][0] == 0.0 and right.intervals_deg[-1][1] > 24.9
    assert max(right.max_depth_mm, left.max_depth_mm) == pytest.approx(9.87, abs=0.05)
    # a4 protrudes 16.67 mm horizontally into the part when a2 touches (theta = 0)
    part0 = shapely.Polygon(d.part.vertices + np.array([t_r(np.array([0.0]))[0], 0.0]))
    z4 = 95.568
    chord = shapely.LineString([(-500, z4), (500, z4)]).intersection(part0)
    assert chord.bounds[2] - 5.905 == pytest.approx(16.67, abs=0.01)
    out = combine_trajectories(right, left).to_dict()
    assert out["jaws"] == ["right", "left"] and out["fail_theta_deg"] == 0.0


def test_plate_too_close_collides_near_the_final_pose_and_matches_dense_sweep() -> None:
    d = _design("design.json")
    pieces = module_polygons(d.right.segments, resolve_plate(d, "right"), "right")
    plate = np.array([[46.0, 10.0], [56.0, 10.0], [56.0, 100.0], [46.0, 100.0]])  # v2' at x 46.403
    res, pieces, t = _run(d, "right", A_ID, pieces=[*pieces[:-1], plate])
    assert not res.ok
    assert res.intervals_deg[-1][1] == pytest.approx(25.0)
    assert 0.0 < res.fail_theta_deg < 25.0
    thetas, hits = dense_collisions(d.part.vertices, pieces, t, 25.0, 0.02)
    first = thetas[np.argmax(hits)]
    assert res.fail_theta_deg == pytest.approx(first, abs=0.03)
    assert 0.3 < res.max_depth_mm < 1.0  # v2' is 0.403 mm deep at theta_f


def test_protruding_module_collides() -> None:
    """Extending module [a3, a4] beyond the contact a4 up to v4' along e3 is a collision."""
    d = _design("design.json")
    plate = resolve_plate(d, "right")
    segs = np.array(d.right.segments, dtype=float).copy()
    segs[1, 1] = [-0.5, 99.4]  # on e3's final line, 7 mm beyond a4 toward v4'
    pieces = module_polygons(segs, plate, "right")
    res, _, t = _run(d, "right", A_ID, pieces=pieces)
    assert not res.ok
    thetas, hits = dense_collisions(d.part.vertices, pieces, t, 25.0, 0.05)
    assert hits.any()
    assert res.fail_theta_deg == pytest.approx(thetas[np.argmax(hits)], abs=0.06)


@pytest.mark.parametrize("direct_max", [None, 0])
def test_event_method_equals_dense_sweep_on_random_obstacles(
    direct_max: int | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    """§8.2 == §8.1: random rectangles near the part path; verdict and first collision agree,
    with every piece probed at every cell (small scenes) and with per-piece cells (forced)."""
    if direct_max is not None:
        monkeypatch.setattr("core.mechanics.trajectory._DIRECT_MAX", direct_max)
    d = _design("design.json")
    base = module_polygons(d.right.segments, resolve_plate(d, "right"), "right")
    t, _ = contact_translation(d.part.vertices, A_ID, "right")
    rng = np.random.default_rng(11)
    seen = {True: 0, False: 0}
    for _ in range(12):
        x0, z0 = rng.uniform(20.0, 60.0), rng.uniform(0.5, 110.0)
        w, h = rng.uniform(0.5, 6.0), rng.uniform(0.5, 6.0)
        box = np.array([[x0, z0], [x0 + w, z0], [x0 + w, z0 + h], [x0, z0 + h]])
        pieces = [*base, box]
        res = trajectory_clearance(
            d.part.vertices, pieces, t, 25.0, side="right", stop_at_first=False
        )
        thetas, hits = dense_collisions(d.part.vertices, pieces, t, 25.0, 0.05)
        seen[res.ok] += 1
        if not hits.any():
            assert res.ok or all(b - a < 0.05 for a, b in res.intervals_deg)
            continue
        assert not res.ok
        assert res.fail_theta_deg == pytest.approx(thetas[np.argmax(hits)], abs=0.06)
        total = sum(b - a for a, b in res.intervals_deg)
        assert total == pytest.approx(hits.sum() * 0.05, abs=0.25)
    assert seen[True] and seen[False]


def test_quasi_vertex_test_misses_the_paper_label_collision() -> None:
    """§8.3: only v4 crosses e3's final line (at theta_f, x = 47.21 mm), outside [a3, a4]."""
    d = _design("design-paper-labels.json")
    v = d.part.vertices
    t, bps = contact_translation(v, A_PAPER, "right")
    th = math.radians(25.0)
    vf = v @ np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    u = (vf[3] - vf[2]) / np.linalg.norm(vf[3] - vf[2])
    lo = float((np.array(A_PAPER) - vf[2]) @ u)
    hi = float((np.array(A_ID) - vf[2]) @ u)
    assert hi == pytest.approx(32.58, abs=0.01)
    qv = quasi_vertex_test(v, 25.0, 2, [(lo, hi)], t, breakpoints_deg=bps)
    assert qv.ok  # the necessary test passes ...
    v4 = [c for c in qv.crossings if c.vertex == 3]
    assert len(v4) == 1 and v4[0].theta_deg == pytest.approx(25.0)
    assert v4[0].x_mm == pytest.approx(47.21, abs=0.01)
    full, _, _ = _run(d, "right", A_PAPER)
    assert not full.ok  # ... yet the part overlaps the module: not sufficient


def test_quasi_vertex_test_flags_a_vertex_crossing_inside_a_module() -> None:
    d = _design("design-paper-labels.json")
    t, bps = contact_translation(d.part.vertices, A_PAPER, "right")
    qv = quasi_vertex_test(d.part.vertices, 25.0, 2, [(40.0, 50.0)], t, breakpoints_deg=bps)
    assert not qv.ok and any(c.inside and c.vertex == 3 for c in qv.crossings)


def test_erode_convex_offsets_every_edge() -> None:
    sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    np.testing.assert_allclose(
        erode_convex(sq, 0.5), [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]]
    )
    seed = _design("design.json").part.vertices
    er = shapely.Polygon(erode_convex(seed, 1e-3))
    ref = shapely.Polygon(seed).buffer(-1e-3, join_style="mitre")
    assert er.symmetric_difference(ref).area < 1e-9


def test_short_dips_between_grid_points_are_found() -> None:
    """A jaw corner placed just inside the envelope of a moving part edge enters and leaves the
    part within one coarse grid cell (no sign change on the grid): the extremum search finds it."""
    d = _design("design.json")
    v = d.part.vertices
    n = len(v)
    t, _ = contact_translation(v, A_ID, "right")
    body = erode_convex(v, DEFAULT_TOL.tol_pen)
    coarse = DEFAULT_TOL.replace(grid_per_regime=8)

    def line(i: int, th: float):
        c, s = math.cos(th), math.sin(th)
        rot = np.array([[c, -s], [s, c]])
        shift = np.array([t(np.array([th]))[0], 0.0])
        a, b = rot @ body[i] + shift, rot @ body[(i + 1) % n] + shift
        u = (b - a) / np.linalg.norm(b - a)
        nn = np.array([-u[1], u[0]])
        return nn, float(nn @ a), a, b

    rng = np.random.default_rng(2)
    short = 0
    for _ in range(80):
        i, th0 = int(rng.integers(0, n)), math.radians(rng.uniform(2, 23))
        n0, c0, a0, b0 = line(i, th0)
        n1, c1, _, _ = line(i, th0 + 1e-6)
        nm, cm, _, _ = line(i, th0 - 1e-6)
        env = np.linalg.solve(np.array([n0, (n1 - nm) / 2e-6]), np.array([c0, (c1 - cm) / 2e-6]))
        s = float((env - a0) @ (b0 - a0) / np.linalg.norm(b0 - a0) ** 2)
        delta = rng.choice([-1, 1]) * rng.uniform(0.002, 0.05)
        if not 0.05 < s < 0.95:
            continue
        w = env + delta * n0
        u = (b0 - a0) / np.linalg.norm(b0 - a0)
        tri = np.array([w, w - 3 * n0 + 2 * u, w - 3 * n0 - 2 * u])
        res = trajectory_clearance(v, [tri], t, 25.0, side="right", tol=coarse)
        thetas, hits = dense_collisions(v, [tri], t, 25.0, 0.01)
        assert res.ok == (not hits.any())
        if hits.any():
            assert res.fail_theta_deg == pytest.approx(thetas[np.argmax(hits)], abs=0.011)
            short += sum(b - a for a, b in res.intervals_deg) < 3.0
    assert short >= 2


def test_the_blocking_feature_is_named() -> None:
    d = _design("design-paper-labels.json")
    for side, module in (("right", "R2"), ("left", "L2")):
        js = d.right if side == "right" else d.left
        pieces = module_polygons(js.segments, resolve_plate(d, side), side)
        t, bps = kinematics_translation(d, A_PAPER, AP_PAPER, side)
        res = trajectory_clearance(
            d.part.vertices,
            pieces,
            t,
            25.0,
            side=side,
            breakpoints_deg=bps,
            piece_labels=[f"{side[0].upper()}1", f"{side[0].upper()}2", "plate"],
        )
        assert module in res.blocking  # a4 (a8) protrudes when a2 (a6) touches
        assert res.to_dict()["blocking"] == list(res.blocking)
    seed = _design("design.json")
    pieces = module_polygons(seed.right.segments, resolve_plate(seed, "right"), "right")
    plate = np.array([[46.0, 10.0], [56.0, 10.0], [56.0, 100.0], [46.0, 100.0]])
    t, _ = kinematics_translation(seed, A_ID, AP_ID, "right")
    res = trajectory_clearance(
        seed.part.vertices,
        [*pieces[:-1], plate],
        t,
        25.0,
        side="right",
        piece_labels=["R1", "R2", "plate"],
    )
    assert res.blocking == ("plate",) and res.features == ("plate",)


def test_quasi_vertex_jaw_groups_segments_by_edge() -> None:
    d = _design("design-paper-labels.json")
    t, bps = contact_translation(d.part.vertices, A_PAPER, "right")
    segs = [(1, d.right.segments[0]), (2, d.right.segments[1])]  # [a1, a2] on e2, [a3, a4] on e3
    res = quasi_vertex_jaw(d.part.vertices, 25.0, segs, t, breakpoints_deg=bps)
    assert [r.edge for r in res] == [1, 2]
    e3 = res[1].to_dict()
    assert e3["edge"] == "e3" and e3["ok"] is True
    assert any(
        c["vertex"] == "v4" and c["x_mm"] == pytest.approx(47.21, abs=0.01) for c in e3["crossings"]
    )


def test_undefined_translation_is_a_clear_error() -> None:
    from core.errors import GeometryError

    d = _design("design.json")
    pieces = module_polygons(d.right.segments, resolve_plate(d, "right"), "right")

    def lost(theta: np.ndarray) -> np.ndarray:
        return np.where(theta > 0.2, np.nan, 0.0)

    with pytest.raises(GeometryError, match="undefined"):
        trajectory_clearance(d.part.vertices, pieces, lost, 25.0, side="right")


def _random_part(rng: np.random.Generator) -> np.ndarray:
    """Random convex CCW polygon with v1 = (0, 0) and e1 on the +x axis."""
    from scipy.spatial import ConvexHull

    k = int(rng.integers(5, 9))
    ang = np.sort(rng.uniform(0.0, 2 * math.pi, k))
    rad = rng.uniform(30.0, 60.0, k)
    pts = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])
    hull = pts[ConvexHull(pts).vertices]  # CCW
    e = hull[1] - hull[0]
    a = -math.atan2(e[1], e[0])
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return (hull - hull[0]) @ rot.T


def test_event_method_equals_dense_sweep_on_random_parts() -> None:
    """Random convex parts, contact heights (regime breakpoints included) and obstacles: §8.2 == §8.1."""
    rng = np.random.default_rng(23)
    outcomes = {True: 0, False: 0}
    switched = 0
    for _ in range(12):
        v = _random_part(rng)
        alpha = np.arctan2(v[2:, 1], v[2:, 0])
        theta_land = math.degrees(math.pi - float(np.max(alpha)))
        theta_f = float(rng.uniform(5.0, max(6.0, 0.8 * min(theta_land, 60.0))))
        th = math.radians(theta_f)
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        vf = v @ rot.T
        z_a = float(rng.uniform(0.2, 0.6)) * float(vf[:, 1].max())
        # A on the right-hand boundary of the final pose at height z_a
        chord = shapely.LineString([(-1e3, z_a), (1e3, z_a)]).intersection(shapely.Polygon(vf))
        x_a = chord.bounds[2]
        t, bps = contact_translation(v, (x_a, z_a), "right")
        switched += bool(bps and any(b < theta_f for b in bps))
        for _ in range(3):
            x0, z0 = x_a + rng.uniform(-15.0, 25.0), rng.uniform(0.5, 1.2 * float(vf[:, 1].max()))
            w, h = rng.uniform(1.0, 12.0), rng.uniform(1.0, 12.0)
            box = np.array([[x0, z0], [x0 + w, z0], [x0 + w, z0 + h], [x0, z0 + h]])
            res = trajectory_clearance(v, [box], t, theta_f, side="right", breakpoints_deg=bps)
            thetas, hits = dense_collisions(v, [box], t, theta_f, 0.02)
            outcomes[res.ok] += 1
            if hits.any():
                assert not res.ok
                assert res.fail_theta_deg == pytest.approx(thetas[np.argmax(hits)], abs=0.021)
            else:
                assert res.ok or all(b - a < 0.02 for a, b in res.intervals_deg)
    assert outcomes[True] and outcomes[False] and switched


def test_bounding_box_pruning_changes_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """Vertex/edge pairs that cannot meet are skipped; evaluating every pair gives the same."""
    import core.mechanics._sweep as sweep

    d = _design("design-paper-labels.json")
    cases = []
    for side in ("right", "left"):
        js = d.right if side == "right" else d.left
        pieces = module_polygons(js.segments, resolve_plate(d, side), side)
        t, bps = kinematics_translation(d, A_PAPER, AP_PAPER, side)
        cases.append((pieces, t, bps, side))
    seed = _design("design.json")
    t_id, _ = contact_translation(seed.part.vertices, A_ID, "right")
    rng = np.random.default_rng(4)
    for _ in range(6):
        x0, z0 = rng.uniform(20.0, 60.0), rng.uniform(0.5, 110.0)
        box = np.array([[x0, z0], [x0 + 4, z0], [x0 + 4, z0 + 3], [x0, z0 + 3]])
        cases.append(([box], t_id, [], "right"))
    part = {id(c): (d if i < 2 else seed).part.vertices for i, c in enumerate(cases)}
    pruned = [
        trajectory_clearance(part[id(c)], c[0], c[1], 25.0, side=c[3], breakpoints_deg=c[2])
        for c in cases
    ]
    monkeypatch.setattr(sweep, "_PRUNE_MIN", 10**9)  # every pair
    every = [
        trajectory_clearance(part[id(c)], c[0], c[1], 25.0, side=c[3], breakpoints_deg=c[2])
        for c in cases
    ]
    for a, b in zip(pruned, every, strict=True):
        assert a.ok == b.ok and len(a.intervals_deg) == len(b.intervals_deg)
        np.testing.assert_allclose(
            np.array(a.intervals_deg).reshape(-1), np.array(b.intervals_deg).reshape(-1), atol=1e-9
        )
    assert any(not r.ok for r in pruned) and any(r.ok for r in pruned)


def test_depth_proxy_ignores_touching_pieces() -> None:
    """The §8.1 depth proxy of a pose where the part overlaps one jaw piece and only touches
    another (GEOS returns a GeometryCollection with a point) equals the depth into the first."""
    from core.mechanics.trajectory import _depth

    box = shapely.Polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
    touched = shapely.Polygon([(-5, 5), (-1, 5), (-1, 9), (-5, 9)])
    part = np.array([[0.0, 0.0], [9.0, 0.0], [9.0, 5.0], [0.0, 5.0]])  # at t = -1: x in [-1, 8]
    union = shapely.union_all([box, touched])
    moved = part + np.array([-1.0, 0.0])
    assert shapely.Polygon(moved).intersection(union).geom_type == "GeometryCollection"
    alone = _depth(part, box, 0.0, -1.0)
    assert alone == pytest.approx(2.0)  # corner (8, 5) is 2 mm from the piece's side x = 10
    assert _depth(part, union, 0.0, -1.0) == pytest.approx(alone)


def test_event_and_foot_coefficients_match_the_direct_formulas() -> None:
    """The closed-form rows of ``pair_coefficients`` (event function and foot) equal the direct
    evaluation (signed distance to the edge line, projection along the edge) at random poses."""
    from core.mechanics._sweep import (
        event_values,
        foot_values,
        make_scene,
        pair_coefficients,
        part_pose,
    )

    rng = np.random.default_rng(11)
    seed = _design("design.json")
    part = np.asarray(seed.part.vertices, dtype=np.float64)
    pieces = module_polygons(seed.right.segments, resolve_plate(seed, "right"), "right")
    sc = make_scene(part, [pieces], 1e-3)
    n, n_e, n_w = len(sc.body), len(sc.ja), len(sc.jw)
    k1, e1 = np.divmod(np.arange(n * n_e), n_e)
    w2, j2 = np.divmod(np.arange(n_w * n), n)
    kind = np.concatenate([np.ones(len(k1), dtype=np.intp), np.full(len(w2), 2, dtype=np.intp)])
    i, j = np.concatenate([k1, w2]), np.concatenate([e1, j2])
    theta = rng.uniform(0.0, 0.5, len(kind))
    t = rng.uniform(-30.0, 30.0, len(kind))
    cf = pair_coefficients(sc, kind, i, j)
    q = part_pose(sc.body, theta, t)  # (P, n, 2): every pair's part pose
    c, s = np.cos(theta), np.sin(theta)
    direct = np.empty(len(kind))
    m1 = kind == 1
    a, d = sc.ja[j[m1]], sc.jd[j[m1]]
    rel = q[m1, i[m1]] - a
    direct[m1] = d[:, 0] * rel[:, 1] - d[:, 1] * rel[:, 0]  # d x (q - a)
    m2 = ~m1
    qj = q[m2, j[m2]]
    nb = sc.body_n[j[m2]]
    rn = np.column_stack([c[m2] * nb[:, 0] - s[m2] * nb[:, 1], s[m2] * nb[:, 0] + c[m2] * nb[:, 1]])
    direct[m2] = np.einsum("ij,ij->i", sc.jw[i[m2]] - qj, rn)  # (w - q_j) . R n_j
    np.testing.assert_allclose(event_values(cf, theta, t), direct, atol=1e-9)
    foot, ln = foot_values(cf, theta, t)
    # the foot directly: projection of the moving point on the crossed edge, from its start
    foot_ref, ln_ref = np.empty(len(kind)), np.empty(len(kind))
    for p_idx in range(len(kind)):
        if kind[p_idx] == 1:  # part vertex i in the jaw frame along jaw edge j
            q_i = q[p_idx, i[p_idx]]
            foot_ref[p_idx] = float(np.dot(q_i - sc.ja[j[p_idx]], sc.jd[j[p_idx]]))
            ln_ref[p_idx] = sc.jl[j[p_idx]]
        else:  # jaw vertex i in the body frame along eroded part edge j
            ct, st = c[p_idx], s[p_idx]
            w = sc.jw[i[p_idx]] - np.array([t[p_idx], 0.0])
            w_body = np.array([ct * w[0] + st * w[1], -st * w[0] + ct * w[1]])
            foot_ref[p_idx] = float(np.dot(w_body - sc.body[j[p_idx]], sc.body_u[j[p_idx]]))
            ln_ref[p_idx] = sc.body_len[j[p_idx]]
    np.testing.assert_allclose(foot, foot_ref, atol=1e-9)
    np.testing.assert_allclose(ln, ln_ref, rtol=1e-15)
    # shuffled pairs give the same columns
    perm = rng.permutation(len(kind))
    np.testing.assert_allclose(pair_coefficients(sc, kind[perm], i[perm], j[perm]), cf[:, perm])


def test_closed_form_translation_gives_the_same_clearance() -> None:
    """The sweep with EdgeTranslation (closed-form t from the event functions' cos/sin) finds the
    same collisions as with the same translation as a plain callable (per-jaw callbacks)."""
    from core.mechanics.kinematics import EdgeTranslation
    from core.mechanics.trajectory import JawMotion, trajectory_clearances

    verdicts = []
    for name, pair in (
        ("design-paper-labels.json", (A_PAPER, AP_PAPER)),
        ("design.json", (A_ID, AP_ID)),
    ):
        d = _design(name)
        geom = part_geometry(d.part.vertices, d.part.com, math.radians(d.part.theta_f_deg))
        kin = contact_kinematics(geom, *pair)
        closed, plain = [], []
        for side, pt in (("right", pair[0]), ("left", pair[1])):
            los, eds = [], []
            for r in kin.regimes:
                e = r.i if side == "right" else r.k
                if not eds or eds[-1] != e:
                    los.append(r.lo)
                    eds.append(e)
            e_arr = np.array(eds, dtype=np.intp)
            tr = EdgeTranslation(
                float(pt[0]), float(pt[1]), np.array(los), e_arr, geom.d[e_arr], geom.psi[e_arr]
            )
            th = np.linspace(0.0, geom.theta_f, 301)
            np.testing.assert_allclose(tr(th), kin.translation(side)(th), rtol=1e-12, atol=1e-9)
            js = d.right if side == "right" else d.left
            pieces = module_polygons(js.segments, resolve_plate(d, side), side)
            bps = [math.degrees(x) for x in kin.switch_angles_for(side)]
            closed.append(JawMotion(side, pieces, tr, bps))
            plain.append(JawMotion(side, pieces, lambda th, tr=tr: tr(th), bps))
        a = trajectory_clearances(d.part.vertices, closed, d.part.theta_f_deg)
        b = trajectory_clearances(d.part.vertices, plain, d.part.theta_f_deg)
        for x, y in zip(a, b, strict=True):
            assert x.ok == y.ok and x.blocking == y.blocking and x.features == y.features
            np.testing.assert_allclose(
                np.array(x.intervals_deg).reshape(-1),
                np.array(y.intervals_deg).reshape(-1),
                atol=1e-7,
            )
        verdicts.append((a[0].ok, a[1].ok))
    assert verdicts == [(False, False), (True, True)]  # paper labels collide on both jaws (§13)


def test_two_jaws_in_one_sweep_equal_two_single_sweeps() -> None:
    """trajectory_clearances over both jaws (one vectorised sweep) gives each jaw exactly the
    result of its own trajectory_clearance, collisions included (paper labels, §13)."""
    from core.mechanics.trajectory import JawMotion, trajectory_clearances

    for name, pair in (
        ("design-paper-labels.json", (A_PAPER, AP_PAPER)),
        ("design.json", (A_ID, AP_ID)),
    ):
        d = _design(name)
        jaws = []
        for side in ("right", "left"):
            js = d.right if side == "right" else d.left
            pieces = module_polygons(js.segments, resolve_plate(d, side), side)
            t, bps = kinematics_translation(d, *pair, side)
            labels = [f"{side[0].upper()}{k + 1}" for k in range(len(pieces) - 1)] + ["plate"]
            jaws.append(JawMotion(side, pieces, t, bps, labels))
        both = trajectory_clearances(d.part.vertices, jaws, d.part.theta_f_deg)
        for jaw, res in zip(jaws, both, strict=True):
            one = trajectory_clearance(
                d.part.vertices,
                jaw.pieces,
                jaw.translation,
                d.part.theta_f_deg,
                side=jaw.side,
                breakpoints_deg=jaw.breakpoints_deg,
                piece_labels=jaw.piece_labels,
            )
            assert res.side == one.side and res.ok == one.ok
            assert res.blocking == one.blocking and res.features == one.features
            assert res.events == one.events
            np.testing.assert_allclose(
                np.array(res.intervals_deg).reshape(-1),
                np.array(one.intervals_deg).reshape(-1),
                atol=1e-9,
            )
            assert res.max_depth_mm == pytest.approx(one.max_depth_mm, abs=1e-9)
        if name == "design-paper-labels.json":
            assert "R2" in both[0].blocking and "L2" in both[1].blocking  # §13's blocking modules


def test_quasi_vertex_crossings_at_one_instant_are_listed_by_vertex() -> None:
    """Both ends of a module edge reach its final line at theta_f: the two crossings are one
    instant and come in vertex order whatever the rounding of their roots (stable reports)."""
    from core.mechanics.admissibility import check_admissible
    from tests.support.generators import jitter_seed_design

    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(6):
        doc = jitter_seed_design(rng, scale=float(rng.uniform(0.5, 2.0)), jitter=2.0)
        tree = check_admissible(parse_design(doc)).to_dict()
        for per_edge in (tree.get("trajectory") or {}).get("quasi_vertex", {}).values():
            for res in per_edge if isinstance(per_edge, list) else []:
                cr = res["crossings"]
                for a, b in itertools.pairwise(cr):
                    assert a["theta_deg"] <= b["theta_deg"] + 1e-5
                    if abs(a["theta_deg"] - b["theta_deg"]) <= 1e-5:
                        seen += 1
                        assert int(a["vertex"][1:]) < int(b["vertex"][1:])
    assert seen  # the case occurs on these designs


def test_erosion_that_collapses_the_part_is_an_error() -> None:
    """Eroding by more than the inradius flips the offset edges: a GeometryError, not a polygon."""
    from core.errors import GeometryError

    tri = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 1.0]])  # inradius ~0.45 mm
    assert shapely.Polygon(erode_convex(tri, 0.4)).area > 0.0
    with pytest.raises(GeometryError, match="collapses"):
        erode_convex(tri, 0.5)


@pytest.mark.regression_pin  # "two intervals", "> 1000 events": the fast code's own figures
def test_stopping_at_the_first_collision_keeps_the_verdict_onset_and_blocking_piece(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The default sweep stops where the first collision interval ends (issue 10 item 6): on
    the colliding 300-vertex dome part of the issue (60 modules per jaw, ~6,000 events on jaw
    R) it gives the verdict, onset, blocking piece and first interval of the complete sweep,
    which reports every interval (two here)."""
    import core.mechanics.admissibility as adm
    from core.mechanics.trajectory import trajectory_clearances
    from tests.support.generators import build_jaws_for_part, random_convex_part

    d = parse_design(build_jaws_for_part(random_convex_part(6, n=300, shape="dome"), 6, modules=60))
    calls: list[tuple[tuple[object, ...], dict[str, object]]] = []
    real = adm.trajectory_clearances

    def spy(*a: object, **k: object) -> object:
        calls.append((a, k))
        return real(*a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(adm, "trajectory_clearances", spy)
    res = adm.check_admissible(d)
    assert "TRAJ_COLLISION" in res.failures and res.trajectory is not None
    ((a, k),) = calls
    full = trajectory_clearances(*a, **{**k, "stop_at_first": False})  # type: ignore[arg-type]
    for first, whole in zip((res.trajectory.right, res.trajectory.left), full, strict=True):
        assert first.ok == whole.ok and first.fail_theta_deg == whole.fail_theta_deg
        assert first.blocking == whole.blocking and first.events == whole.events
        assert first.intervals_deg == whole.intervals_deg[:1]
        assert set(first.features) <= set(whole.features)
    assert len(full[0].intervals_deg) >= 2 and full[0].events > 1000


def test_per_piece_probe_equals_the_all_pieces_overlap_test() -> None:
    """``piece_overlap`` (one piece per probe) gives the SAT result of ``pieces_overlap`` (every
    piece at every probe) at random poses, stacked quadrilaterals and ragged pieces alike."""
    from core.mechanics._sweep import make_scene, piece_overlap, pieces_overlap

    seed = _design("design.json")
    part = np.asarray(seed.part.vertices, dtype=np.float64)
    quads = module_polygons(seed.right.segments, resolve_plate(seed, "right"), "right")
    tri = np.array([[30.0, 20.0], [45.0, 25.0], [35.0, 40.0]])
    rng = np.random.default_rng(3)
    for pieces in (quads, [*quads, tri]):
        sc = make_scene(part, [pieces], 1e-3)
        k = 400
        theta = rng.uniform(0.0, 0.45, k)
        t = rng.uniform(-5.0, 60.0, k)
        every = pieces_overlap(sc, theta, t)
        which = rng.integers(0, len(pieces), k)
        one = piece_overlap(sc, theta, t, which)
        np.testing.assert_array_equal(one, every[np.arange(k), which])
        assert one.any() and not one.all()


def test_sorted_join_gives_the_dense_candidate_pairs(monkeypatch: pytest.MonkeyPatch) -> None:
    """The sorted z joins (used above ``_DENSE_MAX``, forced here) select exactly the pairs of
    the dense box test, in the same order, so the clearance is the same: seed and paper-label
    jaws plus random tall and short obstacles."""
    import core.mechanics._sweep as sweep

    seen: list[tuple[np.ndarray, ...]] = []
    real = sweep.candidate_pairs

    def spy(*a: object, **k: object) -> tuple[np.ndarray, ...]:
        out = real(*a, **k)  # type: ignore[arg-type]
        seen.append(out)
        return out

    monkeypatch.setattr("core.mechanics.trajectory.candidate_pairs", spy)
    rng = np.random.default_rng(8)
    cases = []
    for name, contact in (("design-paper-labels.json", A_PAPER), ("design.json", A_ID)):
        d = _design(name)
        base = module_polygons(d.right.segments, resolve_plate(d, "right"), "right")
        for _ in range(3):
            x0, z0 = rng.uniform(20.0, 60.0), rng.uniform(0.5, 100.0)
            w, h = rng.uniform(0.5, 3.0), rng.uniform(0.5, 40.0)
            box = np.array([[x0, z0], [x0 + w, z0], [x0 + w, z0 + h], [x0, z0 + h]])
            cases.append((d, contact, [*base, box]))
    pairs_total = 0
    for d, contact, pieces in cases:
        out = []
        for dense_max in (0, 10**12):
            monkeypatch.setattr(sweep, "_DENSE_MAX", dense_max)
            out.append(_run(d, "right", contact, pieces=pieces)[0])
        joined, dense = seen[-2:]
        for a, b in zip(joined, dense, strict=True):
            np.testing.assert_array_equal(a, b)
        pairs_total += len(joined[0])
        assert out[0] == out[1]
    assert pairs_total > 50
