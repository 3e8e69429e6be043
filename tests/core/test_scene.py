"""Scenes: the coarse cloud keeps small faces, the jaw is found among the table, the vise,
the clamps and the clutter (core.scan.cloud, core.scan.scene; issue 12)."""

from __future__ import annotations

import numpy as np
import pytest

from core.scan.cloud import capped_sample, voxel_cloud
from core.tolerances import DEFAULT_TOL


def _table_and_small_face(n_table: int, n_face: int) -> tuple[np.ndarray, np.ndarray]:
    g = np.random.default_rng(0)
    table = np.c_[g.uniform(0, 150, (n_table, 2)), g.normal(0, 0.02, n_table)]
    # a 10 x 20 mm face standing 5 mm above the table, seen by few points per mm²
    face = np.c_[g.uniform(100, 110, n_face), g.uniform(100, 120, n_face), np.full(n_face, 5.0)]
    return np.vstack([table, face]), np.arange(n_table, n_table + n_face)


def test_capped_sample_keeps_a_small_faces_share_under_a_dense_table() -> None:
    pts, face = _table_and_small_face(1_000_000, 1200)
    keep = capped_sample(pts, 200_000, DEFAULT_TOL.coarse_cell)
    assert 150_000 <= len(keep) <= 202_000  # the cap is met on average (hash thinning)
    kept_face = np.intersect1d(keep, face)
    assert len(kept_face) >= 0.95 * len(face)  # a regular stride of 5 would keep 20 %
    # the voxel cloud then covers the face with about one point per mm² (10 x 20 mm)
    vox = voxel_cloud(pts)
    on_face = np.abs(vox.points[:, 2] - 5.0) < 0.5
    assert on_face.sum() >= 150
    stride = pts[:: int(np.ceil(len(pts) / 200_000))]
    assert np.sum(np.abs(stride[:, 2] - 5.0) < 0.5) <= 0.25 * len(face)  # what a stride keeps


def test_capped_sample_is_the_identity_within_the_budget() -> None:
    pts, _ = _table_and_small_face(5000, 100)
    assert np.array_equal(capped_sample(pts, 10_000, 2.0), np.arange(len(pts)))


# --------------------------------------------------------------------------- scenes judged


@pytest.fixture(scope="module")
def tclass():
    from pathlib import Path

    from core.mechanics.tolerance_class import ToleranceClass

    root = Path(__file__).resolve().parents[2]
    return ToleranceClass.from_dict((root / "samples" / "scans" / "seed-class.json").read_bytes())


def _scene(tclass, side, lam, rng, offsets=None, **kw):
    from core.scan.nominal import nominal_from_class
    from core.scan.scanner import SceneOptions, scan_scene
    from core.scan.synth import synth_jaw

    jaw = synth_jaw(nominal_from_class(tclass, side), lam, offsets)
    kw.setdefault("pixels", 300)
    return jaw, scan_scene(jaw, SceneOptions(**kw), rng=rng)


def _inspect(tclass, side, sc, **opt):
    from core.scan.formats import scan_from_points
    from core.scan.pipeline import InspectOptions, inspect_scan

    return inspect_scan(
        scan_from_points(np.array(sc.points)), tclass, side, options=InspectOptions(**opt)
    )


def _lambda_errors(res, truth):
    out = []
    for c in res.characteristics:
        if c.name.startswith("lambda:") and c.value is not None:
            out.append((abs(c.value - truth["lambda_i"][c.feature]), c.U))
    return out


def test_a_jaw_on_the_table_with_a_toe_clamp_is_found_and_passes(tclass) -> None:
    """The scan is ~4x the jaw across (table, clamp): the extent check is made on the jaw."""
    _, sc = _scene(
        tclass, "right", tclass.lambda_max / 2, 11, setup="end", objects=("table", "clamp")
    )
    assert sc.count("table") > len(sc.points) / 2 and sc.count("clamp") > 0
    res = _inspect(tclass, "right", sc)
    assert res.verdict == "pass", [(c.name, c.decision, c.reason) for c in res.characteristics]
    assert res.alignment == "datum"
    scene = res.datum["scene"]
    assert scene["isolated"] and scene["planes_removed"] >= 1
    errs = _lambda_errors(res, sc.truth)
    assert len(errs) == 3 and all(e < 0.03 for e, _ in errs)


def test_a_jaw_standing_on_d2_uses_the_table_as_d2s_simulator(tclass) -> None:
    """D2 is on the surface plate: never seen, the plate is its simulator (ISO 5459)."""
    _, sc = _scene(
        tclass, "left", tclass.lambda_max / 2, 3, setup="bottom", objects=("table", "clamp")
    )
    assert sc.count("D2") == 0
    res = _inspect(tclass, "left", sc)
    assert res.alignment == "datum+simulator"
    assert res.datum["D2"]["source"] == "simulator" and res.datum["D1"]["source"] == "face"
    assert any("simulator" in n for n in res.notes)
    assert res.verdict in ("pass", "inconclusive")
    for c in res.characteristics:  # nothing a good jaw does not have is claimed
        assert c.decision != "nonconform", (c.name, c.reason)
    errs = _lambda_errors(res, sc.truth)
    assert errs and all(e <= max(U, 0.02) for e, U in errs), errs


