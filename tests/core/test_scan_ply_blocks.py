"""PLY point clouds read block by block (issue 12): extra vertex properties (normals, colour,
intensity) in binary and ASCII files, the same points whatever the block size, truncation and
malformed numbers named, and the same points as Open3D's own parser."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest

from core.errors import ScanFormatError
from core.scan import _chunked
from core.scan.formats import count_points, read_scan
from core.tolerances import DEFAULT_TOL

FEW = dataclasses.replace(DEFAULT_TOL, min_scan_points=3)
N = 3000

#: a scanner's vertex layout: position, normal, colour, intensity (x, y, z not first)
PROPS = [
    ("intensity", "float", "f4"),
    ("x", "double", "f8"),
    ("y", "double", "f8"),
    ("z", "double", "f8"),
    ("nx", "float", "f4"),
    ("ny", "float", "f4"),
    ("nz", "float", "f4"),
    ("red", "uchar", "u1"),
    ("green", "uchar", "u1"),
    ("blue", "uchar", "u1"),
]


def _vertices(n: int = N) -> np.ndarray:
    rng = np.random.default_rng(11)
    dt = np.dtype([(name, code) for name, _, code in PROPS])
    v = np.zeros(n, dtype=dt)
    xyz = rng.uniform(-50, 50, (n, 3))
    for j, c in enumerate("xyz"):
        v[c] = xyz[:, j]
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    for j, c in enumerate(("nx", "ny", "nz")):
        v[c] = nrm[:, j]
    for c in ("red", "green", "blue"):
        v[c] = rng.integers(0, 256, n)
    v["intensity"] = rng.uniform(0, 1, n)
    return v


def _xyz(v: np.ndarray) -> np.ndarray:
    return np.column_stack([v["x"], v["y"], v["z"]]).astype(np.float64)


def _header(fmt: str, n: int, faces: int = 0) -> bytes:
    lines = ["ply", f"format {fmt} 1.0", "comment scanner export", f"element vertex {n}"]
    lines += [f"property {t} {name}" for name, t, _ in PROPS]
    if faces:
        lines += [f"element face {faces}", "property list uchar int vertex_indices"]
    return ("\n".join([*lines, "end_header"]) + "\n").encode()


def _binary(path: Path, v: np.ndarray, endian: str = "<") -> Path:
    fmt = "binary_little_endian" if endian == "<" else "binary_big_endian"
    path.write_bytes(_header(fmt, len(v)) + v.astype(v.dtype.newbyteorder(endian)).tobytes())
    return path


def _ascii_rows(v: np.ndarray) -> list[str]:
    return [" ".join(repr(float(r[name])) if c.startswith("f") else str(int(r[name]))
                     for name, _, c in PROPS) for r in v]  # fmt: skip


def _ascii(path: Path, v: np.ndarray, sep: str = "\n") -> Path:
    path.write_bytes(_header("ascii", len(v)) + (sep.join(_ascii_rows(v)) + "\n").encode())
    return path


@pytest.mark.parametrize("endian", ["<", ">"])
def test_binary_with_extra_properties_gives_the_positions(tmp_path: Path, endian: str) -> None:
    v = _vertices()
    path = _binary(tmp_path / "s.ply", v, endian)
    cloud = read_scan(path)
    np.testing.assert_array_equal(cloud.points, _xyz(v))
    assert count_points(path) == N


def test_ascii_with_extra_properties_gives_the_positions(tmp_path: Path) -> None:
    v = _vertices()
    path = _ascii(tmp_path / "s.ply", v)
    np.testing.assert_array_equal(read_scan(path).points, _xyz(v))


def test_the_same_points_as_open3d_parses(tmp_path: Path) -> None:
    v = _vertices()
    for path in (_ascii(tmp_path / "a.ply", v), _binary(tmp_path / "b.ply", v)):
        ref = np.asarray(o3d.io.read_point_cloud(str(path)).points)
        np.testing.assert_array_equal(read_scan(path).points, ref)


@pytest.mark.parametrize("block", [7, 61, 4096])
def test_any_block_size_gives_the_same_points(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, block: int
) -> None:
    """Block boundaries inside a number, a record or a line change nothing; records are
    tokens (a vertex split over two lines, CRLF, tabs, blank lines read as PLY readers do)."""
    v = _vertices(400)
    monkeypatch.setattr(_chunked, "BLOCK_BYTES", block)
    rows = _ascii_rows(v)
    odd = (
        "\r\n".join(rows[:100]) + "\n\n\t" + "\n".join(r.replace(" ", "\n", 1) for r in rows[100:])
    )
    path = tmp_path / "odd.ply"
    path.write_bytes(_header("ascii", 400) + odd.encode())
    np.testing.assert_array_equal(read_scan(path, tol=FEW).points, _xyz(v))
    np.testing.assert_array_equal(
        read_scan(_binary(tmp_path / "b.ply", v), tol=FEW).points, _xyz(v)
    )


def test_truncated_files_name_what_is_missing(tmp_path: Path) -> None:
    v = _vertices()
    data = _ascii(tmp_path / "a.ply", v).read_bytes()
    cut = tmp_path / "cut.ply"
    cut.write_bytes(data[: len(data) - len(data) // 3])
    with pytest.raises(ScanFormatError, match=r"truncated PLY: \d+ of 3000 vertices"):
        read_scan(cut)
    last = data.rstrip(b"\n").rsplit(b" ", 3)[0]  # the last record lacks 3 values
    part = tmp_path / "part.ply"
    part.write_bytes(last)
    with pytest.raises(ScanFormatError, match=r"2999 of 3000 vertices; the last has 7 of 10"):
        read_scan(part)
    binary = _binary(tmp_path / "b.ply", v).read_bytes()
    short = tmp_path / "short.ply"
    short.write_bytes(binary[:-5])
    with pytest.raises(ScanFormatError, match="truncated PLY"):
        read_scan(short)


def test_a_word_among_the_numbers_is_named(tmp_path: Path) -> None:
    v = _vertices()
    rows = _ascii_rows(v)
    rows[1234] = rows[1234].replace(" ", " abc ", 1)
    path = tmp_path / "bad.ply"
    path.write_bytes(_header("ascii", N) + ("\n".join(rows) + "\n").encode())
    with pytest.raises(ScanFormatError, match=r"malformed PLY data: 'abc' is not a number"):
        read_scan(path)


def test_nan_in_an_ascii_ply_is_a_value_error(tmp_path: Path) -> None:
    from core.errors import ScanValueError

    v = _vertices()
    v["y"][17] = np.nan
    with pytest.raises(ScanValueError, match="1 of 3000 points have NaN"):
        read_scan(_ascii(tmp_path / "nan.ply", v))


def test_an_ascii_mesh_with_missing_faces_is_truncated(tmp_path: Path) -> None:
    v = _vertices(4)
    body = "\n".join(_ascii_rows(v)) + "\n3 0 1 2\n"
    path = tmp_path / "mesh.ply"
    path.write_bytes(_header("ascii", 4, faces=2) + body.encode())
    with pytest.raises(ScanFormatError, match="truncated PLY: 5 data lines, header declares 6"):
        read_scan(path)
