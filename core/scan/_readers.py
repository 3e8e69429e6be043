"""The readers behind the scan-format registry of :mod:`core.scan.formats` (DESIGN.md §5 step 1).

One function per format, ``reader(source, tol) -> RawScan``. Each checks the file against its
own header (sizes, counts, truncation) and returns raw arrays; :func:`core.scan.formats.read_scan`
opens the file, dispatches through the registry and checks the values. A reader goes by the
format it was chosen for, never by the file's name: the service keeps uploads and blobs under
names without an extension.

Who parses what:

* point-cloud PLY, binary or ASCII, with any extra vertex properties: block by block into one
  array (:mod:`core.scan._chunked`; docs/decisions.md "PLY reading" has the measurement against
  ``plyfile``);
* E57: libE57Format through ``pye57`` (:mod:`core.scan._e57`);
* PCD, XYZ, PTS: Open3D's point-cloud reader, told the format explicitly;
* meshes (STL, OBJ, PLY with faces): Open3D's mesh reader, then seeded uniform sampling.

Open3D is lenient with broken files, so the header checks here are what turns a truncated or
malformed file into a :class:`~core.errors.ScanFormatError` that names the problem. Every number
read from a header goes through :func:`_count`, so a malformed one is such an error too.

Each format also has a counter, ``counter(source) -> int``: the number of points the reader will
hold, known before any point is parsed. PLY, PCD, binary STL and a PTS with its count line take
it from the header; XYZ, a PTS without one, ASCII STL and OBJ from one streaming pass over the
file in :data:`_CHUNK` blocks (memory independent of the file's size). The text checks use the
same pass (:func:`_text_stats`), so no reader builds a list of the file's lines.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from core.errors import ScanFormatError, ScanValueError
from core.scan._chunked import ascii_xyz, binary_xyz
from core.scan._open3d import open3d_core
from core.tolerances import Tolerances
from core.typed import Array

__all__ = [
    "HEAD_BYTES",
    "RawScan",
    "ScanCounter",
    "ScanReader",
    "ScanSource",
    "count_obj",
    "count_pcd",
    "count_ply",
    "count_pts",
    "count_stl",
    "count_xyz",
    "read_obj",
    "read_pcd",
    "read_ply",
    "read_pts",
    "read_stl",
    "read_xyz",
]

#: bytes of a file read before dispatching: every header must end within them
HEAD_BYTES = 1 << 20
_PCD_HEAD = 1 << 16
_STL_PROBE = 4096  # ASCII STL: "facet" near the start, "endsolid" near the end
_MAX_DIGITS = 18  # a header count longer than this is malformed (and would overflow int64)
_CHUNK = 1 << 20  # block size of the streaming passes over a file
_LINE_KEPT = 1 << 12  # bytes of a line the streaming pass keeps (for error messages)
#: bytes that are white space in a text scan (a line of only these is blank)
_WS = np.zeros(256, dtype=bool)
_WS[[9, 10, 11, 12, 13, 32]] = True


@dataclass(frozen=True, slots=True)
class ScanSource:
    """An opened scan file, as handed to a reader.

    Attributes
    ----------
    path : the file (its name may have any or no extension).
    name : the name used in error messages (the file's name).
    head : the first :data:`HEAD_BYTES` bytes (all of a smaller file), never empty.
    size : the file's size in bytes.
    scan_index : which scan of a multi-scan file (E57) to read, 0-based; None: all of them,
        merged in the file's frame. A single-scan format accepts only None or 0.
    """

    path: Path
    name: str
    head: bytes
    size: int
    scan_index: int | None = None


class RawScan(NamedTuple):
    """What a reader returns: points (n, 3) float64 (scanner units, a fresh array), normals as
    stored in the file or None, and whether the points were sampled from a mesh."""

    points: Array
    normals: Array | None
    mesh: bool


#: the reader of one registry entry: ``reader(source, tol) -> RawScan``
ScanReader = Callable[[ScanSource, Tolerances], RawScan]
#: the point counter of one registry entry: ``counter(source) -> int`` (module docstring)
ScanCounter = Callable[[ScanSource], int]


def _chunks(src: ScanSource, offset: int = 0) -> Iterator[bytes]:
    """The file from ``offset`` in blocks of :data:`_CHUNK` bytes."""
    try:
        with open(src.path, "rb") as fh:
            fh.seek(offset)
            while block := fh.read(_CHUNK):
                yield block
    except OSError as exc:
        raise ScanFormatError(f"{src.name}: cannot read the file ({exc.strerror or exc})") from None


class _TextStats(NamedTuple):
    """What one streaming pass learns of a text body: its non-blank lines, the first and the
    last of them (at most :data:`_LINE_KEPT` bytes each, None when there are none)."""

    lines: int
    first: bytes | None
    last: bytes | None


def _text_stats(src: ScanSource, offset: int = 0) -> _TextStats:
    """Count the non-blank lines of the file from ``offset`` in one pass of constant memory.

    A block is cut after its last newline (the rest is carried into the next block); in the
    part before, the newline positions and a running count of non-white bytes give each line's
    count of non-white bytes in a few numpy passes, with no per-line Python objects.
    """
    lines = 0
    first: bytes | None = None
    last: bytes | None = None
    carry = b""
    for block in _chunks(src, offset):
        buf = carry + block
        cut = buf.rfind(b"\n")
        if cut < 0:
            carry = buf if len(buf) <= _LINE_KEPT else buf[:_LINE_KEPT] + b"x"
            continue
        body, carry = buf[: cut + 1], buf[cut + 1 :]
        arr = np.frombuffer(body, dtype=np.uint8)
        nl = np.flatnonzero(arr == 0x0A)
        solid = np.zeros(len(arr) + 1, dtype=np.int32)
        np.cumsum(~_WS[arr], out=solid[1:])
        starts = np.empty_like(nl)
        starts[0] = 0
        starts[1:] = nl[:-1] + 1
        full = np.flatnonzero(solid[nl] - solid[starts] > 0)
        if len(full) == 0:
            continue
        lines += len(full)
        if first is None:
            i = int(full[0])
            first = body[int(starts[i]) : int(nl[i])][:_LINE_KEPT]
        j = int(full[-1])
        last = body[int(starts[j]) : int(nl[j])][:_LINE_KEPT]
    if carry.strip():
        lines += 1
        first = carry[:_LINE_KEPT] if first is None else first
        last = carry[:_LINE_KEPT]
    return _TextStats(lines, first, last)


def _count_token(src: ScanSource, token: bytes) -> int:
    """Occurrences of ``token`` in the file, in one pass of constant memory."""
    n = 0
    tail = b""
    for block in _chunks(src):
        buf = tail + block
        n += buf.count(token)
        # keep fewer bytes than the token: an occurrence is never counted twice
        tail = buf[-(len(token) - 1) :] if len(token) > 1 else b""
    return n


def _count(token: str | bytes) -> int | None:
    """A non-negative header count written in ASCII digits, else None."""
    if isinstance(token, bytes):
        token = token.decode("ascii", "replace")
    token = token.strip()
    if not (token.isascii() and token.isdigit() and len(token) <= _MAX_DIGITS):
        return None
    return int(token)


def _shown(line: str, limit: int = 60) -> str:
    """A header line for an error message (repr, cut to ``limit`` characters)."""
    line = line.strip()
    return repr(line if len(line) <= limit else line[:limit] + "...")


# --- Open3D adapters ------------------------------------------------------------------------


def _o3d_points(src: ScanSource, fmt: str) -> RawScan:
    """Points (and stored normals) by Open3D's point-cloud reader, the format given explicitly."""
    o3d = open3d_core()

    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        pc = o3d.io.read_point_cloud(
            src.path, format=fmt, remove_nan_points=False, remove_infinite_points=False
        )
    pts = np.array(pc.points, dtype=np.float64)
    nrm = np.array(pc.normals, dtype=np.float64) if pc.has_normals() else None
    return RawScan(pts, nrm, False)


@contextmanager
def _with_suffix(path: Path, ext: str) -> Iterator[Path]:
    """``path`` under a name ending in ``ext``, for the duration of the block.

    Open3D's ``read_triangle_mesh`` has no format argument: it picks its parser by the file
    name's suffix, and an upload or a blob has none ("the mesh holds no triangles"). We could
    parse STL, OBJ and PLY meshes ourselves, but the sampled points must stay those of Open3D's
    parse (its vertex order, OBJ polygon triangulation, PLY list handling), or every stored
    mesh result would change. So Open3D reads a hard link named ``scan<ext>`` in a private
    temporary directory: no bytes are copied and the inode stays alive while it reads. Across
    file systems (the data directory is rarely on the temp file system) a symbolic link does
    the same; only where neither can be made is the file copied.
    """
    if path.suffix.lower() == ext:
        yield path
        return
    with tempfile.TemporaryDirectory(prefix="jawqc-scan-") as tmp:
        alias = Path(tmp) / f"scan{ext}"
        try:
            os.link(path, alias)
        except OSError:
            try:
                os.symlink(path.resolve(), alias)
            except OSError:
                shutil.copyfile(path, alias)
        yield alias


def _o3d_mesh(src: ScanSource, ext: str, tol: Tolerances) -> RawScan:
    """A mesh read by Open3D (as a file ending in ``ext``), sampled uniformly with seed 0.

    The number of points is the surface area times ``tol.mesh_sample_density``, clipped to
    ``[tol.mesh_min_points, tol.mesh_max_points]``; the same file gives the same points.
    """
    o3d = open3d_core()

    with (
        _with_suffix(src.path, ext) as named,
        o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error),
    ):
        m = o3d.io.read_triangle_mesh(named)
    if len(m.triangles) == 0:
        raise ScanFormatError(f"{src.name}: the mesh holds no triangles (unreadable or truncated)")
    verts = np.asarray(m.vertices)
    if not np.isfinite(verts).all():
        bad = int((~np.isfinite(verts).all(axis=1)).sum())
        raise ScanValueError(f"{src.name}: {bad} mesh vertices have NaN or infinite coordinates")
    area = float(m.get_surface_area())
    n = int(np.clip(area * tol.mesh_sample_density, tol.mesh_min_points, tol.mesh_max_points))
    o3d.utility.random.seed(0)
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        pc = m.sample_points_uniformly(number_of_points=n)
    return RawScan(np.array(pc.points, dtype=np.float64), None, True)


