"""The scan-format registry, the readers and their validation (DESIGN.md §5 step 1, issue 4
bad inputs, issue 9 registry, issue 11 items 1 and 9)."""

from __future__ import annotations

import shutil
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
from core.scan.formats import (
    GENERIC_MEDIA_TYPES,
    SCAN_FORMATS,
    check_scan_extent,
    file_extensions,
    format_for_media_type,
    format_for_path,
    format_names,
    raw_media_types,
    read_scan,
    scan_format,
    scan_from_points,
    write_mesh,
    write_scan,
)
from core.scan.nominal import nominal_from_design
from core.scan.synth import SAMPLE_FORMATS, SampleOptions, sample_scan, synth_jaw, write_sample

ROOT = Path(__file__).resolve().parents[2]
SAMPLE_SCANS = sorted(p for p in (ROOT / "samples" / "scans").iterdir() if format_for_path(p))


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


@pytest.mark.parametrize("fmt", list(SAMPLE_FORMATS))
def test_every_format_reads_back(tmp_path: Path, scan_pts, fmt: str) -> None:
    jaw, pts, truth = scan_pts
    paths = write_sample(jaw, pts, truth, tmp_path, "s", (fmt,))
    cloud = read_scan(paths[0])
    assert cloud.points.shape[1] == 3 and np.isfinite(cloud.points).all()
    assert cloud.fmt == format_for_path(paths[0]).name  # type: ignore[union-attr]
    if SAMPLE_FORMATS[fmt][1] == "mesh":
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


# --- the registry ---------------------------------------------------------------------------


def test_registry_lookups() -> None:
    assert format_names() == ("ply", "pcd", "xyz", "pts", "stl", "obj", "e57")
    assert scan_format("STL").name == scan_format(".stl").name == "stl"
    with pytest.raises(ScanFormatError, match=r"unknown scan format 'las' \(known: ply, pcd"):
        scan_format("las")
    assert format_for_path("/a/b/Jaw.PLY").name == "ply"  # type: ignore[union-attr]
    assert format_for_path("seed.ascii.ply").name == "ply"  # type: ignore[union-attr]
    assert format_for_path("upload-3f2a") is None and format_for_path("x.las") is None
    assert format_for_media_type("Model/STL; charset=binary").name == "stl"  # type: ignore[union-attr]
    assert format_for_media_type("application/sla").name == "stl"  # type: ignore[union-attr]
    for generic in GENERIC_MEDIA_TYPES:
        assert format_for_media_type(generic) is None
    media = raw_media_types()
    assert media[: len(GENERIC_MEDIA_TYPES)] == GENERIC_MEDIA_TYPES and len(set(media)) == len(
        media
    )
    assert {format_for_media_type(m).name for m in media[len(GENERIC_MEDIA_TYPES) :]} == {  # type: ignore[union-attr]
        "ply", "pcd", "stl", "obj", "e57"
    }  # fmt: skip
    assert format_for_media_type("model/e57").name == "e57"  # type: ignore[union-attr]
    assert file_extensions() == (".ply", ".pcd", ".xyz", ".pts", ".stl", ".obj", ".e57")


def test_every_entry_reads_and_writes_and_names_its_sample_variants() -> None:
    """Each format has a reader and a writer kind, and ``jawqc sample --formats`` keeps the
    variant names of samples/scans/README.md (derived, not listed by hand)."""
    for f in SCAN_FORMATS:
        assert callable(f.reader) and f.writes and f.extensions[0].startswith(".")
        assert (f.content == "mesh") == (f.writes == ("mesh",))
    assert list(SAMPLE_FORMATS) == [
        "ply", "ply-ascii", "ply-mesh", "pcd", "pcd-ascii", "xyz", "pts", "stl", "obj", "e57"
    ]  # fmt: skip
    assert SAMPLE_FORMATS["ply-ascii"] == (".ascii.ply", "ascii")
    assert SAMPLE_FORMATS["ply-mesh"] == (".mesh.ply", "mesh")


# --- reading by the declared format, never by the file name (issue 11 item 1) ---------------


