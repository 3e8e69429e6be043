"""Reading and writing jaw scans (DESIGN.md §5 step 1): the scan-format registry.

:data:`SCAN_FORMATS` is the one list of scan formats. Each :class:`ScanFormat` carries its
name, extensions, media types, what it holds (points, a mesh, or either), its reader and what
the writers can produce in it; the API's media types and ``format`` enum, the CLI's
``--scan-format`` and ``jawqc sample --formats``, the operator page's file filter and the
generator all derive from it. :func:`read_scan` reads by the declared format, never by the file
name (the file name's extension only names the format when none is declared). Meshes are
sampled to points (seeded, so the same file gives the same cloud). The readers (in
``core.scan._readers``) check headers, sizes and counts themselves and raise

* :class:`~core.errors.ScanFormatError` - missing, unreadable, truncated, empty or unknown;
* :class:`~core.errors.ScanValueError` - NaN / inf coordinates;
* :class:`~core.errors.InsufficientPointsError` - fewer than ``tol.min_scan_points``;
* :class:`~core.errors.ScanUnitsError` / :class:`~core.errors.ScanExtentError` from
  :func:`check_scan_extent` (metres or inches instead of mm / not this jaw at all).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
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
from core.scan._e57 import count_e57, read_e57, write_e57
from core.scan._open3d import open3d_core
from core.scan._readers import (
    HEAD_BYTES,
    ScanCounter,
    ScanReader,
    ScanSource,
    count_obj,
    count_pcd,
    count_ply,
    count_pts,
    count_stl,
    count_xyz,
    read_obj,
    read_pcd,
    read_ply,
    read_pts,
    read_stl,
    read_xyz,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points3D

__all__ = [
    "GENERIC_MEDIA_TYPES",
    "SCAN_FORMATS",
    "ScanCloud",
    "ScanFormat",
    "WriteKind",
    "check_scan_extent",
    "count_points",
    "file_extensions",
    "format_for_media_type",
    "format_for_path",
    "format_names",
    "raw_media_types",
    "read_scan",
    "scan_format",
    "scan_from_points",
    "write_e57",
    "write_mesh",
    "write_scan",
]

#: what a writer can produce in a format: binary or ASCII points (:func:`write_scan`), a mesh
#: (:func:`write_mesh`)
WriteKind = Literal["binary", "ascii", "mesh"]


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
    reader : ``reader(source, tol) -> RawScan`` (``core.scan._readers``); it goes by this
        format whatever the file is called.
    counter : ``counter(source) -> int``: the points the reader will hold (a mesh: its
        vertices), from the header or one streaming pass, without parsing a point
        (:func:`count_points`).
    writes : what :func:`write_scan` / :func:`write_mesh` can write in this format, the first
        the canonical one (``jawqc sample --formats`` names its variants after these).
    """

    name: str
    extensions: tuple[str, ...]
    media_types: tuple[str, ...]
    content: Literal["points", "mesh", "points-or-mesh"]
    multi_scan: bool
    description: str
    reader: ScanReader = field(repr=False, compare=False)
    counter: ScanCounter = field(repr=False, compare=False)
    writes: tuple[WriteKind, ...] = ()


