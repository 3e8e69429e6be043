"""E57 scans (issue 12): several scans merged with their stored poses or one chosen by index,
metres in the file and millimetres out, invalid points dropped, broken files refused.

Files are written by pye57 itself (its own writer, so the pose convention and the units are
checked against an independent implementation: pye57's ``read_scan`` with its transform)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pye57
import pytest
from scipy.spatial import cKDTree

from core.errors import ScanFormatError
from core.scan import _e57
from core.scan.formats import count_points, read_scan, write_e57, write_scan

SAMPLES = Path(__file__).resolve().parents[2] / "samples" / "scans"
F32 = 2e-4  # mm: float32 metres at up to ~1 m from the scan origin


def _rot_z(deg: float) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    h = math.radians(deg) / 2
    c, s = math.cos(2 * h), math.sin(2 * h)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), (math.cos(h), 0.0, 0.0, math.sin(h))


def _rot_axis(axis: np.ndarray, deg: float) -> tuple[np.ndarray, tuple[float, ...]]:
    a = axis / np.linalg.norm(axis)
    th = math.radians(deg)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    r = np.eye(3) + math.sin(th) * k + (1 - math.cos(th)) * k @ k
    return r, (math.cos(th / 2), *(math.sin(th / 2) * a))


@pytest.fixture(scope="module")
def two_scans(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[np.ndarray]]:
    """Two scans with known poses; returns the file and each scan's points in the file frame."""
    rng = np.random.default_rng(7)
    a = rng.uniform(-40, 40, (4000, 3))
    b = rng.uniform(-40, 40, (2500, 3))
    ra, qa = _rot_z(30.0)
    rb, qb = _rot_axis(np.array([1.0, -2.0, 0.5]), 117.0)
    ta, tb = np.array([350.0, -20.0, 15.0]), np.array([-120.0, 410.0, -60.0])
    path = tmp_path_factory.mktemp("e57") / "two.e57"
    write_e57(path, [(a, qa, ta), (b, qb, tb)])
    return path, [a @ ra.T + ta, b @ rb.T + tb]


def test_scans_are_merged_with_their_poses(two_scans) -> None:
    path, truth = two_scans
    cloud = read_scan(path)
    assert cloud.fmt == "e57" and not cloud.mesh and cloud.normals is None
    assert cloud.n_points == 6500 == count_points(path)
    assert np.abs(cloud.points - np.vstack(truth)).max() < F32


def test_one_scan_by_index_lies_where_it_lies_in_the_merge(two_scans) -> None:
    path, truth = two_scans
    for i, expected in enumerate(truth):
        cloud = read_scan(path, scan_index=i)
        assert cloud.n_points == len(expected) == count_points(path, scan_index=i)
        assert np.abs(cloud.points - expected).max() < F32


def test_the_file_holds_metres_as_pye57_reads_them(two_scans) -> None:
    """pye57's own reader (its transform with the stored pose) gives the points in metres."""
    path, truth = two_scans
    with pye57.E57(str(path)) as e57:
        assert e57.scan_count == 2
        for i, expected in enumerate(truth):
            d = e57.read_scan(i, ignore_missing_fields=True)
            xyz = np.column_stack([d["cartesianX"], d["cartesianY"], d["cartesianZ"]])
            assert np.abs(xyz * 1000.0 - expected).max() < F32


def test_read_by_declared_format_under_any_name(two_scans, tmp_path: Path) -> None:
    path, _ = two_scans
    blob = tmp_path / "upload-3f2a"
    shutil.copyfile(path, blob)
    assert read_scan(blob, "e57").n_points == 6500 == count_points(blob, "e57")