def _same_cloud(a, b) -> None:
    assert np.array_equal(a.points, b.points) and (a.fmt, a.mesh) == (b.fmt, b.mesh)
    assert (a.normals is None) == (b.normals is None)
    if a.normals is not None:
        assert np.array_equal(a.normals, b.normals)


@pytest.mark.parametrize("sample", SAMPLE_SCANS, ids=lambda p: p.name)
def test_a_sample_without_extension_reads_as_by_name(tmp_path: Path, sample: Path) -> None:
    """The service keeps uploads under names without an extension: with the format declared,
    every shipped sample gives the very arrays it gives under its own name."""
    blob = tmp_path / "upload-3f2a9c"
    shutil.copyfile(sample, blob)
    fmt = format_for_path(sample).name  # type: ignore[union-attr]
    by_name, by_format = read_scan(sample), read_scan(blob, fmt)
    _same_cloud(by_format, by_name)
    assert by_format.source == str(blob)


@pytest.mark.parametrize("variant", list(SAMPLE_FORMATS))
def test_every_variant_without_extension_reads_as_by_name(
    tmp_path: Path, scan_pts, variant: str
) -> None:
    jaw, pts, truth = scan_pts
    path = write_sample(jaw, pts, truth, tmp_path, "s", (variant,))[0]
    blob = tmp_path / "blob"
    shutil.copyfile(path, blob)
    _same_cloud(read_scan(blob, format_for_path(path).name), read_scan(path))  # type: ignore[union-attr]


def test_the_declared_format_wins_over_the_extension(tmp_path: Path, scan_pts) -> None:
    """An STL saved as .obj, read as stl: Open3D gets a correctly named alias, the file is
    left alone."""
    jaw, pts, truth = scan_pts
    stl = write_sample(jaw, pts, truth, tmp_path, "m", ("stl",))[0]
    wrong = tmp_path / "m-really-stl.obj"
    shutil.copyfile(stl, wrong)
    _same_cloud(read_scan(wrong, "stl"), read_scan(stl))
    assert wrong.read_bytes() == stl.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "m-really-stl.obj",
        "m.stl",
        "m.truth.json",
    ]


_OTHER_FS = Path("/dev/shm")  # tmpfs: another file system than the temp directory here


@pytest.mark.parametrize("where", ["same-fs", "other-fs"])
def test_a_mesh_blob_reads_without_touching_its_directory(
    tmp_path: Path, scan_pts, where: str
) -> None:
    """Open3D's correctly named alias lives in a private temp directory, never beside the scan
    (a blob store); on the same file system it is a hard link, across file systems (the scan
    on tmpfs) a symbolic link."""
    import tempfile

    jaw, pts, truth = scan_pts
    obj = write_sample(jaw, pts, truth, tmp_path / "w", "m", ("obj",))[0]
    if where == "other-fs":
        if not (
            _OTHER_FS.is_dir()
            and _OTHER_FS.stat().st_dev != Path(tempfile.gettempdir()).stat().st_dev
        ):
            pytest.skip("no second file system (tmpfs at /dev/shm) here")
        blobs = Path(tempfile.mkdtemp(dir=_OTHER_FS))
    else:
        blobs = tmp_path / "blobs"
        blobs.mkdir()
    try:
        blob = blobs / "ab12cd"
        shutil.copyfile(obj, blob)
        _same_cloud(read_scan(blob, "obj"), read_scan(obj))
        assert [p.name for p in blobs.iterdir()] == ["ab12cd"]
        assert blob.read_bytes() == obj.read_bytes()
    finally:
        shutil.rmtree(blobs)


def test_no_format_and_no_extension_is_refused(tmp_path: Path, scan_pts) -> None:
    p = write_scan(scan_pts[1], tmp_path / "s.ply")
    blob = p.rename(tmp_path / "upload-1")
    with pytest.raises(ScanFormatError, match=r"upload-1: unknown scan format '\(no extension\)'"):
        read_scan(blob)
    with pytest.raises(ScanFormatError, match="unknown scan format 'las'"):
        read_scan(blob, "las")


# --- headers whose numbers do not parse (issue 11 item 9) -----------------------------------


