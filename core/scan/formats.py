"""Reading and writing jaw scans (DESIGN.md §5 step 1).

Formats: PLY (ASCII and binary; with faces it is a mesh), PCD (ascii/binary/compressed),
XYZ / PTS text, STL and OBJ meshes. Meshes are sampled to points (seeded, so the same file
gives the same cloud). Open3D does the parsing (imported lazily); it is lenient with broken
files, so this module checks headers, sizes and counts itself and raises

* :class:`~core.errors.ScanFormatError` - missing, unreadable, truncated, empty or unknown;
* :class:`~core.errors.ScanValueError` - NaN / inf coordinates;
* :class:`~core.errors.InsufficientPointsError` - fewer than ``tol.min_scan_points``;
* :class:`~core.errors.ScanUnitsError` / :class:`~core.errors.ScanExtentError` from
  :func:`check_scan_extent` (metres or inches instead of mm / not this jaw at all).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from core.errors import (
    InsufficientPointsError,
    ScanExtentError,
    ScanFormatError,
    ScanUnitsError,
    ScanValueError,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points3D

__all__ = [
    "FORMATS",
    "GENERIC_MEDIA_TYPES",
    "SCAN_FORMATS",
    "ScanCloud",
    "ScanFormat",
    "check_scan_extent",
    "file_extensions",
    "format_for_media_type",
    "format_for_path",
    "format_names",
    "raw_media_types",
    "read_scan",
    "scan_format",
    "scan_from_points",
    "write_mesh",
    "write_scan",
]


@dataclass(frozen=True, slots=True)
class ScanFormat:
    """One entry of the scan-format registry: everything else derives from :data:`SCAN_FORMATS`.

    Attributes
    ----------
    name : the format's name (``read_scan(fmt=...)``, the API's ``format``, ``--scan-format``).
    extensions : file-name suffixes, lower case with the dot, the first one canonical.
    media_types : MIME types of a raw upload that imply this format (may be empty).
    content : ``"points"``, ``"mesh"`` or ``"points-or-mesh"`` (PLY: a mesh when it has faces).
    multi_scan : True when one file can carry several scans (merged on reading).
    description : one line for people (CLI help, API docs).
    """

    name: str
    extensions: tuple[str, ...]
    media_types: tuple[str, ...]
    content: Literal["points", "mesh", "points-or-mesh"]
    multi_scan: bool
    description: str


#: The registry of readable scan formats, in the order they are listed to people.
SCAN_FORMATS: tuple[ScanFormat, ...] = (
    ScanFormat("ply", (".ply",), ("application/x-ply",), "points-or-mesh", False,
               "PLY, ASCII or binary; with faces it is a mesh"),
    ScanFormat("pcd", (".pcd",), ("application/x-pcd",), "points", False,
               "Point Cloud Library PCD, ascii/binary/binary_compressed"),
    ScanFormat("xyz", (".xyz",), (), "points", False, "text, one 'x y z' per line"),
    ScanFormat("pts", (".pts",), (), "points", False,
               "text with an optional point-count first line"),
    ScanFormat("stl", (".stl",), ("model/stl", "application/sla"), "mesh", False,
               "STL mesh, ASCII or binary (sampled to points)"),
    ScanFormat("obj", (".obj",), ("model/obj",), "mesh", False,
               "Wavefront OBJ mesh (sampled to points)"),
)  # fmt: skip

#: raw-body media types that name no format (give ``format`` or a file name with its extension)
GENERIC_MEDIA_TYPES: tuple[str, ...] = ("application/octet-stream", "text/plain")


def format_names() -> tuple[str, ...]:
    """The registered format names, in registry order."""
    return tuple(f.name for f in SCAN_FORMATS)


def scan_format(name: str) -> ScanFormat:
    """The registry entry called ``name`` (case-insensitive, a leading dot ignored).

    Raises
    ------
    ScanFormatError
        No such format (the message lists the known ones).
    """
    key = name.lower().lstrip(".")
    for f in SCAN_FORMATS:
        if f.name == key:
            return f
    raise ScanFormatError(f"unknown scan format {name!r} (known: {', '.join(format_names())})")


def format_for_path(path: str | Path) -> ScanFormat | None:
    """The format a file name's extension names (the longest matching suffix), else None."""
    low = Path(path).name.lower()
    best: tuple[int, ScanFormat] | None = None
    for f in SCAN_FORMATS:
        for ext in f.extensions:
            if low.endswith(ext) and (best is None or len(ext) > best[0]):
                best = (len(ext), f)
    return None if best is None else best[1]