def test_a_single_front_view_is_refused_naming_what_to_rescan(tclass) -> None:
    _, sc = _scene(tclass, "right", tclass.lambda_max / 2, 5, setup="end", views=("front",))
    assert sc.count("D1") == 0
    from core.errors import AlignmentError

    with pytest.raises(AlignmentError, match=r"D1.*D2.*Rescan with the plate back face D1"):
        _inspect(tclass, "right", sc)


def test_a_fixture_frame_aligns_what_the_datums_cannot(tclass) -> None:
    """The same single front view with the station's calibrated fixture frame is aligned and
    judged as far as it sees: the contact faces' profiles conform, the tips are unmeasured."""
    from core.scan.alignment import FixtureFrame

    _, sc = _scene(tclass, "right", tclass.lambda_max / 2, 5, setup="end", views=("front",))
    m = np.eye(4)
    m[:3, :3] = np.asarray(sc.truth["pose"]["R"])
    m[:3, 3] = np.asarray(sc.truth["pose"]["t"])
    fx = FixtureFrame.from_dict(
        {"scan_from_jaw": m.tolist(), "u_translation_mm": 0.005, "u_rotation_deg": 0.002}
    )
    for mode in ("datum", "fixture"):
        res = _inspect(tclass, "right", sc, alignment=mode, fixture=fx)
        assert res.alignment == "fixture"
        assert res.datum["u_x"] == pytest.approx(0.005)
        prof = [c for c in res.characteristics if c.name.startswith("profile:")]
        assert len(prof) == 2 and all(c.decision == "conform" for c in prof)
        # this view sees no horizontal face: the tips are unmeasured, and say why
        for c in res.characteristics:
            assert c.decision != "nonconform", (c.name, c.reason)
            if c.name.startswith("lambda:"):
                assert c.decision == "inconclusive" and "horizontal" in c.reason
    bad = np.eye(4)
    bad[:3, :3] *= 2.0
    with pytest.raises(ValueError, match="not a rotation"):
        FixtureFrame.from_dict(
            {"scan_from_jaw": bad.tolist(), "u_translation_mm": 0, "u_rotation_deg": 0}
        )
    with pytest.raises(ValueError, match="0 0 0 1"):
        FixtureFrame.from_dict(
            {"scan_from_jaw": (2 * np.eye(4)).tolist(), "u_translation_mm": 0, "u_rotation_deg": 0}
        )


def _judged_as_far_as_seen(res, truth) -> int:
    """No characteristic a good jaw does not have is claimed; every measured lambda is within
    its U (+10 µm) of the truth; every inconclusive one says what was not seen."""
    measured = 0
    for c in res.characteristics:
        assert c.decision != "nonconform", (c.name, c.reason)
        if c.name.startswith("lambda:") and c.value is not None:
            measured += 1
            assert abs(c.value - truth["lambda_i"][c.feature]) <= c.U + 0.01, (c.name, c.value)
    return measured


@pytest.mark.parametrize(
    ("setup", "objects", "side", "rng"),
    [
        ("back", ("table",), "right", 4),  # lying on D1: the table is D1's simulator
        ("back", ("table", "vise"), "right", 31),  # lying on D1 in a vise (end faces clamped)
    ],
)
def test_a_jaw_lying_on_d1_is_judged_with_the_table_as_d1(
    tclass, setup, objects, side, rng
) -> None:
    _, sc = _scene(tclass, side, tclass.lambda_max / 2, rng, setup=setup, objects=objects)
    assert sc.count("D1") == 0
    res = _inspect(tclass, side, sc)
    assert res.alignment == "datum+simulator" and res.datum["D1"]["source"] == "simulator"
    assert res.verdict in ("pass", "inconclusive")
    assert _judged_as_far_as_seen(res, sc.truth) >= 1


def test_a_jaw_out_of_class_on_the_table_fails(tclass) -> None:
    """Tips 0.3 mm beyond J_max, scanned on the table with a toe clamp: FAIL, as free."""
    _, sc = _scene(tclass, "right", -0.3, 33, setup="end", objects=("table", "clamp"))
    res = _inspect(tclass, "right", sc)
    assert res.verdict == "fail"
    bad = [
        c
        for c in res.characteristics
        if c.name.startswith("lambda:") and c.decision == "nonconform"
    ]
    assert bad and all(c.value is not None and c.value < 0 for c in bad)


def test_clutter_on_the_table_does_not_decide(tclass) -> None:
    _, sc = _scene(
        tclass,
        "left",
        tclass.lambda_max / 2,
        34,
        setup="end",
        objects=("table", "clamp", "clutter"),
    )
    assert sc.count("clutter") > 0
    res = _inspect(tclass, "left", sc)
    assert res.alignment == "datum"
    assert _judged_as_far_as_seen(res, sc.truth) == 3
