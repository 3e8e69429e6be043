"""PLY reading: ``plyfile`` (PyPI) against jawqc's own PLY reader, 1 M points (issue 9).

Writes the section "## PLY reading (bench_ply.py)" of docs/benchmarks.md; the decision it
supports is in docs/decisions.md ("PLY reading").

Candidates, each timed as the whole read a user gets - file to a validated, read-only
(n, 3) float64 array (the same finite-value check everywhere):

* ``read_scan`` before: ``core/scan/formats.py`` at commit ``BEFORE`` (loaded from git), which
  read the whole file into memory and parsed binary vertex-only PLY with ``np.frombuffer``;
* ``read_scan`` now: the working tree (binary: ``np.fromfile`` of the vertex block at the
  offset of the validated header, one gather; ASCII: Open3D, as before);
* ``plyfile``: ``PlyData.read(path)`` (memory-mapped by default), x, y, z gathered the same way.

Also the parse alone (no validation) of plyfile and of numpy, and a corpus of malformed or
unusual headers read by both, to compare the exception classes. Every candidate's array is
compared with the others (``np.array_equal``) before anything is timed.

Usage: ``.venv/bin/python benchmarks/bench_ply.py [--points N] [--rounds N] [--no-write]``
(needs ``plyfile``: ``.venv/bin/pip install -c constraints.txt plyfile==1.1.5`` if absent;
it is not a dependency of jawqc).
"""

from __future__ import annotations

import argparse
import importlib.util
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from _common import machine, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## PLY reading (bench_ply.py)"
BEFORE = "f1dc567"  # the last commit with the whole-file PLY reader


