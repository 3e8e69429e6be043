"""ASTM E57 scans (``pye57``'s libE57Format binding): reader, counter and writer (issue 12).

An E57 file holds any number of scans (``/data3D``), each a compressed vector of points in its
own frame and a pose (unit quaternion ``w, x, y, z`` and a translation) that takes them into the
file's common frame: ``p_file = R(q) p_scan + t``. The reader merges every scan in the common
frame, or takes the one :attr:`ScanSource.scan_index` names (in the common frame too, so a
single scan lies where it lies in the merge). Decisions (docs/formats.md "E57"):

* E57 coordinates are metres (ASTM E2807 §8.4): the reader returns millimetres (x 1000), the
  writer takes millimetres;
* points flagged invalid (``cartesianInvalidState`` / ``sphericalInvalidState`` not 0) are
  dropped; spherical scans (range, azimuth, elevation) are converted to Cartesian points;
* intensity, colour, row/column and time stamps are not read (the pipeline uses coordinates);
* memory is bounded: the points are decoded in blocks of :data:`_BLOCK` records into fixed
  buffers and written, transformed, into the one (n, 3) float64 result (n = the sum of the
  selected scans' record counts), which is shrunk in place when invalid points are dropped;
* libE57Format verifies every page's CRC while it reads: a corrupted file is a
  :class:`~core.errors.ScanFormatError` naming the problem, as is a truncated one (its physical
  length disagrees with the header).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from core.errors import ScanFormatError
from core.scan._readers import RawScan, ScanSource
from core.tolerances import Tolerances
from core.typed import Array

__all__ = ["E57_MAGIC", "E57Scan", "count_e57", "read_e57", "write_e57"]

#: the first bytes of every E57 file (its file header's signature)
E57_MAGIC = b"ASTM-E57"
_BLOCK = 1 << 18  # records decoded per block (6 MiB of float64 buffers for x, y, z)
_CARTESIAN = ("cartesianX", "cartesianY", "cartesianZ")
_SPHERICAL = ("sphericalRange", "sphericalAzimuth", "sphericalElevation")
_M_TO_MM = 1000.0

#: one scan to write: points (n, 3) mm in the scan's own frame, its rotation as a unit
#: quaternion (w, x, y, z) and its translation (mm) into the file's frame
E57Scan = tuple[Array, Sequence[float], Sequence[float]]


def _libe57() -> Any:
    try:
        from pye57 import libe57
    except ImportError:  # pragma: no cover - pye57 is a dependency (pyproject.toml)
        raise ScanFormatError("E57 needs the pye57 package (pip install pye57)") from None
    return libe57


def _message(exc: BaseException) -> str:
    """The first line of a libE57Format error (the rest is its debug context)."""
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _open(path: Path, name: str, head: bytes) -> Any:
    if not head.startswith(E57_MAGIC):
        raise ScanFormatError(f"{name}: not an E57 file (no 'ASTM-E57' signature)")
    lib = _libe57()
    try:
        return lib.ImageFile(os.fspath(path), "r")
    except lib.E57Exception as exc:
        raise ScanFormatError(f"{name}: unreadable E57 file: {_message(exc)}") from None


def _selected(imf: Any, name: str, scan_index: int | None) -> list[Any]:
    """The scan nodes to read: all of them, or the one ``scan_index`` names."""
    root = imf.root()
    if not root.isDefined("data3D"):
        raise ScanFormatError(f"{name}: the E57 file holds no 3D data (no /data3D)")
    data3d = root["data3D"]
    n = int(data3d.childCount())
    if n == 0:
        raise ScanFormatError(f"{name}: the E57 file holds no scans")
    if scan_index is None:
        return [data3d[i] for i in range(n)]
    if not 0 <= scan_index < n:
        raise ScanFormatError(
            f"{name}: scan index {scan_index} does not exist: the E57 file holds {n} scan"
            f"{'s' if n != 1 else ''} (indices 0-{n - 1})"
        )
    return [data3d[scan_index]]


def _fields(lib: Any, scan: Any) -> list[str]:
    proto = lib.StructureNode(scan["points"].prototype())
    out = []
    for f in (*_CARTESIAN, *_SPHERICAL, "cartesianInvalidState", "sphericalInvalidState"):
        if proto.isDefined(f):
            out.append(f)
    return out


def _pose(scan: Any, name: str) -> tuple[Array, Array]:
    """(R (3, 3), t (3,) mm) of a scan's pose; identity when it has none."""
    if not scan.isDefined("pose"):
        return np.eye(3), np.zeros(3)
    pose = scan["pose"]
    q = np.array([1.0, 0.0, 0.0, 0.0])
    t = np.zeros(3)
    if pose.isDefined("rotation"):
        rot = pose["rotation"]
        q = np.array([float(rot[k].value()) for k in ("w", "x", "y", "z")])
    if pose.isDefined("translation"):
        tr = pose["translation"]
        t = np.array([float(tr[k].value()) for k in ("x", "y", "z")]) * _M_TO_MM
    norm = float(np.linalg.norm(q))
    if not np.isfinite(norm) or norm < 1e-12 or not np.isfinite(t).all():
        raise ScanFormatError(f"{name}: an E57 scan pose is not a rotation (zero quaternion)")
    w, x, y, z = q / norm
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    return r, t


