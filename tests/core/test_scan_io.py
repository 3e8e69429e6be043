"""Scan readers and their validation (DESIGN.md §5 step 1, issue 4 bad inputs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from core.errors import (
    InsufficientPointsError,
    ScanExtentError,
    ScanFormatError,
    ScanUnitsError,
    ScanValueError,
)
from core.scan.formats import check_scan_extent, read_scan, scan_from_points, write_scan
from core.scan.nominal import nominal_from_design
from core.scan.synth import SampleOptions, sample_scan, synth_jaw, write_sample


@pytest.fixture(scope="module")
def right_nominal(seed_design):
    return nominal_from_design(
        seed_design, "right", contact=np.array([5.905, 95.568]), lambda_max=29.318
    )


@pytest.fixture(scope="module")
def scan_pts(right_nominal):
    jaw = synth_jaw(right_nominal, 10.0)
    pts, truth = sample_scan(jaw, SampleOptions(n_points=5000, sigma=0.02), rng=3)
    return jaw, pts, truth


@pytest.mark.parametrize(
    "fmt", ["ply", "ply-ascii", "pcd", "pcd-ascii", "xyz", "pts", "stl", "obj", "ply-mesh"]
)
def test_every_format_reads_back(tmp_path: Path, scan_pts, fmt: str) -> None:
    jaw, pts, truth = scan_pts
    paths = write_sample(jaw, pts, truth, tmp_path, "s", (fmt,))
    cloud = read_scan(paths[0])
    assert cloud.points.shape[1] == 3 and np.isfinite(cloud.points).all()
    if fmt in ("stl", "obj", "ply-mesh"):
        assert cloud.mesh and cloud.n_points >= 50_000  # sampled from the mesh
    else:
        assert not cloud.mesh and cloud.n_points == len(pts)
        # float32 PCD keeps ~1e-5 mm; text formats keep 1e-6 mm or better
        np.testing.assert_allclose(np.sort(cloud.points[:, 0]), np.sort(pts[:, 0]), atol=1e-4)


def test_same_mesh_gives_the_same_cloud(tmp_path: Path, scan_pts) -> None:
    jaw, pts, truth = scan_pts
    p = write_sample(jaw, pts, truth, tmp_path, "m", ("stl",))[0]
    assert np.array_equal(read_scan(p).points, read_scan(p).points)


def _bytes_of(tmp_path: Path, pts: np.ndarray, name: str, ascii: bool = False) -> bytes:
    p = write_scan(pts, tmp_path / name, ascii=ascii)
    return p.read_bytes()


@pytest.mark.parametrize(
    ("name", "ascii"),
    [
        ("t.ply", False),
        ("t.ply", True),
        ("t.pcd", False),
        ("t.pcd", True),
        ("t.xyz", True),
        ("t.pts", True),
    ],
)
def test_truncated_files_are_rejected(tmp_path: Path, scan_pts, name: str, ascii: bool) -> None:
    data = _bytes_of(tmp_path, scan_pts[1], name, ascii)
    cut = tmp_path / ("cut" + name)
    cut.write_bytes(data[: len(data) // 2 + 7])  # mid-record
    with pytest.raises(ScanFormatError, match=r"truncated|not 'x y z'|unreadable"):
        read_scan(cut)


def test_truncated_stl_is_rejected(tmp_path: Path, scan_pts) -> None:
    jaw, pts, truth = scan_pts
    p = write_sample(jaw, pts, truth, tmp_path, "m", ("stl",))[0]
    data = p.read_bytes()
    p.write_bytes(data[: len(data) - 30])
    with pytest.raises(ScanFormatError, match="truncated"):
        read_scan(p)


def test_missing_empty_garbage_and_unknown(tmp_path: Path) -> None:
    with pytest.raises(ScanFormatError, match="cannot read"):
        read_scan(tmp_path / "nope.ply")
    (tmp_path / "e.ply").write_bytes(b"")
    with pytest.raises(ScanFormatError, match="empty"):
        read_scan(tmp_path / "e.ply")
    (tmp_path / "g.ply").write_bytes(b"this is not a scan\n")
    with pytest.raises(ScanFormatError, match="not a PLY"):
        read_scan(tmp_path / "g.ply")
    (tmp_path / "x.las").write_bytes(b"abc")
    with pytest.raises(ScanFormatError, match="unknown scan format"):
        read_scan(tmp_path / "x.las")
    (tmp_path / "h.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nend_header\n"
    )
    with pytest.raises(ScanFormatError, match="no vertices"):
        read_scan(tmp_path / "h.ply")


def test_nan_and_inf_are_rejected(tmp_path: Path, scan_pts) -> None:
    pts = scan_pts[1].copy()
    pts[5, 1] = np.nan
    pts[9, 2] = np.inf
    write_scan(pts, tmp_path / "n.xyz")
    with pytest.raises(ScanValueError, match="2 of"):
        read_scan(tmp_path / "n.xyz")
    write_scan(pts, tmp_path / "n.ply")
    with pytest.raises(ScanValueError):
        read_scan(tmp_path / "n.ply")


def test_too_few_points(tmp_path: Path, scan_pts) -> None:
    write_scan(scan_pts[1][:500], tmp_path / "few.ply")
    with pytest.raises(InsufficientPointsError, match="500 points"):
        read_scan(tmp_path / "few.ply")


def test_extent_names_metres_and_inches(scan_pts, right_nominal) -> None:
    pts = scan_pts[1]
    ext = right_nominal.extent()
    assert 0.5 < check_scan_extent(pts, ext) < 2.0
    with pytest.raises(ScanUnitsError, match="metres"):
        check_scan_extent(pts / 1000.0, ext)
    with pytest.raises(ScanUnitsError, match="inches"):
        check_scan_extent(pts / 25.4, ext)
    with pytest.raises(ScanExtentError, match="cannot be a scan of this jaw"):
        check_scan_extent(pts * 7.0, ext)


def test_scan_from_points_checks_shape() -> None:
    with pytest.raises(ScanFormatError, match="shape"):
        scan_from_points(np.zeros((10, 2)))