def _before_module(tmp: Path) -> ModuleType | None:
    """``core/scan/formats.py`` as of ``BEFORE``, importable beside today's core (or None)."""
    try:
        src = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{BEFORE}:core/scan/formats.py"],
            capture_output=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    path = tmp / "formats_before.py"
    path.write_bytes(src)
    spec = importlib.util.spec_from_file_location("formats_before", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def _gather(rec: Any) -> np.ndarray:
    out = np.empty((len(rec), 3), dtype=np.float64)
    for j, axis in enumerate("xyz"):
        out[:, j] = rec[axis]
    return out


def _finite(pts: np.ndarray) -> np.ndarray:
    if not np.isfinite(pts).all():
        raise ValueError("NaN")
    pts.setflags(write=False)
    return pts


def _plyfile_read(path: Path) -> np.ndarray:
    from plyfile import PlyData

    return _finite(_gather(PlyData.read(str(path))["vertex"].data))


def _numpy_parse(path: Path) -> np.ndarray:
    """The vertex block of a little-endian x, y, z double PLY by np.fromfile (no validation)."""
    with open(path, "rb") as fh:
        head = fh.read(4096)
    offset = head.index(b"end_header\n") + len(b"end_header\n")
    n = int(head.split(b"element vertex ")[1].split()[0])
    dt = np.dtype([("x", "<f8"), ("y", "<f8"), ("z", "<f8")])
    return _gather(np.fromfile(path, dtype=dt, count=n, offset=offset))


def _timings(fns: dict[str, Callable[[], object]], rounds: int) -> dict[str, list[float]]:
    """ms per call, the candidates interleaved round by round (after one warm-up each)."""
    for fn in fns.values():
        fn()
    out: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            out[k].append((time.perf_counter() - t0) * 1e3)
    return out


def _row(name: str, ms: list[float], ref: float | None) -> str:
    med = statistics.median(ms)
    ratio = "" if ref is None else f"{ref / med:.2f}x"
    return f"| {name} | {med:.1f} | {min(ms):.1f} | {max(ms):.1f} | {len(ms)} | {ratio} |"


def _outcome(fn: Callable[[], object]) -> str:
    try:
        fn()
    except Exception as exc:
        return type(exc).__name__
    return "points"


def _corpus(tmp: Path, pts: np.ndarray) -> dict[str, Path]:
    """Unusual or malformed binary PLY headers over the same 3000 vertices."""
    body = np.ascontiguousarray(pts[:3000], dtype="<f8").tobytes()
    head = (
        "ply\nformat binary_little_endian 1.0\ncomment c\nelement vertex 3000\n"
        "property double x\nproperty double y\nproperty double z\nend_header\n"
    )
    cases = {
        "valid": head.encode() + body,
        "CRLF header": head.replace("\n", "\r\n").encode() + body,
        "version 1.1": head.replace(" 1.0", " 1.1").encode() + body,
        "UTF-8 comment": head.replace("comment c", "comment mesuré").encode() + body,
        "unknown type": head.replace("double z", "quad z").encode() + body,
        "truncated body": head.encode() + body[:-100],
        "count 3000.5": head.replace("vertex 3000", "vertex 3000.5").encode() + body,
        "no end_header": head.replace("end_header\n", "").encode() + body,
    }
    out = {}
    for k, data in cases.items():
        p = tmp / f"case-{len(out)}.ply"
        p.write_bytes(data)
        out[k] = p
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--rounds", type=int, default=21, help="timed rounds (binary)")
    ap.add_argument("--ascii-rounds", type=int, default=5)
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)

    try:
        import plyfile
    except ImportError:
        sys.exit(
            "plyfile is not installed: .venv/bin/pip install -c constraints.txt plyfile==1.1.5"
        )
    import open3d as o3d

    from core.scan.formats import read_scan, write_scan

    tmp = Path(tempfile.mkdtemp(prefix="jawqc-bench-ply-"))
    before = _before_module(tmp)
    pts = np.random.default_rng(0).normal(scale=20.0, size=(args.points, 3))
    binary = write_scan(pts, tmp / "scan.ply")
    ascii_ = write_scan(pts, tmp / "scan.ascii.ply", ascii=True)

    binary_fns: dict[str, Callable[[], object]] = {}
    if before is not None:
        binary_fns[f"`read_scan` before ({BEFORE}): whole file, `np.frombuffer`"] = lambda: (
            before.read_scan(binary).points
        )
    binary_fns["`read_scan` now: `np.fromfile` of the vertex block"] = lambda: (
        read_scan(binary).points
    )
    binary_fns["`plyfile` 1.1.5: `PlyData.read` (memory-mapped) + gather"] = lambda: _plyfile_read(
        binary
    )
    binary_fns["parse only: `plyfile` `PlyData.read` + gather"] = lambda: _gather(
        plyfile.PlyData.read(str(binary))["vertex"].data
    )
    binary_fns["parse only: numpy `np.fromfile` + gather"] = lambda: _numpy_parse(binary)
    ascii_fns: dict[str, Callable[[], object]] = {}
    if before is not None:
        ascii_fns[f"`read_scan` before ({BEFORE}): Open3D + line checks"] = lambda: (
            before.read_scan(ascii_).points
        )
    ascii_fns["`read_scan` now: Open3D + line checks"] = lambda: read_scan(ascii_).points
    ascii_fns["parse only: Open3D `read_point_cloud`"] = lambda: np.asarray(
        o3d.io.read_point_cloud(str(ascii_), format="ply").points
    )
    ascii_fns["`plyfile` 1.1.5: `PlyData.read` + gather"] = lambda: _plyfile_read(ascii_)

    for fns in (binary_fns, ascii_fns):
        arrays = [np.asarray(fn()) for fn in fns.values()]
        same = all(np.array_equal(a, arrays[0]) for a in arrays)
        assert same, "the candidates disagree: no timing of different results"

    tb = _timings(binary_fns, args.rounds)
    ta = _timings(ascii_fns, args.ascii_rounds)
    ref_b = statistics.median(next(iter(tb.values())))
    ref_a = statistics.median(next(iter(ta.values())))
    mb_b = binary.stat().st_size / 1e6
    mb_a = ascii_.stat().st_size / 1e6

    corpus = _corpus(tmp, pts)
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {machine()}.",
        "",
        f"Method: `benchmarks/bench_ply.py --points {args.points} --rounds {args.rounds}`. "
        f"{args.points:,} random points written by `write_scan` (x, y, z doubles): binary "
        f"little-endian PLY {mb_b:.1f} MB, ASCII PLY {mb_a:.1f} MB, in the page cache. Each row "
        "is the wall time of one call, candidates interleaved round by round after a warm-up. "
        "The full reads return the same validated read-only (n, 3) float64 array; all "
        "candidates' arrays were checked equal (`np.array_equal`) before timing. Speed-up is "
        "against the first row of its table. The `plyfile` rows run none of jawqc's header checks (an "
        "adoption would add them, as it would map plyfile's exceptions to `ScanFormatError`).",
        "",
        "Binary PLY:",
        "",
        "| reader | median ms | min ms | max ms | runs | speed-up |",
        "|---|---|---|---|---|---|",
        *[_row(k, v, ref_b) for k, v in tb.items()],
        "",
        "ASCII PLY:",
        "",
        "| reader | median ms | min ms | max ms | runs | speed-up |",
        "|---|---|---|---|---|---|",
        *[_row(k, v, ref_a) for k, v in ta.items()],
        "",
        "Exception classes on unusual or malformed binary headers (3000 vertices; `points` = "
        "read):",
        "",
        "| file | `read_scan` before | `read_scan` now | `plyfile` `PlyData.read` |",
        "|---|---|---|---|",
    ]
    for k, p in corpus.items():
        b = "-" if before is None else _outcome(lambda p=p: before.read_scan(p))  # type: ignore[misc]
        lines.append(
            f"| {k} | {b} | {_outcome(lambda p=p: read_scan(p))} "  # type: ignore[misc]
            f"| {_outcome(lambda p=p: plyfile.PlyData.read(str(p))['vertex'].data)} |"  # type: ignore[misc]
        )
    shutil.rmtree(tmp)
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