def format_for_media_type(media_type: str) -> ScanFormat | None:
    """The format a raw upload's media type implies (None for generic or unknown types)."""
    mt = media_type.split(";")[0].strip().lower()
    for f in SCAN_FORMATS:
        if mt in f.media_types:
            return f
    return None


def raw_media_types() -> tuple[str, ...]:
    """Every media type accepted as a raw scan body: the generic ones, then each format's."""
    out = list(GENERIC_MEDIA_TYPES)
    for f in SCAN_FORMATS:
        out.extend(m for m in f.media_types if m not in out)
    return tuple(out)


def file_extensions() -> tuple[str, ...]:
    """Every registered extension, in registry order (a file picker's filter)."""
    return tuple(e for f in SCAN_FORMATS for e in f.extensions)


#: extension -> format name (derived from :data:`SCAN_FORMATS`; kept for the readers below).
FORMATS: dict[str, str] = {e: f.name for f in SCAN_FORMATS for e in f.extensions}

_PLY_SIZES = {
    "char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2,
    "uint16": 2, "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4,
    "double": 8, "float64": 8,
}  # fmt: skip


@dataclass(frozen=True, slots=True)
class ScanCloud:
    """A scan as points in the scanner's frame.

    Attributes
    ----------
    points : (n, 3) float64, scanner units (mm expected), read-only.
    normals : (n, 3) float64 or None (as stored in the file; unused by the pipeline).
    fmt : format name (``FORMATS`` values), ``"array"`` when built from memory.
    source : file path as given, ``""`` for arrays.
    mesh : True when the points were sampled from a mesh.
    """

    points: Points3D
    normals: Points3D | None
    fmt: str
    source: str
    mesh: bool

    @property
    def n_points(self) -> int:
        """Number of points."""
        return int(self.points.shape[0])


