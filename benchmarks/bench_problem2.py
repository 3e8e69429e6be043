"""Problem (2) speed on the seed: tolerance_class(design) in process (target median <= 20 ms).

Also times its parts (Problem (1) on J_max, one form-closure test, one trajectory clearance) and
the class-file round trip, then writes a section into docs/benchmarks.md.

    .venv/bin/python benchmarks/bench_problem2.py [--repeat N] [--no-write]
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import os
import platform
import statistics
import sys
from pathlib import Path

import numpy as np
from _common import publish, time_calls, timing_row

ROOT = Path(__file__).resolve().parents[1]

SECTION = "## Problem (2): tolerance class on the seed (bench_problem2.py)"


def _trajectory_scaling(repeat: int) -> list[str]:
    import shapely

    from core.mechanics.geometry import part_geometry
    from core.mechanics.kinematics import contact_kinematics
    from core.mechanics.trajectory import trajectory_clearance

    out = []
    for n in (5, 10, 20, 50, 100, 200):
        ang = np.linspace(-math.pi / 2, 1.5 * math.pi, n, endpoint=False)
        pts = np.column_stack([40 * np.cos(ang), 40 * np.sin(ang)])
        e = pts[1] - pts[0]
        a = -math.atan2(e[1], e[0])
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        v = (pts - pts[0]) @ rot.T
        th = math.radians(20.0)
        vf = v @ np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
        poly = shapely.Polygon(vf)
        z_a, z_b = 0.5 * vf[:, 1].max(), 0.3 * vf[:, 1].max()
        x_a = shapely.LineString([(-1e3, z_a), (1e3, z_a)]).intersection(poly).bounds[2]
        x_b = shapely.LineString([(-1e3, z_b), (1e3, z_b)]).intersection(poly).bounds[0]
        geom = part_geometry(v, v.mean(axis=0), th)
        kin = contact_kinematics(geom, np.array([x_a, z_a]), np.array([x_b, z_b]))
        t_r = kin.translation("right")
        bps = [math.degrees(x) for x in kin.switch_angles_for("right")]
        m = max(1, n // 5)
        boxes = [
            np.array(
                [
                    [x_a + 30 + 0.1 * i, z],
                    [x_a + 31 + 0.1 * i, z],
                    [x_a + 31 + 0.1 * i, z + 1],
                    [x_a + 30 + 0.1 * i, z + 1],
                ]
            )
            for i, z in enumerate(np.linspace(1.0, 80.0, m))
        ]
        res = trajectory_clearance(v, boxes, t_r, 20.0, side="right", breakpoints_deg=bps)
        ms = time_calls(
            lambda v=v, boxes=boxes, t_r=t_r, bps=bps: trajectory_clearance(
                v, boxes, t_r, 20.0, side="right", breakpoints_deg=bps
            ),
            repeat,
        )
        out.append(f"| {n} | {m} | {statistics.median(ms):.2f} | {res.events} |")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=50)
    ap.add_argument(
        "--no-write", action="store_true", help="print only, do not edit docs/benchmarks.md"
    )
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]

    from core.mechanics.admissibility import check_admissible
    from core.mechanics.closure import form_closure
    from core.mechanics.design import module_polygons, parse_design, resolve_plate
    from core.mechanics.geometry import part_geometry
    from core.mechanics.kinematics import contact_kinematics
    from core.mechanics.tolerance_class import ToleranceClass, tolerance_class
    from core.mechanics.trajectory import trajectory_clearance

    seed = parse_design((ROOT / "samples" / "seed" / "design.json").read_text())
    paper = parse_design((ROOT / "samples" / "seed" / "design-paper-labels.json").read_text())
    tc = tolerance_class(seed)
    doc = tc.to_dict()

    pts = np.array([p for s in tc.segments for p in (s.p, s.q)])
    nrm = np.array([s.normal for s in tc.segments for _ in (0, 1)])
    geom = part_geometry(seed.part.vertices, seed.part.com, math.radians(seed.part.theta_f_deg))
    kin = contact_kinematics(geom, tc.toppling_vertex, tc.pushing_vertex)
    pieces = module_polygons(seed.right.segments, resolve_plate(seed, "right"), "right")
    t_r = kin.translation("right")
    bps = [math.degrees(x) for x in kin.switch_angles_for("right")]

    rows = [
        (
            "tolerance_class(seed) — Problem (2), target <= 20 ms",
            time_calls(lambda: tolerance_class(seed), args.repeat),
        ),
        (
            "tolerance_class(paper labels) — J_max fails, FC+length diagnostic",
            time_calls(lambda: tolerance_class(paper), args.repeat),
        ),
        (
            "check_admissible(seed J_max) — Problem (1)",
            time_calls(lambda: check_admissible(seed), args.repeat),
        ),
        (
            "form_closure (8 contacts, one batch of wrench-triple normals)",
            time_calls(lambda: form_closure(pts, nrm, geom.rho), args.repeat),
        ),
        (
            "trajectory_clearance (jaw R, exact events)",
            time_calls(
                lambda: trajectory_clearance(
                    seed.part.vertices, pieces, t_r, 25.0, side="right", breakpoints_deg=bps
                ),
                args.repeat,
            ),
        ),
        (
            "ToleranceClass.from_dict (revision check + Problem (1))",
            time_calls(lambda: ToleranceClass.from_dict(doc), args.repeat),
        ),
    ]
    scale_rows = _trajectory_scaling(max(3, args.repeat // 10))
    lines = [
        SECTION,
        "",
        f"Measured {dt.datetime.now(dt.UTC).strftime('%Y-%m-%d %H:%M UTC')} on {platform.node() or 'this machine'} "
        f"({platform.machine()}, Python {platform.python_version()}), in process after a warm-up call, "
        f"{args.repeat} repetitions each; wall time in ms; load average at the start "
        f"{load:.2f} (other processes share the 2 cores: min is the best estimate of "
        "the unloaded cost).",
        "",
        f"Seed result: lambda_max = {tc.lambda_max:.6f} mm, binding {tc.binding}; "
        f"J_min re-check admissible = {tc.j_min_check['admissible'] if tc.j_min_check else None}.",
        "",
        "| operation | median | p90 | min | n |",
        "|---|---|---|---|---|",
        *(timing_row(n, ms, digits=2) for n, ms in rows),
        "",
        "Trajectory clearance of one jaw vs part size (regular n-gon, n/5 small modules beside "
        "the path, core.mechanics.kinematics translation; exact events with bounding-box pruning):",
        "",
        "| n | modules | median ms | events |",
        "|---|---|---|---|",
        *scale_rows,
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
