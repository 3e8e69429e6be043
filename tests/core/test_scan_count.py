"""Point counts before parsing (issue 11 item 3): ``count_points`` from the header or one
streaming pass agrees with what ``read_scan`` reads, and the text checks need no list of lines."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from core.errors import ScanFormatError
from core.scan import _readers
from core.scan.formats import SCAN_FORMATS, count_points, read_scan
from core.tolerances import DEFAULT_TOL

FEW = dataclasses.replace(DEFAULT_TOL, min_scan_points=3)

SAMPLES = Path(__file__).resolve().parents[2] / "samples" / "scans"
POINT_SAMPLES = sorted(
    p for p in SAMPLES.iterdir() if p.suffix in (".ply", ".pcd", ".xyz", ".pts", ".e57")
)


def test_every_format_has_a_counter() -> None:
    assert all(callable(f.counter) for f in SCAN_FORMATS)


@pytest.mark.parametrize("path", POINT_SAMPLES, ids=lambda p: p.name)
def test_count_of_a_sample_is_what_the_reader_reads(path: Path) -> None:
    assert count_points(path) == read_scan(path).n_points


def test_stl_counts_three_vertices_per_triangle() -> None:
    stl = SAMPLES / "seed-right-good.stl"
    n = int(np.frombuffer(stl.read_bytes()[80:84], dtype="<u4")[0])
    assert count_points(stl) == 3 * n


def _grid(n: int) -> np.ndarray:
    return np.arange(3 * n, dtype=np.float64).reshape(n, 3) / 7.0


@pytest.mark.parametrize("chunk", [7, 64, 1 << 20])
def test_streaming_text_count_across_block_boundaries(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, chunk: int
) -> None:
    """Blank and white-space lines are not points, CRLF and a missing last newline are, and a
    block boundary anywhere in a line changes nothing."""
    monkeypatch.setattr(_readers, "_CHUNK", chunk)
    pts = _grid(300)
    lines = [f"{x:.6f} {y:.6f} {z:.6f}" for x, y, z in pts]
    text = "\n\n".join(lines[:100]) + "\r\n  \t\n" + "\r\n".join(lines[100:])  # no final newline
    path = tmp_path / "s.xyz"
    path.write_text(text)
    assert count_points(path) == 300 == read_scan(path, tol=FEW).n_points
    pts_file = tmp_path / "s.pts"
    pts_file.write_text("\n".join(lines) + "\n")  # no count line: streamed
    assert count_points(pts_file) == 300


def test_pts_count_line_is_the_count(tmp_path: Path) -> None:
    path = tmp_path / "s.pts"
    path.write_text("5\n" + "\n".join("1 2 3" for _ in range(4)) + "\n")
    assert count_points(path) == 5  # from the header (the reader then finds it truncated)
    with pytest.raises(ScanFormatError, match="header declares 5"):
        read_scan(path, tol=FEW)


def test_obj_counts_vertex_lines(tmp_path: Path) -> None:
    path = tmp_path / "m.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nvn 0 0 1\nv\t0 1 0\nvt 0 0\nf 1 2 3\n")
    assert count_points(path) == 3


def test_a_malformed_header_does_not_count(tmp_path: Path) -> None:
    ply = tmp_path / "bad.ply"
    ply.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 1e6\nend_header\n")
    with pytest.raises(ScanFormatError):
        count_points(ply)
    pcd = tmp_path / "bad.pcd"
    pcd.write_bytes(b"VERSION .7\nFIELDS x y z\nDATA ascii\n1 2 3\n")
    with pytest.raises(ScanFormatError, match="no POINTS"):
        count_points(pcd)


def test_header_count_reads_no_body(tmp_path: Path) -> None:
    """A binary PLY is counted from its header alone: a header declaring 10^9 vertices over a
    tiny body counts at once (the reader would then call it truncated)."""
    path = tmp_path / "huge.ply"
    path.write_bytes(
        b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
        b"property float x\nproperty float y\nproperty float z\nend_header\n" + b"\0" * 24
    )
    assert count_points(path, "ply") == 1_000_000_000