def scan_from_points(points: Points3D, tol: Tolerances = DEFAULT_TOL) -> ScanCloud:
    """Validate (n, 3) points from memory and wrap them (same checks as a file)."""
    pts = np.array(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ScanFormatError(f"points must have shape (n, 3), got {pts.shape}")
    _check_values(pts, "array", tol)
    pts.setflags(write=False)
    return ScanCloud(pts, None, "array", "", False)


def _check_values(pts: Array, name: str, tol: Tolerances) -> None:
    if len(pts) == 0:
        raise ScanFormatError(f"{name}: the scan holds no points")
    bad = ~np.isfinite(pts).all(axis=1)
    nbad = int(bad.sum())
    if nbad:
        raise ScanValueError(
            f"{name}: {nbad} of {len(pts)} points have NaN or infinite coordinates"
        )
    if len(pts) < tol.min_scan_points:
        raise InsufficientPointsError(
            f"{name}: {len(pts)} points, at least {tol.min_scan_points} are needed"
        )


def _fmt_of(path: Path, fmt: str | None) -> str:
    if fmt is not None:
        f = fmt.lower().lstrip(".")
        if f not in FORMATS.values():
            raise ScanFormatError(
                f"unknown scan format {fmt!r} (known: {', '.join(sorted(set(FORMATS.values())))})"
            )
        return f
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise ScanFormatError(
            f"{path.name}: unknown scan format {ext or '(no extension)'!r} "
            f"(known: {', '.join(sorted(FORMATS))})"
        )
    return FORMATS[ext]


def _ply_header(
    data: bytes, name: str
) -> tuple[str, int, list[tuple[str, int, list[str]]], dict[str, list[str]]]:
    """(format, header length, elements [(name, count, property types)], property names)."""
    if not (data.startswith(b"ply\n") or data.startswith(b"ply\r\n")):
        raise ScanFormatError(f"{name}: not a PLY file (no 'ply' magic)")
    m = re.search(rb"end_header\r?\n", data[: 1 << 20])
    if m is None:
        raise ScanFormatError(f"{name}: PLY header is truncated (no end_header)")
    fmt = ""
    elements: list[tuple[str, int, list[str]]] = []
    names: dict[str, list[str]] = {}
    for raw in data[: m.start()].decode("ascii", "replace").splitlines()[1:]:
        tok = raw.split()
        if not tok or tok[0] in ("comment", "obj_info"):
            continue
        if tok[0] == "format" and len(tok) >= 2:
            fmt = tok[1]
        elif tok[0] == "element" and len(tok) == 3 and tok[2].isdigit():
            elements.append((tok[1], int(tok[2]), []))
        elif tok[0] == "property" and elements:
            elements[-1][2].append(" ".join(tok[1:-1]))
            names.setdefault(elements[-1][0], []).append(tok[-1])
        else:
            raise ScanFormatError(f"{name}: malformed PLY header line {raw!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ScanFormatError(f"{name}: unknown PLY format {fmt!r}")
    return fmt, m.end(), elements, names


def _check_ply(data: bytes, name: str) -> bool:
    """Validate a PLY file's size against its header; True when it has faces (a mesh)."""
    fmt, hlen, elements, _ = _ply_header(data, name)
    counts = {e[0]: e[1] for e in elements}
    nv, nf = counts.get("vertex", 0), counts.get("face", 0)
    if nv == 0:
        raise ScanFormatError(f"{name}: the PLY header declares no vertices")
    body = data[hlen:]
    if fmt == "ascii":
        lines = body.count(b"\n") + (0 if body.endswith(b"\n") or not body else 1)
        need = sum(e[1] for e in elements)
        if lines < need:
            raise ScanFormatError(
                f"{name}: truncated PLY: {lines} data lines, header declares {need}"
            )
        if nf == 0:
            first = body.split(b"\n", nv)[:nv]
            last = first[-1].split() if first else []
            nprops = len(elements[[e[0] for e in elements].index("vertex")][2])
            if len(last) < nprops:
                raise ScanFormatError(
                    f"{name}: truncated PLY: last vertex line has {len(last)} of {nprops} values"
                )
        return nf > 0
    need_b = 0
    for el, count, props in elements:
        if any(p.startswith("list") for p in props):
            parts = props[0].split()
            if el == "face" and len(parts) == 3:
                need_b += count * (_PLY_SIZES.get(parts[1], 1) + 3 * _PLY_SIZES.get(parts[2], 4))
            continue
        try:
            need_b += count * sum(_PLY_SIZES[p] for p in props)
        except KeyError as exc:
            raise ScanFormatError(f"{name}: unknown PLY property type {exc.args[0]!r}") from None
    if len(body) < need_b:
        raise ScanFormatError(
            f"{name}: truncated PLY: {len(body)} data bytes, header needs at least {need_b}"
        )
    return nf > 0


_NP_TYPES = {
    "char": "i1", "uchar": "u1", "int8": "i1", "uint8": "u1", "short": "i2", "ushort": "u2",
    "int16": "i2", "uint16": "u2", "int": "i4", "uint": "u4", "int32": "i4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip


def _fast_binary_ply(data: bytes, name: str) -> Array | None:
    """(n, 3) x, y, z of a vertex-only binary PLY straight from the bytes (numpy), else None.

    Open3D's reader costs ~0.1 s per million points; the header was validated already, so
    a plain structured view of the vertex block gives the same numbers faster.
    """
    fmt, hlen, elements, names = _ply_header(data, name)
    props = names.get("vertex", [])
    if fmt == "ascii" or len(elements) != 1 or elements[0][0] != "vertex":
        return None
    types = elements[0][2]
    if any(t not in _NP_TYPES for t in types) or not {"x", "y", "z"} <= set(props):
        return None
    end = "<" if fmt == "binary_little_endian" else ">"
    dt = np.dtype([(nm, end + _NP_TYPES[t]) for nm, t in zip(props, types, strict=True)])
    rec = np.frombuffer(data, dtype=dt, count=elements[0][1], offset=hlen)
    return np.column_stack([rec["x"], rec["y"], rec["z"]]).astype(np.float64)


def _check_pcd(data: bytes, name: str) -> None:
    m = re.search(rb"^DATA\s+(\S+)[^\n]*\n", data[: 1 << 16], re.M)
    if m is None:
        raise ScanFormatError(f"{name}: PCD header is truncated or malformed (no DATA line)")
    head = data[: m.start()].decode("ascii", "replace")
    kind = m.group(1).decode()
    pts = re.search(r"^POINTS\s+(\d+)", head, re.M)
    if pts is None:
        raise ScanFormatError(f"{name}: PCD header has no POINTS line")
    n = int(pts.group(1))
    if n == 0:
        raise ScanFormatError(f"{name}: the PCD header declares no points")
    body = data[m.end() :]
    if kind == "ascii":
        lines = len([ln for ln in body.split(b"\n") if ln.strip()])
        if lines < n:
            raise ScanFormatError(f"{name}: truncated PCD: {lines} data lines, header declares {n}")
    elif kind == "binary":
        size = re.search(r"^SIZE\s+(.+)$", head, re.M)
        count = re.search(r"^COUNT\s+(.+)$", head, re.M)
        if size is None:
            raise ScanFormatError(f"{name}: PCD header has no SIZE line")
        sizes = [int(s) for s in size.group(1).split()]
        counts = [int(c) for c in count.group(1).split()] if count else [1] * len(sizes)
        need = n * sum(s * c for s, c in zip(sizes, counts, strict=False))
        if len(body) < need:
            raise ScanFormatError(f"{name}: truncated PCD: {len(body)} data bytes, need {need}")


def _check_text(data: bytes, name: str, n_read: int, pts_header: bool) -> None:
    lines = [ln for ln in data.split(b"\n") if ln.strip()]
    if pts_header and lines and len(lines[0].split()) == 1:
        declared = int(lines[0]) if lines[0].strip().isdigit() else -1
        lines = lines[1:]
        got = min(n_read, len(lines))
        if declared >= 0 and got < declared:
            raise ScanFormatError(
                f"{name}: truncated PTS: {got} points, header declares {declared}"
            )
    if lines and len(lines[-1].split()) < 3:
        raise ScanFormatError(f"{name}: truncated: the last line {lines[-1][:40]!r} is not 'x y z'")
    if n_read < len(lines):
        raise ScanFormatError(
            f"{name}: {len(lines) - n_read} of {len(lines)} lines are not 'x y z' points (truncated or malformed)"
        )


def _check_stl(data: bytes, name: str) -> None:
    if data[:5].lower() == b"solid" and b"facet" in data[:4096]:
        if b"endsolid" not in data[-4096:]:
            raise ScanFormatError(f"{name}: truncated ASCII STL (no endsolid)")
        return
    if len(data) < 84:
        raise ScanFormatError(f"{name}: truncated STL ({len(data)} bytes)")
    n = int(np.frombuffer(data[80:84], dtype="<u4")[0])
    if n == 0:
        raise ScanFormatError(f"{name}: the STL holds no triangles")
    if len(data) < 84 + 50 * n:
        raise ScanFormatError(
            f"{name}: truncated binary STL: {len(data)} bytes, {84 + 50 * n} declared"
        )


def read_scan(path: str | Path, fmt: str | None = None, tol: Tolerances = DEFAULT_TOL) -> ScanCloud:
    """Read a scan file into a validated :class:`ScanCloud` (DESIGN.md §5 step 1).

    Parameters
    ----------
    path : the file. Its extension names the format unless ``fmt`` is given.
    fmt : one of ``ply, pcd, xyz, pts, stl, obj``.
    tol : ``min_scan_points``, ``mesh_sample_density``, ``mesh_max_points``.

    Raises
    ------
    ScanFormatError, ScanValueError, InsufficientPointsError
    """
    import open3d as o3d

    p = Path(path)
    name = p.name
    kind = _fmt_of(p, fmt)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ScanFormatError(f"{name}: cannot read the file ({exc.strerror or exc})") from None
    if not data:
        raise ScanFormatError(f"{name}: the file is empty")
    mesh = kind in ("stl", "obj")
    if kind == "ply":
        mesh = _check_ply(data, name)
    elif kind == "pcd":
        _check_pcd(data, name)
    elif kind == "stl":
        _check_stl(data, name)
    if kind == "ply" and not mesh:
        fast = _fast_binary_ply(data, name)
        if fast is not None:
            _check_values(fast, name, tol)
            fast.setflags(write=False)
            return ScanCloud(fast, None, kind, os.fspath(path), False)
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        if mesh:
            m = o3d.io.read_triangle_mesh(p)
            if len(m.triangles) == 0:
                raise ScanFormatError(
                    f"{name}: the mesh holds no triangles (unreadable or truncated)"
                )
            verts = np.asarray(m.vertices)
            if not np.isfinite(verts).all():
                bad = int((~np.isfinite(verts).all(axis=1)).sum())
                raise ScanValueError(
                    f"{name}: {bad} mesh vertices have NaN or infinite coordinates"
                )
            area = float(m.get_surface_area())
            n = int(
                np.clip(area * tol.mesh_sample_density, tol.mesh_min_points, tol.mesh_max_points)
            )
            o3d.utility.random.seed(0)
            pc = m.sample_points_uniformly(number_of_points=n)
        else:
            pc = o3d.io.read_point_cloud(
                p, format=kind, remove_nan_points=False, remove_infinite_points=False
            )
    pts = np.asarray(pc.points, dtype=np.float64)
    if kind in ("xyz", "pts"):
        _check_text(data, name, len(pts), kind == "pts")
    if len(pts) == 0:
        raise ScanFormatError(f"{name}: no points could be read (unreadable, truncated or empty)")
    _check_values(pts, name, tol)
    pts = np.array(pts)
    pts.setflags(write=False)
    nrm: Array | None = None
    if pc.has_normals() and not mesh:
        nrm = np.array(pc.normals, dtype=np.float64)
        nrm.setflags(write=False)
    return ScanCloud(pts, nrm, kind, os.fspath(path), mesh)


def check_scan_extent(
    points: Points3D, nominal_extent: float, tol: Tolerances = DEFAULT_TOL
) -> float:
    """Check that the scan's size fits a jaw of bounding-box diagonal ``nominal_extent`` (mm).

    The robust diagonal (``tol.extent_percentile`` trimmed on each axis) divided by the
    nominal one must lie in ``[tol.extent_ratio_lo, tol.extent_ratio_hi]``. Returns the ratio.

    Raises
    ------
    ScanUnitsError
        The ratio fits after scaling by 1000 (metres) or 25.4 (inches).
    ScanExtentError
        It fits in no unit.
    """
    pts = np.asarray(points, dtype=np.float64)
    step = max(1, len(pts) // 50000)
    sub = pts[::step]
    q = tol.extent_percentile
    lo, hi = np.percentile(sub, [q, 100.0 - q], axis=0)
    diag = float(np.linalg.norm(hi - lo))
    ratio = diag / nominal_extent
    lo_r, hi_r = tol.extent_ratio_lo, tol.extent_ratio_hi
    if lo_r <= ratio <= hi_r:
        return ratio
    for factor, unit in ((1000.0, "metres"), (25.4, "inches")):
        if lo_r <= ratio * factor <= hi_r:
            raise ScanUnitsError(
                f"the scan is {diag:.4g} units across but the jaw is {nominal_extent:.1f} mm: "
                f"it looks like {unit}; convert it to millimetres (x{factor:g})"
            )
    raise ScanExtentError(
        f"the scan is {diag:.4g} mm across but the nominal jaw is {nominal_extent:.1f} mm "
        f"(allowed ratio {lo_r:g}-{hi_r:g}): this cannot be a scan of this jaw"
    )


def write_scan(
    points: Points3D, path: str | Path, *, normals: Points3D | None = None, ascii: bool = False
) -> Path:
    """Write points as PLY/PCD/XYZ/PTS (by extension; ``ascii`` for PLY/PCD)."""
    import open3d as o3d

    p = Path(path)
    kind = _fmt_of(p, None)
    if kind in ("stl", "obj"):
        raise ScanFormatError(f"{p.name}: use write_mesh for {kind} files")
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    if normals is not None and kind in ("ply", "pcd"):
        pc.normals = o3d.utility.Vector3dVector(np.asarray(normals, dtype=np.float64))
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        ok = o3d.io.write_point_cloud(p, pc, write_ascii=ascii)
    if not ok:
        raise ScanFormatError(f"{p.name}: could not write the scan")
    return p


def write_mesh(vertices: Points3D, triangles: Any, path: str | Path) -> Path:
    """Write a triangle mesh as STL, OBJ or PLY (by extension)."""
    import open3d as o3d

    p = Path(path)
    m = o3d.geometry.TriangleMesh(
        o3d.utility.Vector3dVector(np.asarray(vertices, dtype=np.float64)),
        o3d.utility.Vector3iVector(np.asarray(triangles, dtype=np.int32)),
    )
    m.compute_triangle_normals()
    m.compute_vertex_normals()
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        ok = o3d.io.write_triangle_mesh(p, m, write_vertex_normals=p.suffix.lower() != ".obj")
    if not ok:
        raise ScanFormatError(f"{p.name}: could not write the mesh")
    return p