def count_e57(src: ScanSource) -> int:
    """Points (records) of every scan, or of the one ``src.scan_index`` names, from the file's
    XML section (no point is decoded; invalid points are counted)."""
    imf = _open(src.path, src.name, src.head)
    try:
        scans = _selected(imf, src.name, src.scan_index)
        return sum(int(s["points"].childCount()) for s in scans)
    finally:
        imf.close()


def read_e57(src: ScanSource, tol: Tolerances) -> RawScan:
    """(n, 3) float64 mm in the file's common frame: the scans merged with their poses, or the
    one ``src.scan_index`` names; no normals."""
    return RawScan(_read_points(src.path, src.name, src.head, src.scan_index), None, False)


def _read_points(path: Path, name: str, head: bytes, scan_index: int | None) -> Array:
    lib = _libe57()
    imf = _open(path, name, head)
    try:
        scans = _selected(imf, name, scan_index)
        total = sum(int(s["points"].childCount()) for s in scans)
        out = np.empty((total, 3), dtype=np.float64)
        pos = 0
        for scan in scans:
            pos = _read_one(lib, imf, scan, out, pos, name)
    except lib.E57Exception as exc:
        raise ScanFormatError(f"{name}: unreadable E57 file: {_message(exc)}") from None
    finally:
        imf.close()
    if pos < total:  # invalid points dropped: shrink in place (no second array)
        out.resize((pos, 3), refcheck=False)
    return out


def _read_one(lib: Any, imf: Any, scan: Any, out: Array, pos: int, name: str) -> int:
    """Decode one scan in blocks into ``out[pos:]``; returns the new fill position."""
    fields = _fields(lib, scan)
    if all(f in fields for f in _CARTESIAN):
        coords, state = _CARTESIAN, "cartesianInvalidState"
    elif all(f in fields for f in _SPHERICAL):
        coords, state = _SPHERICAL, "sphericalInvalidState"
    else:
        raise ScanFormatError(f"{name}: an E57 scan has neither Cartesian nor spherical points")
    n = int(scan["points"].childCount())
    if n == 0:
        return pos
    cap = min(n, _BLOCK)
    bufs = lib.VectorSourceDestBuffer()
    cols = []
    for f in coords:
        a = np.empty(cap, dtype=np.float64)
        cols.append(a)
        bufs.append(lib.SourceDestBuffer(imf, f, a, cap, True, True))
    flags = None
    if state in fields:
        flags = np.empty(cap, dtype=np.int8)
        bufs.append(lib.SourceDestBuffer(imf, state, flags, cap, True, True))
    rot, trans = _pose(scan, name)
    block = np.empty((cap, 3), dtype=np.float64)
    reader = scan["points"].reader(bufs)
    try:
        while (k := int(reader.read())) > 0:
            if coords is _CARTESIAN:
                for j in range(3):
                    block[:k, j] = cols[j][:k]
            else:
                rng, az, el = cols[0][:k], cols[1][:k], cols[2][:k]
                ce = np.cos(el)
                block[:k, 0] = rng * ce * np.cos(az)
                block[:k, 1] = rng * ce * np.sin(az)
                block[:k, 2] = rng * np.sin(el)
            pts = block[:k]
            if flags is not None:
                pts = pts[flags[:k] == 0]
            m = len(pts)
            dst = out[pos : pos + m]
            np.matmul(pts, rot.T * _M_TO_MM, out=dst)
            dst += trans
            pos += m
    finally:
        reader.close()
    return pos


def write_e57(path: str | Path, scans: Sequence[E57Scan]) -> Path:
    """Write scans (points in mm in their own frames, each with its pose) to an E57 file.

    Coordinates are stored in metres (single precision, as ``pye57`` writes them: 0.06 um
    resolution at 0.5 m), the poses as given (translation in metres).
    """
    import pye57

    p = Path(path)
    if not scans:
        raise ScanFormatError(f"{p.name}: no scans to write")
    with pye57.E57(os.fspath(p), mode="w") as e57:
        for i, (pts, q, t) in enumerate(scans):
            a = np.asarray(pts, dtype=np.float64) / _M_TO_MM
            if a.ndim != 2 or a.shape[1] != 3 or len(a) == 0:
                raise ScanFormatError(f"{p.name}: scan {i}: points must have shape (n, 3), n > 0")
            e57.write_scan_raw(
                {"cartesianX": a[:, 0], "cartesianY": a[:, 1], "cartesianZ": a[:, 2]},
                name=f"scan {i}",
                rotation=np.asarray(q, dtype=np.float64),
                translation=np.asarray(t, dtype=np.float64) / _M_TO_MM,
            )
    return p