# --- PLY ------------------------------------------------------------------------------------

_PLY_SIZES = {
    "char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2,
    "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4,
    "double": 8, "float64": 8,
}  # fmt: skip
_NP_TYPES = {
    "char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "i2", "ushort": "u2",
    "int16": "i2", "uint16": "u2", "int": "i4", "uint": "u4", "int32": "i4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip


class _PlyHeader(NamedTuple):
    fmt: str  # ascii | binary_little_endian | binary_big_endian
    length: int  # bytes up to and including the end_header line
    elements: list[tuple[str, int, list[str]]]  # (name, count, property types)
    names: dict[str, list[str]]  # element -> property names


def _ply_header(head: bytes, name: str) -> _PlyHeader:
    if not (head.startswith(b"ply\n") or head.startswith(b"ply\r\n")):
        raise ScanFormatError(f"{name}: not a PLY file (no 'ply' magic)")
    m = re.search(rb"end_header\r?\n", head[:HEAD_BYTES])
    if m is None:
        raise ScanFormatError(f"{name}: PLY header is truncated (no end_header)")
    fmt = ""
    elements: list[tuple[str, int, list[str]]] = []
    names: dict[str, list[str]] = {}
    for raw in head[: m.start()].decode("ascii", "replace").splitlines()[1:]:
        tok = raw.split()
        if not tok or tok[0] in ("comment", "obj_info"):
            continue
        if tok[0] == "format" and len(tok) >= 2:
            fmt = tok[1]
        elif tok[0] == "element" and len(tok) == 3 and (count := _count(tok[2])) is not None:
            elements.append((tok[1], count, []))
        elif tok[0] == "property" and elements:
            elements[-1][2].append(" ".join(tok[1:-1]))
            names.setdefault(elements[-1][0], []).append(tok[-1])
        else:
            raise ScanFormatError(f"{name}: malformed PLY header line {_shown(raw)}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ScanFormatError(f"{name}: unknown PLY format {fmt!r}")
    return _PlyHeader(fmt, m.end(), elements, names)


def _check_ascii_ply_lines(src: ScanSource, hdr: _PlyHeader) -> None:
    """Enough non-blank data lines for every element (one streaming pass; a mesh, whose
    vertices Open3D parses)."""
    lines = _text_stats(src, hdr.length).lines
    need = sum(e[1] for e in hdr.elements)
    if lines < need:
        raise ScanFormatError(
            f"{src.name}: truncated PLY: {lines} data lines, header declares {need}"
        )


def _check_binary_ply(size: int, hdr: _PlyHeader, name: str) -> None:
    need = 0
    for el, count, props in hdr.elements:
        if any(p.startswith("list") for p in props):
            parts = props[0].split()
            if el == "face" and len(parts) == 3:
                need += count * (_PLY_SIZES.get(parts[1], 1) + 3 * _PLY_SIZES.get(parts[2], 4))
            continue
        try:
            need += count * sum(_PLY_SIZES[p] for p in props)
        except KeyError as exc:
            raise ScanFormatError(f"{name}: unknown PLY property type {exc.args[0]!r}") from None
    body = size - hdr.length
    if body < need:
        raise ScanFormatError(
            f"{name}: truncated PLY: {body} data bytes, header needs at least {need}"
        )


def _vertex_layout(hdr: _PlyHeader) -> tuple[list[str], list[str]] | None:
    """(property names, types) of a point-cloud PLY's vertex element when the block readers
    can take it (the first element, scalar properties only, x, y and z among them), else None."""
    if not hdr.elements or hdr.elements[0][0] != "vertex":
        return None
    props, types = hdr.names.get("vertex", []), hdr.elements[0][2]
    if any(t not in _NP_TYPES for t in types) or not {"x", "y", "z"} <= set(props):
        return None
    return props, types


def _binary_vertices(src: ScanSource, hdr: _PlyHeader) -> Array | None:
    """(n, 3) x, y, z of a binary point-cloud PLY, read block by block into one array (any
    extra vertex properties - normals, colour, intensity - are skipped), else None."""
    layout = _vertex_layout(hdr)
    if layout is None:
        return None
    end = "<" if hdr.fmt == "binary_little_endian" else ">"
    dt = np.dtype([(nm, end + _NP_TYPES[t]) for nm, t in zip(*layout, strict=True)])
    return binary_xyz(src.path, src.name, hdr.length, dt, hdr.elements[0][1], "PLY")


def _ascii_vertices(src: ScanSource, hdr: _PlyHeader) -> Array | None:
    """(n, 3) x, y, z of an ASCII point-cloud PLY, parsed block by block (records of as many
    numbers as the vertex element has properties), else None."""
    layout = _vertex_layout(hdr)
    if layout is None:
        return None
    props = layout[0]
    cols = (props.index("x"), props.index("y"), props.index("z"))
    return ascii_xyz(src.path, src.name, hdr.length, hdr.elements[0][1], len(props), cols, "PLY")


def read_ply(src: ScanSource, tol: Tolerances) -> RawScan:
    """PLY, ASCII or binary; with a ``face`` element a mesh (sampled), else a point cloud.

    Point clouds (binary or ASCII) are read block by block into one (n, 3) array
    (:mod:`core.scan._chunked`: peak memory the points plus a constant); their extra vertex
    properties (normals, colour, intensity, ...) are skipped, unused by the pipeline. A vertex
    element the block readers cannot take (list properties, not the first element) goes to
    Open3D's reader, which keeps the normals.
    """
    hdr = _ply_header(src.head, src.name)
    counts = {e[0]: e[1] for e in hdr.elements}
    if counts.get("vertex", 0) == 0:
        raise ScanFormatError(f"{src.name}: the PLY header declares no vertices")
    if hdr.fmt != "ascii":
        _check_binary_ply(src.size, hdr, src.name)
    if counts.get("face", 0) > 0:
        if hdr.fmt == "ascii":
            _check_ascii_ply_lines(src, hdr)
        return _o3d_mesh(src, ".ply", tol)
    reader = _ascii_vertices if hdr.fmt == "ascii" else _binary_vertices
    if (pts := reader(src, hdr)) is not None:
        return RawScan(pts, None, False)
    if hdr.fmt == "ascii":
        _check_ascii_ply_lines(src, hdr)
    return _o3d_points(src, "ply")


def count_ply(src: ScanSource) -> int:
    """The vertex count of the PLY header (points, or a mesh's vertices)."""
    hdr = _ply_header(src.head, src.name)
    return sum(count for el, count, _ in hdr.elements if el == "vertex")


# --- PCD ------------------------------------------------------------------------------------


def _pcd_numbers(head: str, key: str, name: str, one: bool = False) -> list[int] | None:
    """The whole numbers of the header line ``key`` (None when the line is absent); ``one``:
    exactly one number."""
    m = re.search(rf"^{key}(?:[ \t]+(.*))?$", head, re.M)
    if m is None:
        return None
    values = [_count(t) for t in (m.group(1) or "").split()]
    if not values or any(v is None for v in values) or (one and len(values) != 1):
        what = "one whole number" if one else "whole numbers, one per field"
        raise ScanFormatError(
            f"{name}: malformed PCD header line {_shown(m.group(0))} ({key} takes {what})"
        )
    return [v for v in values if v is not None]


class _PcdHeader(NamedTuple):
    text: str  # the header up to the DATA line
    kind: str  # ascii | binary | binary_compressed
    length: int  # bytes up to and including the DATA line
    points: int  # POINTS


def _pcd_header(src: ScanSource) -> _PcdHeader:
    name = src.name
    m = re.search(rb"^DATA\s+(\S+)[^\n]*\n", src.head[:_PCD_HEAD], re.M)
    if m is None:
        raise ScanFormatError(f"{name}: PCD header is truncated or malformed (no DATA line)")
    head = src.head[: m.start()].decode("ascii", "replace")
    points = _pcd_numbers(head, "POINTS", name, one=True)
    if points is None:
        raise ScanFormatError(f"{name}: PCD header has no POINTS line")
    if points[0] == 0:
        raise ScanFormatError(f"{name}: the PCD header declares no points")
    return _PcdHeader(head, m.group(1).decode("ascii", "replace"), m.end(), points[0])


def count_pcd(src: ScanSource) -> int:
    """The POINTS count of the PCD header."""
    return _pcd_header(src).points


def read_pcd(src: ScanSource, tol: Tolerances) -> RawScan:
    """PCD (Point Cloud Library), ascii, binary or binary_compressed; sizes and counts checked."""
    name = src.name
    hdr = _pcd_header(src)
    head, kind, n = hdr.text, hdr.kind, hdr.points
    if kind == "ascii":
        lines = _text_stats(src, hdr.length).lines
        if lines < n:
            raise ScanFormatError(f"{name}: truncated PCD: {lines} data lines, header declares {n}")
    elif kind == "binary":
        sizes = _pcd_numbers(head, "SIZE", name)
        if sizes is None:
            raise ScanFormatError(f"{name}: PCD header has no SIZE line")
        counts = _pcd_numbers(head, "COUNT", name) or [1] * len(sizes)
        if len(counts) != len(sizes):
            raise ScanFormatError(
                f"{name}: malformed PCD header: {len(sizes)} SIZE values but {len(counts)} COUNT values"
            )
        need = n * sum(s * c for s, c in zip(sizes, counts, strict=True))
        body_bytes = src.size - hdr.length
        if body_bytes < need:
            raise ScanFormatError(f"{name}: truncated PCD: {body_bytes} data bytes, need {need}")
    return _o3d_points(src, "pcd")


# --- text -----------------------------------------------------------------------------------


def _check_text(stats: _TextStats, name: str, n_read: int, pts_header: bool) -> None:
    lines, last = stats.lines, stats.last
    if pts_header and lines and stats.first is not None and len(stats.first.split()) == 1:
        count = _count(stats.first)
        declared = -1 if count is None else count
        lines -= 1
        got = min(n_read, lines)
        if declared >= 0 and got < declared:
            raise ScanFormatError(
                f"{name}: truncated PTS: {got} points, header declares {declared}"
            )
    if lines and last is not None and len(last.split()) < 3:
        raise ScanFormatError(f"{name}: truncated: the last line {last[:40]!r} is not 'x y z'")
    if n_read < lines:
        raise ScanFormatError(
            f"{name}: {lines - n_read} of {lines} lines are not 'x y z' points (truncated or malformed)"
        )


def _read_text(src: ScanSource, fmt: str) -> RawScan:
    raw = _o3d_points(src, fmt)
    _check_text(_text_stats(src), src.name, len(raw.points), fmt == "pts")
    return raw


def count_xyz(src: ScanSource) -> int:
    """The non-blank lines of the file (one streaming pass)."""
    return _text_stats(src).lines


def count_pts(src: ScanSource) -> int:
    """The count line of a PTS file when it has one, else its non-blank lines (streamed)."""
    for line in src.head.split(b"\n", 64)[:64]:
        tok = line.split()
        if not tok:
            continue
        if len(tok) == 1 and (declared := _count(tok[0])) is not None:
            return declared
        break
    return _text_stats(src).lines


def read_xyz(src: ScanSource, tol: Tolerances) -> RawScan:
    """Text, one ``x y z`` per line (Open3D); every line must be a point."""
    return _read_text(src, "xyz")


def read_pts(src: ScanSource, tol: Tolerances) -> RawScan:
    """Text with an optional point-count first line (checked), then ``x y z [i [r g b]]``."""
    return _read_text(src, "pts")


# --- meshes ---------------------------------------------------------------------------------


def _check_stl(src: ScanSource) -> None:
    name, head, size = src.name, src.head, src.size
    if _ascii_stl(src):
        try:
            with open(src.path, "rb") as fh:
                fh.seek(max(0, size - _STL_PROBE))
                tail = fh.read()
        except OSError as exc:
            raise ScanFormatError(f"{name}: cannot read the file ({exc.strerror or exc})") from None
        if b"endsolid" not in tail:
            raise ScanFormatError(f"{name}: truncated ASCII STL (no endsolid)")
        return
    if size < 84:
        raise ScanFormatError(f"{name}: truncated STL ({size} bytes)")
    n = int(np.frombuffer(head[80:84], dtype="<u4")[0])
    if n == 0:
        raise ScanFormatError(f"{name}: the STL holds no triangles")
    if size < 84 + 50 * n:
        raise ScanFormatError(f"{name}: truncated binary STL: {size} bytes, {84 + 50 * n} declared")


def _ascii_stl(src: ScanSource) -> bool:
    return src.head[:5].lower() == b"solid" and b"facet" in src.head[:_STL_PROBE]


def count_stl(src: ScanSource) -> int:
    """Three vertices per triangle: the binary header's triangle count, or the ``vertex``
    lines of an ASCII STL (streamed). (The inspection samples ``tol.mesh_*`` points from it.)"""
    if _ascii_stl(src):
        return _count_token(src, b"vertex")
    _check_stl(src)
    return 3 * int(np.frombuffer(src.head[80:84], dtype="<u4")[0])


def count_obj(src: ScanSource) -> int:
    """The vertex (``v``) lines of an OBJ file (streamed)."""
    first = src.head.lstrip()[:2]
    return int(first in (b"v ", b"v\t")) + _count_token(src, b"\nv ") + _count_token(src, b"\nv\t")


def read_stl(src: ScanSource, tol: Tolerances) -> RawScan:
    """STL mesh, ASCII or binary (size checked against the triangle count), sampled."""
    _check_stl(src)
    return _o3d_mesh(src, ".stl", tol)


def read_obj(src: ScanSource, tol: Tolerances) -> RawScan:
    """Wavefront OBJ mesh, sampled."""
    return _o3d_mesh(src, ".obj", tol)
