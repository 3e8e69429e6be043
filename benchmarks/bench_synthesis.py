"""J_max synthesis on random convex parts (issue 15): how often a design is found, whether the
brute-force reference agrees, and how long it takes.

Parts: ``tests.support.generators.random_convex_part(seed, n, shape="dome")`` (a flat base and
n - 2 vertices on a sheared half-ellipse, theta_f = 30-70 % of theta_land; the "ellipse" shape
rolls for large n: theta_land -> 0). For each part:

* ``core.mechanics.synthesis.synthesize_jaws`` (default options): found or the requirement;
* reference verdict on the synthesized design: ``tests.reference.brute.reference_check`` at
  ``--ref-step`` degrees (Problem (1) only): a found design must be admitted;
* reference existence search (n <= ``--exist-max-n``): ``build_jaws_for_part`` with the
  reference as acceptance (``--exist-tries`` random designs per MECHANICS.md at 0.5 deg): a part
  for which synthesis finds nothing but the reference admits a generated design is a miss.

Agreement per part: found and reference-admitted, or not found and no reference-admitted design
(within the tries). Times: wall clock of ``synthesize_jaws`` for n = 5, 20, 50, 100 (one part
each per seed). The machine is shared: figures are upper bounds; the load average and the CPU
steal (``vmstat``) are printed beside them.

    .venv/bin/python benchmarks/bench_synthesis.py [--parts N] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from _common import machine, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SECTION = "## J_max synthesis on random convex parts (bench_synthesis.py)"


def _steal() -> str:
    try:
        out = subprocess.run(["vmstat", "1", "2"], capture_output=True, text=True, timeout=10)
        head = out.stdout.splitlines()[1].split()
        last = out.stdout.splitlines()[-1].split()
        return f"{last[head.index('st')]} %"
    except (OSError, ValueError, IndexError, subprocess.SubprocessError):
        return "n/a"


def _load() -> str:
    return ", ".join(f"{x:.1f}" for x in os.getloadavg())


def run_part(n: int, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    from core.mechanics.synthesis import synthesize_jaws
    from tests.reference.brute import reference_check
    from tests.support.generators import build_jaws_for_part, random_convex_part

    part = random_convex_part(seed, n, shape="dome")
    t0 = time.perf_counter()
    res = synthesize_jaws({"part": part})
    dt = time.perf_counter() - t0
    row: dict[str, Any] = {
        "n": n,
        "seed": seed,
        "seconds": dt,
        "found": res.found,
        "checks": res.search.get("checks", 0),
        "requirement": None if res.failure is None else res.failure.requirement,
        "length_mm": res.contact_length_mm,
        "load": os.getloadavg()[0],
    }
    if res.found and res.design is not None and n <= args.ref_max_n:
        from core.mechanics.design import design_to_dict

        t1 = time.perf_counter()
        ref = reference_check(
            design_to_dict(res.design), dtheta_deg=args.ref_step, lambda_search=False
        )
        row["ref_admits"] = bool(ref["admissible"])
        row["ref_failures"] = sorted(ref.get("failures", []))
        row["ref_seconds"] = time.perf_counter() - t1
    if not res.found and n <= args.exist_max_n:

        def accept(d: dict[str, Any]) -> bool:
            return bool(reference_check(d, dtheta_deg=0.5, lambda_search=False)["admissible"])

        try:
            build_jaws_for_part(part, seed, accept=accept, max_tries=args.exist_tries)
            row["ref_exists"] = True
        except Exception:  # GeometryError: no generated design admitted
            row["ref_exists"] = False
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="5,8,12,20,35,50", help="n of the agreement sample")
    ap.add_argument("--parts", type=int, default=8, help="parts per n (fewer above n = 20)")
    ap.add_argument("--timing-sizes", default="5,20,50,100")
    ap.add_argument("--timing-seeds", type=int, default=2)
    ap.add_argument("--ref-step", type=float, default=0.1, help="reference theta step, deg")
    ap.add_argument("--ref-max-n", type=int, default=50)
    ap.add_argument("--exist-max-n", type=int, default=12)
    ap.add_argument("--exist-tries", type=int, default=6)
    ap.add_argument("--cache", default=str(ROOT / "var" / "bench_synthesis.json"))
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    started, load0, steal0 = utc_now(), _load(), _steal()
    cache = Path(args.cache)
    cache.parent.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = json.loads(cache.read_text()) if cache.exists() else []
    done = {(r["n"], r["seed"]) for r in rows}
    sizes = [int(x) for x in args.sizes.split(",")]
    plan = []
    for n in sizes:
        k = args.parts if n <= 20 else max(2, args.parts // 2)
        plan += [(n, s) for s in range(k)]
    for n in [int(x) for x in args.timing_sizes.split(",")]:
        plan += [(n, s) for s in range(args.timing_seeds) if (n, s) not in plan]
    for n, s in plan:
        if (n, s) in done:
            continue
        row = run_part(n, s, args)
        rows.append(row)
        cache.write_text(json.dumps(rows, indent=1))
        print(json.dumps(row), flush=True)
    load1, steal1 = _load(), _steal()

    lines = [SECTION, ""]
    lines.append(
        f"Measured {started} - {utc_now()} on {machine()}. Load average at the start {load0}, "
        f"at the end {load1}; CPU steal (vmstat) {steal0} / {steal1}. Timings are upper bounds "
        '(2 cores shared by ~7 agents). Parts: `random_convex_part(seed, n, shape="dome")`, '
        "seeds 0.., default `SynthesisOptions` (48 candidates per jaw, 240 checks)."
    )
    lines += [
        "",
        "| n | parts | found | reference admits the found design | not found, reference "
        "found a design (miss) | not found, none found by the reference | agreement | "
        "median s | max s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    agree_all = total_all = 0
    for n in sizes:
        rs = [
            r
            for r in rows
            if r["n"] == n and r["seed"] < (args.parts if n <= 20 else max(2, args.parts // 2))
        ]
        if not rs:
            continue
        found = [r for r in rs if r["found"]]
        adm = [r for r in found if r.get("ref_admits")]
        nf = [r for r in rs if not r["found"]]
        miss = [r for r in nf if r.get("ref_exists") is True]
        none = [r for r in nf if r.get("ref_exists") is False]
        judged = len(found) + len(miss) + len(none)
        agree = len(adm) + len(none)
        agree_all += agree
        total_all += judged
        secs = [r["seconds"] for r in rs]
        lines.append(
            f"| {n} | {len(rs)} | {len(found)} ({100 * len(found) / len(rs):.0f} %) | "
            f"{len(adm)} of {len(found)} | {len(miss) if n <= args.exist_max_n else 'n/a'} | "
            f"{len(none) if n <= args.exist_max_n else 'n/a'} | "
            f"{agree} of {judged} | {statistics.median(secs):.1f} | {max(secs):.1f} |"
        )
    reqs: dict[str, int] = {}
    for r in rows:
        if r["requirement"]:
            reqs[r["requirement"]] = reqs.get(r["requirement"], 0) + 1
    lines += [
        "",
        f"Agreement over the judged parts: {agree_all} of {total_all}. Requirements named when no "
        "design was found (all rows): "
        + ", ".join(f"{k} {v}" for k, v in sorted(reqs.items(), key=lambda kv: -kv[1]))
        + ". A found design is judged by the reference at "
        f"{args.ref_step} deg; a part without a design by the reference's existence search "
        f"(n <= {args.exist_max_n}: {args.exist_tries} designs of `build_jaws_for_part` admitted "
        "by the reference at 0.5 deg), which is itself a sample, not a proof that no jaw exists.",
        "",
        "| n | seeds | found | median s | max s | checks (median) |",
        "|---|---|---|---|---|---|",
    ]
    for n in [int(x) for x in args.timing_sizes.split(",")]:
        rs = [r for r in rows if r["n"] == n and r["seed"] < args.timing_seeds]
        if not rs:
            continue
        secs = [r["seconds"] for r in rs]
        lines.append(
            f"| {n} | {len(rs)} | {sum(r['found'] for r in rs)} | {statistics.median(secs):.2f} | "
            f"{max(secs):.2f} | {statistics.median([r['checks'] for r in rs]):.0f} |"
        )
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
