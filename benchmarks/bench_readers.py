"""Peak memory and time of reading large scans, against the point array (issue 12).

For each format and point count N a file is written (random points in a 100 mm box; the
reader's cost does not depend on the shape), then read in a fresh process that reports its peak
resident set (``VmHWM`` of /proc/self/status) at three moments: after importing everything a
reader needs (numpy, Open3D's core, pye57: the constant), after ``count_points`` (what the
service does in the request) and after ``read_scan``. Reported: (peak - baseline) / the point
array, N x 3 float64 = 24 N bytes (target: read <= 3 x plus a constant; counting is a
constant), and the wall time of each step. Formats:

* ``ply``: binary little-endian PLY with a scanner's vertex layout: float x, y, z, float
  normals, uchar red, green, blue, float intensity (31 bytes a point);
* ``e57``: two scans with poses (pye57's writer: float32 metres), merged on reading;
* ``ply-ascii``: ASCII PLY, ``x y z`` with 6 decimals;
* ``xyz``: text, ``x y z`` a line (Open3D's reader plus the streaming line count);
* ``pcd``: binary PCD (Open3D's reader).

    .venv/bin/python benchmarks/bench_readers.py [--points 1000000 5000000 20000000] [--write]

ASCII formats are measured to 5 M points only (a 20 M-point text file is above the service's
upload cap). The files go to a temporary directory and are removed.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import host, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SECTION = "## Reading large scans: peak memory per format (bench_readers.py)"
TEXT_MAX = 5_000_000

CHILD = """
import json, re, sys, time
from pathlib import Path
sys.path.insert(0, {root!r})
import numpy as np
from core.scan._open3d import open3d_core
from core.scan.formats import count_points, read_scan
import pye57
open3d_core()
def hwm():
    st = Path("/proc/self/status").read_text()
    return int(re.search(r"^VmHWM:\\s+(\\d+) kB", st, re.M).group(1)) * 1024
base = hwm()
t0 = time.perf_counter()
n = count_points(sys.argv[1], sys.argv[2])
t1 = time.perf_counter()
counted = hwm()
cloud = read_scan(sys.argv[1], sys.argv[2])
t2 = time.perf_counter()
print(json.dumps({{"base": base, "counted": counted, "read": hwm(), "n": n,
                   "n_read": cloud.n_points, "count_s": t1 - t0, "read_s": t2 - t1}}))
"""


def _points(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(0.0, 100.0, (n, 3))


def _write_ply(path: Path, n: int) -> None:
    dt = np.dtype(
        [("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("nx", "<f4"), ("ny", "<f4"), ("nz", "<f4"),
         ("red", "u1"), ("green", "u1"), ("blue", "u1"), ("intensity", "<f4")]
    )  # fmt: skip
    props = "".join(
        f"property {'uchar' if dt[nm].kind == 'u' else 'float'} {nm}\n" for nm in dt.names or ()
    )
    head = f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\n{props}end_header\n"
    step = 1_000_000
    with open(path, "wb") as fh:
        fh.write(head.encode())
        for i in range(0, n, step):
            m = min(step, n - i)
            rec = np.zeros(m, dtype=dt)
            p = _points(m, i)
            rec["x"], rec["y"], rec["z"] = p[:, 0], p[:, 1], p[:, 2]
            rec["nz"] = 1.0
            rec["intensity"] = 0.5
            fh.write(rec.tobytes())


def _write_text(path: Path, n: int, header: str = "") -> None:
    step = 500_000
    with open(path, "w") as fh:
        fh.write(header)
        for i in range(0, n, step):
            np.savetxt(fh, _points(min(step, n - i), i), fmt="%.6f")


def _write(fmt: str, path: Path, n: int) -> None:
    if fmt == "ply":
        _write_ply(path, n)
    elif fmt == "ply-ascii":
        head = f"ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\n"
        _write_text(path, n, head + "property float z\nend_header\n")
    elif fmt == "xyz":
        _write_text(path, n)
    elif fmt == "e57":
        from core.scan.formats import write_e57

        half = n // 2
        write_e57(
            path,
            [
                (_points(half, 1), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
                (_points(n - half, 2), (0.9238795, 0.0, 0.0, 0.3826834), (400.0, 0.0, 0.0)),
            ],
        )
    elif fmt == "pcd":
        from core.scan.formats import write_scan

        write_scan(_points(n), path)
    else:  # pragma: no cover
        raise ValueError(fmt)


def _measure(path: Path, fmt: str) -> dict[str, float]:
    code = CHILD.format(root=str(ROOT))
    reg = "ply" if fmt.startswith("ply") else fmt
    out = subprocess.run(
        [sys.executable, "-c", code, str(path), reg],
        capture_output=True,
        text=True,
        check=True,
        timeout=3600,
    ).stdout
    return dict(json.loads(out.strip().splitlines()[-1]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, nargs="+", default=[1_000_000, 5_000_000, 20_000_000])
    ap.add_argument("--formats", nargs="+", default=["ply", "e57", "ply-ascii", "xyz", "pcd"])
    ap.add_argument("--write", action="store_true", help="update docs/benchmarks.md")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="jawqc-readers-") as tmp:
        for n in a.points:
            for fmt in a.formats:
                if fmt in ("ply-ascii", "xyz") and n > TEXT_MAX:
                    continue
                if fmt == "pcd" and n > TEXT_MAX:
                    continue  # (Open3D's reader: 2 x, measured to 5 M)
                ext = {"ply-ascii": ".ply", "e57": ".e57", "xyz": ".xyz", "pcd": ".pcd"}
                path = Path(tmp) / f"s{n}{ext.get(fmt, '.ply')}"
                t0 = time.perf_counter()
                _write(fmt, path, n)
                write_s = time.perf_counter() - t0
                load0 = os.getloadavg()[0]
                r = _measure(path, fmt)
                arr = 24.0 * n
                rows.append(
                    f"| {fmt} | {n:,} | {path.stat().st_size / 1e6:,.0f} | {arr / 1e6:,.0f} | "
                    f"{r['base'] / 1e6:,.0f} | {(r['counted'] - r['base']) / 1e6:,.1f} | "
                    f"{r['count_s']:.2f} | {(r['read'] - r['base']) / arr:.2f} | "
                    f"{r['read_s']:.2f} | {int(r['n_read']):,} | {load0:.1f} |"
                )
                print(rows[-1], f"(written in {write_s:.0f} s)", flush=True)
                path.unlink()
    lines = [
        SECTION,
        "",
        f"{utc_now()}, {host()} (`benchmarks/bench_readers.py`; method in its docstring). "
        "Each file read in a fresh process; *baseline* = its VmHWM after importing numpy, "
        "Open3D's core and pye57; *count* = the VmHWM growth of `count_points` (what the "
        "service does in the request); *read / array* = (VmHWM after `read_scan` - baseline) / "
        "(N x 3 float64 = 24 N bytes). Target (issue 12): read <= 3 x the array plus a constant. "
        "Times are wall seconds on the shared 2 cores at the load in the last column: upper "
        "bounds.",
        "",
        "| format | points | file MB | array MB | baseline MB | count: growth MB | count s | "
        "read: (peak - baseline) / array | read s | points read | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
    ]
    return publish(SECTION, lines, a.write)


if __name__ == "__main__":
    raise SystemExit(main())
