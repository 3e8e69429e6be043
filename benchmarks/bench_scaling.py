"""Problem (1) time vs part size n, and the speed-up of the fast implementation on the seed.

Scaling: for n = 5, 10, 20, 50, 100, 200 vertices, ``--designs`` "dome" parts
(tests.support.generators.random_convex_part(shape="dome"): flat base, theta_land near 90 deg for every n)
with 0.4 n modules per jaw (the seed's ratio: n = 5, 2 modules per jaw) built by
tests.support.generators.build_jaws_for_part. The contacts are declared (highest jaw-R endpoint, lowest
jaw-L endpoint) so that every design runs the whole of Problem (1) (with many modules the first
touch is often a face, which would stop the evaluation at INPUT_CONTACT_AMBIGUOUS). Each design
is parsed once and ``check_admissible`` timed ``--repeat`` times (minimum); the table reports the
median over designs, the local growth exponent d log t / d log n, and t/t(5) next to (n/5)^3.
The brute-force reference (0.1 deg) is timed once per n for comparison.

Seed speed-up: fast check_admissible / tolerance_class (minimum of ``--repeat-seed`` runs)
against the reference at 0.01 deg (Problem (1) alone, and with lambda_max).

Usage: .venv/bin/python benchmarks/bench_scaling.py [--designs 3] [--no-write]
Writes the section "bench_scaling" of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from _common import machine, utc_now, write_section

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from core.mechanics.design import parse_design  # noqa: E402
from tests.reference import reference_check  # noqa: E402
from tests.support.generators import build_jaws_for_part, random_convex_part  # noqa: E402

NS = (5, 10, 20, 50, 100, 200)


def scaling_design(n: int, seed: int) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    part = random_convex_part(rng, n, shape="dome")
    d = build_jaws_for_part(part, rng, modules=max(1, round(0.4 * n)))
    r = [w for s in d["jaws"]["right"]["segments"] for w in s]
    lft = [w for s in d["jaws"]["left"]["segments"] for w in s]
    d["toppling_vertex"] = max(r, key=lambda w: w[1])
    d["pushing_vertex"] = min(lft, key=lambda w: w[1])
    return d


def _time(fn: Any, repeat: int) -> float:
    """Minimum wall time of ``repeat`` calls (the best estimate on shared, loaded cores)."""
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return min(ts)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--repeat-seed", type=int, default=50)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    from core.mechanics.admissibility import check_admissible
    from core.mechanics.tolerance_class import tolerance_class

    # ---- seed speed-up
    seed_doc = json.loads((ROOT / "samples/seed/design.json").read_text())
    seed = parse_design(seed_doc)
    check_admissible(seed)
    tolerance_class(seed)
    f1 = _time(lambda: check_admissible(seed), args.repeat_seed)
    f2 = _time(lambda: tolerance_class(seed), max(5, args.repeat_seed // 5))
    t0 = time.perf_counter()
    reference_check(seed_doc, dtheta_deg=0.01, lambda_search=False)
    r1 = time.perf_counter() - t0
    t0 = time.perf_counter()
    reference_check(seed_doc, dtheta_deg=0.01, lambda_search=True, recheck_jmin=False)
    r2 = time.perf_counter() - t0
    print(
        f"seed: fast P1 {f1 * 1e3:.2f} ms, P2 {f2 * 1e3:.2f} ms; ref P1 {r1:.2f} s, P2 {r2:.2f} s"
    )

    # ---- scaling
    rows = []
    for n in NS:
        meds, codes, refs = [], [], []
        for s in range(args.designs):
            d = scaling_design(n, 100 * n + s)
            design = parse_design(d)
            res = check_admissible(design)
            codes.append(len(res.failures))
            meds.append(_time(lambda design=design: check_admissible(design), args.repeat))
        t0 = time.perf_counter()
        reference_check(scaling_design(n, 100 * n), dtheta_deg=0.1, lambda_search=False)
        refs.append(time.perf_counter() - t0)
        d0 = scaling_design(n, 100 * n)
        m = f"{len(d0['jaws']['right']['segments'])}/{len(d0['jaws']['left']['segments'])}"
        rows.append((n, m, statistics.median(meds), refs[0]))
        print(
            f"n={n:4d} m={m} fast {statistics.median(meds) * 1e3:9.2f} ms  ref(0.1deg) {refs[0]:.2f} s"
        )
    ln = np.log([r[0] for r in rows])
    lt = np.log([r[2] for r in rows])
    slope = float(np.polyfit(ln, lt, 1)[0])
    slope_big = float(np.polyfit(ln[-3:], lt[-3:], 1)[0])
    lines = [
        "## Problem (1) scaling and speed-up over the reference",
        "",
        f"Measured {utc_now()} on {machine()}.",
        "",
        f"Method: `benchmarks/bench_scaling.py --designs {args.designs} --repeat {args.repeat}`. "
        "Seed: in-process minimum of repeated calls on the parsed design "
        f"({args.repeat_seed} runs for Problem (1), {max(5, args.repeat_seed // 5)} for Problem (2)); "
        "the reference (tests/reference/brute.py, 0.01 deg, one run) computes the same quantities "
        "by brute force.",
        "",
        "| seed (MECHANICS.md §13) | fast | reference (0.01 deg) | speed-up |",
        "|---|---|---|---|",
        f"| Problem (1) `check_admissible` | {f1 * 1e3:.2f} ms | {r1:.2f} s | {r1 / f1:,.0f}x |",
        f"| Problem (2) `tolerance_class` | {f2 * 1e3:.2f} ms | {r2:.2f} s | {r2 / f2:,.0f}x |",
        "",
        f"Scaling: {args.designs} dome parts per n, 0.4 n modules per jaw, contacts declared so the "
        "whole of Problem (1) runs; fast time = median over designs of the minimum of "
        f"{args.repeat} calls. Exponent = local slope d log t / d log n. The cost depends on the number of regimes and of sign changes to bracket, not on n alone, so single designs vary (the reference column is one design per n and stops early where contacts are lost).",
        "",
        "| n | modules R/L (first design) | fast Problem (1) (ms) | exponent vs previous n | t/t(5) | (n/5)^3 | reference 0.1 deg, first design (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for j, (n, m, t, tr) in enumerate(rows):
        ex = "" if j == 0 else f"{math.log(t / rows[j - 1][2]) / math.log(n / rows[j - 1][0]):.2f}"
        lines.append(
            f"| {n} | {m} | {t * 1e3:.2f} | {ex} | {t / rows[0][2]:.1f} | {(n / 5) ** 3:,.0f} | {tr:.2f} |"
        )
    lines += [
        "",
        f"Least-squares growth exponent over all n: {slope:.2f}; over n = 50-200: {slope_big:.2f} "
        "(O(n^3) would be 3).",
    ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section(ROOT / "docs" / "benchmarks.md", "bench_scaling", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