#: The registry of readable scan formats, in the order they are listed to people.
SCAN_FORMATS: tuple[ScanFormat, ...] = (
    ScanFormat(
        name="ply", extensions=(".ply",), media_types=("application/x-ply",),
        content="points-or-mesh", multi_scan=False,
        description="PLY, ASCII or binary; with faces it is a mesh",
        reader=read_ply, counter=count_ply, writes=("binary", "ascii", "mesh"),
    ),
    ScanFormat(
        name="pcd", extensions=(".pcd",), media_types=("application/x-pcd",),
        content="points", multi_scan=False,
        description="Point Cloud Library PCD, ascii/binary/binary_compressed",
        reader=read_pcd, counter=count_pcd, writes=("binary", "ascii"),
    ),
    ScanFormat(
        name="xyz", extensions=(".xyz",), media_types=(), content="points", multi_scan=False,
        description="text, one 'x y z' per line",
        reader=read_xyz, counter=count_xyz, writes=("ascii",),
    ),
    ScanFormat(
        name="pts", extensions=(".pts",), media_types=(), content="points", multi_scan=False,
        description="text with an optional point-count first line",
        reader=read_pts, counter=count_pts, writes=("ascii",),
    ),
    ScanFormat(
        name="stl", extensions=(".stl",), media_types=("model/stl", "application/sla"),
        content="mesh", multi_scan=False,
        description="STL mesh, ASCII or binary (sampled to points)",
        reader=read_stl, counter=count_stl, writes=("mesh",),
    ),
    ScanFormat(
        name="obj", extensions=(".obj",), media_types=("model/obj",), content="mesh",
        multi_scan=False, description="Wavefront OBJ mesh (sampled to points)",
        reader=read_obj, counter=count_obj, writes=("mesh",),
    ),
    ScanFormat(
        name="e57", extensions=(".e57",), media_types=("model/e57",), content="points",
        multi_scan=True,
        description="ASTM E57 (metres; several scans merged with their poses, or one by index)",
        reader=read_e57, counter=count_e57, writes=("binary",),
    ),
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


@dataclass(frozen=True, slots=True)
class ScanCloud:
    """A scan as points in the scanner's frame.

    Attributes
    ----------
    points : (n, 3) float64, scanner units (mm expected), read-only.
    normals : (n, 3) float64 or None: as stored in the file where the reader keeps them (not
        for binary vertex-only PLY, nor meshes); unused by the pipeline.
    fmt : the registry name of the format read (:func:`format_names`), ``"array"`` when built
        from memory.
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
    if not np.isfinite(pts).all():
        nbad = int((~np.isfinite(pts).all(axis=1)).sum())
        raise ScanValueError(
            f"{name}: {nbad} of {len(pts)} points have NaN or infinite coordinates"
        )
    if len(pts) < tol.min_scan_points:
        raise InsufficientPointsError(
            f"{name}: {len(pts)} points, at least {tol.min_scan_points} are needed"
        )


def _format_of_name(path: Path) -> ScanFormat:
    """The format a file name's extension names, when none was declared."""
    f = format_for_path(path)
    if f is None:
        raise ScanFormatError(
            f"{path.name}: unknown scan format {path.suffix.lower() or '(no extension)'!r} "
            f"(known: {', '.join(file_extensions())}; or declare the format)"
        )
    return f


def _open(path: Path, name: str, entry: ScanFormat, scan_index: int | None) -> ScanSource:
    try:
        with open(path, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            head = fh.read(HEAD_BYTES)
    except OSError as exc:
        raise ScanFormatError(f"{name}: cannot read the file ({exc.strerror or exc})") from None
    if not head:
        raise ScanFormatError(f"{name}: the file is empty")
    if scan_index is not None:
        if scan_index < 0:
            raise ScanFormatError(f"{name}: scan index {scan_index} is negative (0 is the first)")
        if not entry.multi_scan:
            if scan_index != 0:
                raise ScanFormatError(
                    f"{name}: scan index {scan_index} does not exist: a {entry.name} file holds "
                    "one scan (index 0)"
                )
            scan_index = None
    return ScanSource(path=path, name=name, head=head, size=size, scan_index=scan_index)


def count_points(path: str | Path, fmt: str | None = None, *, scan_index: int | None = None) -> int:
    """The number of points a scan file holds (a mesh: its vertices), without reading them.

    From the header where the format has a count (PLY, PCD, binary STL, PTS with its count
    line, E57: the selected scans' records), else from one streaming pass over the file (XYZ, ASCII STL, OBJ): memory does not
    grow with the file. The header is checked as :func:`read_scan` checks it; the points are
    not, so a file that counts may still fail to read.

    Raises
    ------
    ScanFormatError
        Unknown format, unreadable file or malformed header.
    """
    p = Path(path)
    entry = scan_format(fmt) if fmt is not None else _format_of_name(p)
    return entry.counter(_open(p, p.name, entry, scan_index))


def read_scan(
    path: str | Path,
    fmt: str | None = None,
    tol: Tolerances = DEFAULT_TOL,
    *,
    scan_index: int | None = None,
) -> ScanCloud:
    """Read a scan file into a validated :class:`ScanCloud` (DESIGN.md §5 step 1).

    Parameters
    ----------
    path : the file, under any name when ``fmt`` is given.
    fmt : a registered format name (:func:`format_names`); None: the extension names it.
    tol : ``min_scan_points``, ``mesh_sample_density``, ``mesh_min_points``, ``mesh_max_points``.
    scan_index : one scan of a multi-scan file (E57), 0-based, in the file's common frame;
        None (default): every scan, merged with its pose. Single-scan formats take 0 or None.

    Raises
    ------
    ScanFormatError, ScanValueError, InsufficientPointsError
    """
    p = Path(path)
    name = p.name
    entry = scan_format(fmt) if fmt is not None else _format_of_name(p)
    raw = entry.reader(_open(p, name, entry, scan_index), tol)
    pts = raw.points
    if len(pts) == 0:
        raise ScanFormatError(f"{name}: no points could be read (unreadable, truncated or empty)")
    _check_values(pts, name, tol)
    pts.setflags(write=False)
    nrm = raw.normals
    if nrm is not None:
        nrm.setflags(write=False)
    return ScanCloud(pts, nrm, entry.name, os.fspath(path), raw.mesh)


def check_scan_extent(
    points: Points3D, nominal_extent: float, tol: Tolerances = DEFAULT_TOL
) -> float:
    """Check that the scan's size fits a jaw of bounding-box diagonal ``nominal_extent`` (mm).

    The robust diagonal (``tol.extent_percentile`` trimmed on each axis) divided by the
    nominal one must lie in ``[tol.extent_ratio_lo, tol.extent_ratio_hi]``. Returns the ratio.

    Raises
    ------
    ScanUnitsError
        The ratio fits after scaling by 1000 (metres) or 25.4 (inches), or by 1/1000
        (micrometres, or an E57 file written in millimetres and read as metres).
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
    if lo_r <= ratio / 1000.0 <= hi_r:
        raise ScanUnitsError(
            f"the scan is {diag:.4g} mm across, 1000 times the jaw's {nominal_extent:.1f} mm: "
            "micrometres, or millimetres written where metres belong (an E57 file is in metres)"
        )
    raise ScanExtentError(
        f"the scan is {diag:.4g} mm across but the nominal jaw is {nominal_extent:.1f} mm "
        f"(allowed ratio {lo_r:g}-{hi_r:g}): this cannot be a scan of this jaw"
    )


def write_scan(
    points: Points3D, path: str | Path, *, normals: Points3D | None = None, ascii: bool = False
) -> Path:
    """Write points in the point format the extension names (``ascii`` where the format has both
    encodings, :attr:`ScanFormat.writes`). E57: one scan with the identity pose, in metres
    (:func:`write_e57` writes several scans with their poses)."""
    o3d = open3d_core()

    p = Path(path)
    f = _format_of_name(p)
    if not {"binary", "ascii"} & set(f.writes):
        raise ScanFormatError(f"{p.name}: use write_mesh for {f.name} files")
    if f.name == "e57":  # one scan, identity pose (write_e57 writes several with poses)
        return write_e57(p, [(np.asarray(points, dtype=np.float64), (1, 0, 0, 0), (0, 0, 0))])
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    if normals is not None:  # stored where the format has them (PLY, PCD), else ignored
        pc.normals = o3d.utility.Vector3dVector(np.asarray(normals, dtype=np.float64))
    with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
        ok = o3d.io.write_point_cloud(p, pc, write_ascii=ascii)
    if not ok:
        raise ScanFormatError(f"{p.name}: could not write the scan")
    return p


def write_mesh(vertices: Points3D, triangles: Any, path: str | Path) -> Path:
    """Write a triangle mesh in the mesh format the extension names (STL, OBJ or PLY)."""
    o3d = open3d_core()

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