def _pcd_bytes(tmp_path: Path, scan_pts, ascii: bool = False) -> bytes:
    return write_scan(scan_pts[1], tmp_path / "h.pcd", ascii=ascii).read_bytes()


@pytest.mark.parametrize(
    ("line", "bad"),
    [
        (b"SIZE ", b"SIZE 4 4 4.5"),
        (b"SIZE ", b"SIZE 4 four 4"),
        (b"SIZE ", b"SIZE"),
        (b"COUNT ", b"COUNT 1 1.0 1"),
        (b"COUNT ", b"COUNT 1 -1 1"),
        (b"POINTS ", b"POINTS 5000.5"),
        (b"POINTS ", b"POINTS " + b"9" * 5000),  # past int()'s 4300-digit limit
    ],
)
def test_pcd_header_numbers_that_do_not_parse_name_the_line(
    tmp_path: Path, scan_pts, line: bytes, bad: bytes
) -> None:
    data = _pcd_bytes(tmp_path, scan_pts)
    i = data.index(b"\n" + line) + 1
    j = data.index(b"\n", i)
    (tmp_path / "bad.pcd").write_bytes(data[:i] + bad + data[j:])
    key = line.decode().strip()
    with pytest.raises(ScanFormatError, match=rf"bad.pcd: malformed PCD header line '{key}"):
        read_scan(tmp_path / "bad.pcd")


def test_pcd_size_and_count_of_different_lengths_are_refused(tmp_path: Path, scan_pts) -> None:
    data = _pcd_bytes(tmp_path, scan_pts)
    (tmp_path / "bad.pcd").write_bytes(data.replace(b"COUNT 1 1 1\n", b"COUNT 1 1\n", 1))
    with pytest.raises(ScanFormatError, match="3 SIZE values but 2 COUNT values"):
        read_scan(tmp_path / "bad.pcd")


def test_huge_counts_in_ply_and_pts_headers_are_format_errors(tmp_path: Path, scan_pts) -> None:
    pts = scan_pts[1]
    ply = write_scan(pts, tmp_path / "a.ply", ascii=True).read_bytes()
    n = str(len(pts)).encode()
    (tmp_path / "big.ply").write_bytes(ply.replace(b"vertex " + n, b"vertex " + b"9" * 5000, 1))
    with pytest.raises(
        ScanFormatError, match=r"malformed PLY header line 'element vertex 9+\.\.\.'"
    ):
        read_scan(tmp_path / "big.ply")
    text = write_scan(pts, tmp_path / "a.pts").read_bytes()
    (tmp_path / "big.pts").write_bytes(b"9" * 5000 + text[text.index(b"\n") :])
    with pytest.raises(ScanFormatError):
        read_scan(tmp_path / "big.pts")


# --- the binary PLY reader against independent readers --------------------------------------


def _ply(path: Path, fmt: str, props: list[tuple[str, str]], rows: np.ndarray,
         faces: np.ndarray | None = None) -> Path:  # fmt: skip
    """A PLY file written field by field with numpy (``rows``: a structured array)."""
    head = [f"ply\nformat {fmt} 1.0\ncomment by test_scan_io\nelement vertex {len(rows)}"]
    head += [f"property {t} {n}" for n, t in props]
    if faces is not None:
        head += [f"element face {len(faces)}", "property list uchar int vertex_indices"]
    head.append("end_header\n")
    out = "\n".join(head).encode()
    if fmt == "ascii":
        out += b"".join(" ".join(repr(float(v)) if isinstance(v, np.floating) else str(v)
                                 for v in r).encode() + b"\n" for r in rows)  # fmt: skip
        if faces is not None:
            out += b"".join(b"3 " + " ".join(map(str, f)).encode() + b"\n" for f in faces)
    else:
        end = "<" if fmt == "binary_little_endian" else ">"
        out += rows.astype(rows.dtype.newbyteorder(end)).tobytes()
        if faces is not None:
            fdt = np.dtype([("n", "u1"), ("i", end + "i4", (3,))])
            frec = np.zeros(len(faces), dtype=fdt)
            frec["n"], frec["i"] = 3, faces
            out += frec.tobytes()
    path.write_bytes(out)
    return path


