"""Problem (1) speed on the seed: check_admissible(design) in process (target median <= 2 ms).

Times the whole check on both seed variants and each stage (validation, contact identification,
kinematics, toppling conditions, pushing, trajectory clearance, form closure), then writes a
section into docs/benchmarks.md (machine, date, method).

    .venv/bin/python benchmarks/bench_problem1.py [--repeat N] [--no-write]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import platform
import statistics
import sys
from pathlib import Path

from _common import publish, time_calls, timing_row

ROOT = Path(__file__).resolve().parents[1]

SECTION = "## Problem (1): admissibility check on the seed (bench_problem1.py)"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=200)
    ap.add_argument(
        "--no-write", action="store_true", help="print only, do not edit docs/benchmarks.md"
    )
    args = ap.parse_args(argv)

    from profile_problem1 import STAGE_LABELS, breakdown

    from core.mechanics.admissibility import check_admissible
    from core.mechanics.design import parse_design
    from core.mechanics.kinematics import contact_kinematics
    from core.mechanics.toppling import ToppleInputs, toppling_check
    from core.mechanics.validation import validate_design
    from core.tolerances import DEFAULT_TOL

    seed = parse_design((ROOT / "samples" / "seed" / "design.json").read_text())
    paper = parse_design((ROOT / "samples" / "seed" / "design-paper-labels.json").read_text())
    res = check_admissible(seed)
    n_regimes = len(res.kinematics.regimes) if res.kinematics is not None else 0
    rows = [
        (
            "check_admissible(seed) — Problem (1), target <= 2 ms",
            time_calls(lambda: check_admissible(seed), args.repeat),
        ),
        (
            "check_admissible(paper labels) — 7 failing codes",
            time_calls(lambda: check_admissible(paper), args.repeat // 4),
        ),
    ]
    per_stage, wrapped = breakdown(seed, args.repeat)
    stage_rows = [(STAGE_LABELS[k], [1e3 * x for x in v]) for k, v in per_stage.items()]
    # toppling cost per theta sample vs n (MECHANICS §12: O(n) per sample)
    from core.mechanics.design import parse_design as _parse
    from tests.support.generators import build_jaws_for_part, random_convex_part

    scale_rows = []
    for n in (5, 10, 20, 50, 100, 200):
        doc = build_jaws_for_part(random_convex_part(11, n, shape="dome"), 11)
        dd = _parse(doc)
        vdn = validate_design(dd)
        if vdn.stopped or vdn.geometry is None:
            continue
        er = [q for sg in vdn.segments["right"] for q in (sg.p, sg.q)]
        el = [q for sg in vdn.segments["left"] for q in (sg.p, sg.q)]
        an, an2 = max(er, key=lambda q: q[1]), min(el, key=lambda q: q[1])
        kn = contact_kinematics(vdn.geometry, an, an2)
        pn = dd.part
        inn = ToppleInputs(
            vdn.geometry, float(an[1]), float(an2[1]), pn.mu_gripper, pn.mu_surface, 0.0
        )
        ms = time_calls(lambda kn=kn, inn=inn: toppling_check(kn, inn), max(5, args.repeat // 20))
        live = sum(1 for r in kn.regimes if not r.lost)
        samples = live * (DEFAULT_TOL.grid_per_regime + 1)
        res_n = toppling_check(kn, inn)
        roots = sum(len(v) for v in res_n.intervals.values())
        scale_rows.append((n, len(kn.regimes), samples, roots, statistics.median(ms), min(ms)))
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    lines = [
        SECTION,
        "",
        f"Measured {now} on {platform.node()} ({platform.machine()}, Python {platform.python_version()}, "
        f"{os.cpu_count()} cores, 1-min load average {load:.2f} at the start), in process after a warm-up "
        f"call; wall time per call in ms (time.perf_counter), median / p90 / min over n calls. Other "
        "processes share the cores, so the min is the best estimate of the unloaded cost.",
        "",
        f"Seed verdict: admissible = {res.admissible}, failures = {list(res.failures)}, "
        f"{n_regimes} regime(s), theta grid {DEFAULT_TOL.grid_per_regime} intervals per regime.",
        "",
        "| operation | median | p90 | min | n |",
        "|---|---|---|---|---|",
        *[timing_row(n, ms) for n, ms in rows],
        "",
        f"Target (median <= 2 ms, stretch 1 ms): "
        f"{'met' if statistics.median(rows[0][1]) <= 2.0 else 'not met'} on this shared machine "
        f"(median {statistics.median(rows[0][1]):.2f} ms, min {min(rows[0][1]):.2f} ms).",
        "",
        "Where the time goes inside one check on the seed (each stage function that "
        "check_admissible calls wrapped with a timer, benchmarks/profile_problem1.py; stages timed "
        "alone in a loop look faster than they are inside the check because their code and data "
        f"stay in the CPU caches). Whole check with the timers: median "
        f"{1e3 * statistics.median(wrapped):.3f} ms; the stages add up to "
        f"{sum(statistics.median(ms) for _, ms in stage_rows):.3f} ms (medians).",
        "",
        "| stage (inside the check) | median | p90 | min | n |",
        "|---|---|---|---|---|",
        *[timing_row(n, ms) for n, ms in stage_rows],
        "",
        "Toppling cost vs part size (dome parts of tests.support.generators with jaws per MECHANICS.md, A/A' "
        "declared as the highest jaw-R / lowest jaw-L endpoint; most fail somewhere, so roots are "
        "refined): regimes grow with n (more switches), the cost per theta sample stays O(n) with a "
        "large constant (numpy call overhead dominates below n = 50).",
        "",
        "| n | regimes | theta samples | failing intervals | median ms | min ms | µs per sample (min) |",
        "|---|---|---|---|---|---|---|",
        *[
            f"| {n} | {r} | {smp} | {rt} | {md:.2f} | {mn:.2f} | {1e3 * mn / max(smp, 1):.1f} |"
            for n, r, smp, rt, md, mn in scale_rows
        ],
        "",
        "Method notes: nothing is memoised across calls (no cache keyed on the design), so "
        "calling the check repeatedly on one design measures a design seen for the first time. "
        "Validation and contact identification do their per-vertex and per-segment work on plain "
        "floats; toppling evaluates all conditions once on the 65-point grid of each regime (a "
        "single live regime is one evaluation with its edges and signs as constants), with m_jam "
        "in closed form (docs/mechanics.md §J) and Brent only where a condition changes sign "
        "(never on the admissible seed); the trajectory clearance runs both jaws in one "
        "vectorised event sweep (closed-form translation, Anderson-Björck refinement, 3 "
        "evaluations on the seed); form closure takes epsilon and t* from one batch of "
        "wrench-triple normals. What remains is numpy per-call overhead spread over a few "
        "hundred small array operations (no stage dominates); the 1 ms stretch would need "
        "compiled kernels.",
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
