"""Scenes as a station delivers them (issue 12): file-free in-process inspection time of
virtual-scanner scenes (core.scan.scanner) by scene size, with the share of the time spent
finding the jaw in the scene, and the verdicts.

    .venv/bin/python benchmarks/bench_scene.py [--write] [--repeat N]

Each scene: the seed jaw R, J(lambda_max / 2), standing on its end face on a 400 mm table with
a toe clamp, three views (front-left, front-right, back), image width = pixels. Timings under
load on shared cores are upper bounds (the section says so, with the load average and the
vmstat CPU steal).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _common import machine, publish, utc_now

SECTION = "## Scenes with a table and a toe clamp (bench_scene.py)"


def _steal() -> str:
    try:
        out = subprocess.run(["vmstat", "1", "2"], capture_output=True, text=True, timeout=10)
        cols = out.stdout.strip().splitlines()
        head, last = cols[1].split(), cols[-1].split()
        return f"{last[head.index('st')]} %"
    except Exception:  # vmstat missing: say so
        return "n/a"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--write", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pixels", default="230,480,900")
    args = ap.parse_args()

    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.formats import scan_from_points
    from core.scan.nominal import nominal_from_class
    from core.scan.pipeline import inspect_scan
    from core.scan.scanner import SceneOptions, scan_scene
    from core.scan.synth import synth_jaw

    root = Path(__file__).resolve().parents[1]
    tc = ToleranceClass.from_dict((root / "samples" / "scans" / "seed-class.json").read_bytes())
    jaw = synth_jaw(nominal_from_class(tc, "right"), float(tc.lambda_max or 0) / 2)
    rows = [
        "| pixels | points | jaw share | scan (s) | inspect median (s) | min (s) | verdict | alignment |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for px in (int(p) for p in args.pixels.split(",")):
        t0 = time.perf_counter()
        sc = scan_scene(
            jaw, SceneOptions(setup="end", objects=("table", "clamp"), pixels=px), rng=21
        )
        t_scan = time.perf_counter() - t0
        cloud = scan_from_points(np.array(sc.points))
        jaw_pts = sum(sc.count(k) for k in (*jaw.labels, "end0", "end1"))
        times, res = [], None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            res = inspect_scan(cloud, tc, "right")
            times.append(time.perf_counter() - t0)
        assert res is not None
        rows.append(
            f"| {px} | {len(sc.points):,} | {jaw_pts / len(sc.points):.0%} | {t_scan:.2f} | "
            f"{float(np.median(times)):.2f} | {min(times):.2f} | {res.verdict} | {res.alignment} |"
        )
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {machine()}; CPU steal (vmstat) {_steal()}. The machine is "
        "shared by several sessions: the times are upper bounds.",
        "",
        *rows,
        "",
        "In process from an array (no file read), --repeat calls per scene. The scene stage (3 mm "
        "scene voxels, plane removal, DBSCAN, the jaw component at full density) runs only for "
        "scans larger than 1.15 x the jaw.",
        "",
    ]
    return publish(SECTION, lines, args.write)


if __name__ == "__main__":
    raise SystemExit(main())
