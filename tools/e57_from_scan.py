"""Write a scan as a multi-scan E57 file: the points split into views, each with its own pose.

    .venv/bin/python tools/e57_from_scan.py SCAN OUT.e57 [--views 2] [--standoff 400]

The points are split at the quantiles of their x coordinate into ``--views`` slabs (no
overlap, so the merge is exactly the input). View i gets a pose: a rotation of 35 deg x i
about the z axis (w, x, y, z quaternion) and a translation of ``--standoff`` mm along its x
axis; its points are stored in its own frame, ``p_view = R^T (p - t)``, so reading the file
merged with its poses gives the input points back (in float32 metres as pye57 stores them).
samples/scans/seed-right-good.e57 was written by this from seed-right-good.ply with the
defaults; benchmarks/bench_readers.py uses :func:`views` for its E57 files.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from core.scan.formats import read_scan, write_e57


def views(
    points: np.ndarray, n_views: int, standoff: float
) -> list[tuple[np.ndarray, tuple[float, ...], tuple[float, ...]]]:
    """The (points in the view's frame, quaternion w x y z, translation mm) of each view."""
    edges = np.quantile(points[:, 0], np.linspace(0.0, 1.0, n_views + 1))
    which = np.clip(np.searchsorted(edges, points[:, 0], side="right") - 1, 0, n_views - 1)
    out = []
    for i in range(n_views):
        half = math.radians(35.0 * i) / 2.0
        q = (math.cos(half), 0.0, 0.0, math.sin(half))
        c, s = math.cos(2 * half), math.sin(2 * half)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        t = rot @ np.array([standoff, 0.0, 0.0])
        local = (points[which == i] - t) @ rot  # R^T (p - t), row-wise
        out.append((local, q, tuple(float(v) for v in t)))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scan")
    ap.add_argument("out")
    ap.add_argument("--views", type=int, default=2)
    ap.add_argument("--standoff", type=float, default=400.0, help="mm")
    a = ap.parse_args()
    pts = np.asarray(read_scan(a.scan).points)
    write_e57(a.out, views(pts, a.views, a.standoff))
    print(f"{a.out}: {len(pts)} points in {a.views} scans")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