def test_invalid_points_are_dropped(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    m = rng.uniform(-0.05, 0.05, (6000, 3))
    state = np.zeros(6000, dtype=np.int8)
    state[::3] = 2  # invalid
    state[1::7] = 1  # direction only
    path = tmp_path / "invalid.e57"
    with pye57.E57(str(path), mode="w") as e57:
        e57.write_scan_raw(
            {
                "cartesianX": m[:, 0],
                "cartesianY": m[:, 1],
                "cartesianZ": m[:, 2],
                "cartesianInvalidState": state,
            }
        )
    cloud = read_scan(path)
    keep = state == 0
    assert cloud.n_points == int(keep.sum())
    assert np.abs(cloud.points - m[keep] * 1000.0).max() < F32
    assert count_points(path) == 6000  # the header's records (invalid ones included)


def test_blocks_smaller_than_a_scan_give_the_same_points(
    two_scans, monkeypatch: pytest.MonkeyPatch
) -> None:
    path, _ = two_scans
    whole = np.array(read_scan(path).points)
    monkeypatch.setattr(_e57, "_BLOCK", 333)
    np.testing.assert_array_equal(read_scan(path).points, whole)


def test_write_scan_writes_one_scan_in_metres(tmp_path: Path) -> None:
    pts = np.random.default_rng(1).uniform(0, 90, (2500, 3))
    path = write_scan(pts, tmp_path / "one.e57")
    with pye57.E57(str(path)) as e57:
        assert e57.scan_count == 1
        x = e57.read_scan_raw(0)["cartesianX"]
    assert np.abs(x * 1000.0 - pts[:, 0]).max() < F32
    assert np.abs(read_scan(path).points - pts).max() < F32


def test_scan_index_out_of_range_and_on_single_scan_formats(two_scans) -> None:
    path, _ = two_scans
    with pytest.raises(
        ScanFormatError, match=r"scan index 2 does not exist: .* 2 scans \(indices 0-1\)"
    ):
        read_scan(path, scan_index=2)
    with pytest.raises(ScanFormatError, match="scan index -1 is negative"):
        count_points(path, scan_index=-1)
    ply = SAMPLES / "seed-right-good.ply"
    assert read_scan(ply, scan_index=0).n_points == read_scan(ply).n_points
    with pytest.raises(ScanFormatError, match="a ply file holds one scan"):
        read_scan(ply, scan_index=1)


def test_broken_files_are_refused_with_the_reason(two_scans, tmp_path: Path) -> None:
    path, _ = two_scans
    data = path.read_bytes()
    notes = tmp_path / "notes.e57"
    notes.write_bytes(b"ply\nformat ascii 1.0\n" * 50)
    with pytest.raises(ScanFormatError, match="not an E57 file"):
        read_scan(notes)
    cut = tmp_path / "cut.e57"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ScanFormatError, match="unreadable E57 file: size in file header"):
        read_scan(cut)
    with pytest.raises(ScanFormatError, match="unreadable E57 file"):
        count_points(cut)
    flipped = bytearray(data)
    flipped[len(data) // 3] ^= 0xFF  # inside the binary sections: a page's CRC fails
    bad = tmp_path / "crc.e57"
    bad.write_bytes(bytes(flipped))
    with pytest.raises(ScanFormatError, match=r"unreadable E57 file: .*checksum"):
        read_scan(bad)


def test_the_sample_is_the_ply_sample_in_two_views() -> None:
    """samples/scans/seed-right-good.e57 (tools/e57_from_scan.py) merges to the PLY sample."""
    e57 = read_scan(SAMPLES / "seed-right-good.e57").points
    ply = read_scan(SAMPLES / "seed-right-good.ply").points
    assert e57.shape == ply.shape
    dist, idx = cKDTree(ply).query(e57)
    assert dist.max() < F32 and len(np.unique(idx)) == len(ply)  # the same points, each once
    assert count_points(SAMPLES / "seed-right-good.e57", scan_index=0) < len(ply)


def test_an_e57_written_in_millimetres_is_refused_as_a_unit_error(tmp_path: Path) -> None:
    """A station that writes millimetres into an E57 (metres by the standard): 1000 x too big."""
    from core.errors import ScanUnitsError
    from core.scan.formats import check_scan_extent

    pts = np.random.default_rng(2).uniform(0, 100, (3000, 3))
    path = write_e57(tmp_path / "mm.e57", [(pts * 1000.0, (1, 0, 0, 0), (0, 0, 0))])
    cloud = read_scan(path)
    with pytest.raises(ScanUnitsError, match=r"1000 times the jaw's .*E57 file is in metres"):
        check_scan_extent(cloud.points, float(np.linalg.norm(np.ptp(pts, axis=0))))


def _write_spherical(
    path: Path, rae: np.ndarray, q: tuple[float, ...], t_m: tuple[float, ...]
) -> None:
    """One spherical scan (range m, azimuth, elevation rad; double) with a pose, written with
    libE57Format's node API (pye57's writer only writes Cartesian points)."""
    import uuid

    from pye57 import libe57

    e57 = pye57.E57(str(path), mode="w")
    imf = e57.image_file
    scan = libe57.StructureNode(imf)
    scan.set("guid", libe57.StringNode(imf, f"{{{uuid.uuid4()}}}"))
    pose, rot, tr = (libe57.StructureNode(imf) for _ in range(3))
    for k, v in zip("wxyz", q, strict=True):
        rot.set(k, libe57.FloatNode(imf, float(v)))
    for k, v in zip("xyz", t_m, strict=True):
        tr.set(k, libe57.FloatNode(imf, float(v)))
    pose.set("rotation", rot)
    pose.set("translation", tr)
    scan.set("pose", pose)
    proto = libe57.StructureNode(imf)
    names = ("sphericalRange", "sphericalAzimuth", "sphericalElevation")
    for nm in names:
        proto.set(nm, libe57.FloatNode(imf, 0.0, libe57.E57_DOUBLE, -1e9, 1e9))
    points = libe57.CompressedVectorNode(imf, proto, libe57.VectorNode(imf, True))
    scan.set("points", points)
    e57.data3d.append(scan)
    cols = [np.ascontiguousarray(rae[:, j]) for j in range(3)]
    bufs = libe57.VectorSourceDestBuffer()
    for nm, col in zip(names, cols, strict=True):
        bufs.append(libe57.SourceDestBuffer(imf, nm, col, len(rae), True, True))
    writer = points.writer(bufs)
    writer.write(len(rae))
    writer.close()
    e57.close()


def test_a_spherical_scan_is_converted_and_posed(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    n = 3000
    rae = np.column_stack(
        [rng.uniform(0.2, 0.5, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.0, 1.0, n)]
    )
    rot, q = _rot_z(40.0)
    path = tmp_path / "sph.e57"
    _write_spherical(path, rae, q, (0.1, -0.2, 0.3))
    r, az, el = rae.T
    local = np.column_stack(
        [r * np.cos(el) * np.cos(az), r * np.cos(el) * np.sin(az), r * np.sin(el)]
    )
    expected = local @ rot.T * 1000.0 + [100.0, -200.0, 300.0]
    cloud = read_scan(path)
    assert cloud.n_points == n
    assert np.abs(cloud.points - expected).max() < 1e-9
    with pye57.E57(str(path)) as e57:  # pye57's own conversion and pose agree
        d = e57.read_scan(0, ignore_missing_fields=True)
    xyz = np.column_stack([d["cartesianX"], d["cartesianY"], d["cartesianZ"]]) * 1000.0
    assert np.abs(xyz - cloud.points).max() < 1e-9