_TYPES = {"double": "f8", "float": "f4", "uchar": "u1", "int": "i4", "ushort": "u2"}


def _rows(pts: np.ndarray, props: list[tuple[str, str]], rng: np.random.Generator) -> np.ndarray:
    rows = np.zeros(len(pts), dtype=[(n, _TYPES[t]) for n, t in props])
    for n, t in props:
        if n in "xyz":
            rows[n] = pts[:, "xyz".index(n)]
        elif t in ("double", "float"):
            rows[n] = rng.normal(size=len(pts))
        else:
            rows[n] = rng.integers(0, 200, size=len(pts))
    return rows


@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian", "ascii"])
@pytest.mark.parametrize(
    "props",
    [
        [("x", "double"), ("y", "double"), ("z", "double")],
        [("x", "float"), ("y", "float"), ("z", "float")],
        [("intensity", "ushort"), ("x", "double"), ("nx", "float"), ("y", "double"),
         ("z", "double"), ("red", "uchar"), ("green", "uchar"), ("blue", "uchar"), ("id", "int")],
    ],
    ids=["xyz-double", "xyz-float", "extra-properties"],
)  # fmt: skip
def test_ply_points_equal_the_file_and_open3d(
    tmp_path: Path, scan_pts, fmt: str, props: list[tuple[str, str]]
) -> None:
    """Binary little/big endian and ASCII, doubles, floats, extra properties in any order:
    the points are the file's numbers (as float64), the same as Open3D's reader gives."""
    import open3d as o3d

    rng = np.random.default_rng(11)
    pts = scan_pts[1]
    rows = _rows(pts, props, rng)
    p = _ply(tmp_path / "p.ply", fmt, props, rows)
    cloud = read_scan(tmp_path / "p.ply")
    want = np.column_stack([rows["x"], rows["y"], rows["z"]]).astype(np.float64)
    assert np.array_equal(cloud.points, want) and not cloud.mesh
    ref = np.asarray(o3d.io.read_point_cloud(str(p), format="ply").points)
    assert np.array_equal(cloud.points, ref)
    if fmt != "ascii":
        assert cloud.normals is None  # binary vertex-only: normals are not read
    with pytest.raises(ValueError, match="read-only"):
        cloud.points[0, 0] = 1.0


@pytest.mark.parametrize("fmt", ["binary_little_endian", "ascii"])
def test_ply_with_faces_is_a_sampled_mesh_like_open3d_reads_it(
    tmp_path: Path, scan_pts, fmt: str
) -> None:
    from core.scan.synth import jaw_mesh

    V, T = jaw_mesh(scan_pts[0])
    props = [("x", "float"), ("y", "float"), ("z", "float")]
    rows = _rows(V, props, np.random.default_rng(0))
    p = _ply(tmp_path / "m.ply", fmt, props, rows, T)
    cloud = read_scan(p)
    assert cloud.mesh and cloud.n_points >= 50_000 and cloud.normals is None
    # the same solid written by Open3D (float64) samples to the same surface
    ref = read_scan(write_mesh(V, T, tmp_path / "ref.ply"))
    assert ref.n_points == cloud.n_points
    np.testing.assert_allclose(cloud.points.mean(axis=0), ref.points.mean(axis=0), atol=1e-3)


@pytest.mark.parametrize("cut", [1, 24, 1000])
def test_truncated_binary_ply_is_a_format_error(tmp_path: Path, scan_pts, cut: int) -> None:
    p = write_scan(scan_pts[1], tmp_path / "t.ply")
    data = p.read_bytes()
    p.write_bytes(data[:-cut])
    with pytest.raises(ScanFormatError, match="truncated PLY"):
        read_scan(p)


def test_unknown_ply_property_type_is_a_format_error(tmp_path: Path, scan_pts) -> None:
    data = write_scan(scan_pts[1], tmp_path / "t.ply").read_bytes()
    (tmp_path / "t.ply").write_bytes(data.replace(b"property double z", b"property quad z", 1))
    with pytest.raises(ScanFormatError, match="unknown PLY property type 'quad'"):
        read_scan(tmp_path / "t.ply")
