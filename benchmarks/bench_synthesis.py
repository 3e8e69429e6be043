"""J_max synthesis on random convex parts (issue 15): how often a design is found, whether the
brute-force reference agrees, and how long it takes.

Two samples, both from ``tests.support.generators``:

* **A, parts known to admit a jaw**: the parts of ``tests.reference.corpus.admitted_random_design``
  (random parts, n = 4..8, with jaws built per MECHANICS.md that the reference admits). The
  synthesis must find a design on every one; its total contact length is compared with the
  generated (admitted) design's.
* **B, random parts** ``random_convex_part(seed, n)`` (default "ellipse" shape, theta_f = 30-70 %
  of theta_land) for n = 5..50: the fraction for which a design is found and the requirement
  named otherwise. For n <= ``--exist-max-n`` a part without a design gets the reference's
  existence search (``build_jaws_for_part`` with the reference as acceptance, ``--exist-tries``
  designs at 0.5 deg): a part for which the reference admits a generated design but the
  synthesis finds none is a miss.

Every found design is judged by ``tests.reference.brute.reference_check`` at ``--ref-step`` deg
(Problem (1)). Agreement per part: found and reference-admitted, or not found and no
reference-admitted design (within the tries). Times: wall clock of ``synthesize_jaws`` for
n = 5, 20, 50, 100. The machine is shared: figures are upper bounds; the load average and the
CPU steal (``vmstat``) are printed beside them.

    .venv/bin/python benchmarks/bench_synthesis.py [--parts N] [--admitted N] [--no-write]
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


def run_part(sample: str, n: int, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    from core.mechanics.design import parse_design
    from core.mechanics.synthesis import contact_length, synthesize_jaws
    from tests.reference.brute import reference_check
    from tests.reference.corpus import admitted_random_design
    from tests.support.generators import build_jaws_for_part, random_convex_part

    generated = None
    if sample == "A":
        generated = admitted_random_design(seed)
        part = generated["part"]
        n = len(part["vertices"])
    else:
        part = random_convex_part(seed, n)
    t0 = time.perf_counter()
    res = synthesize_jaws({"part": part})
    dt = time.perf_counter() - t0
    row: dict[str, Any] = {
        "sample": sample,
        "n": n,
        "seed": seed,
        "seconds": dt,
        "found": res.found,
        "checks": res.search.get("checks", 0),
        "requirement": None if res.failure is None else res.failure.requirement,
        "length_mm": res.contact_length_mm,
        "load": os.getloadavg()[0],
    }
    if generated is not None:
        row["ref_exists"] = True
        row["generated_mm"] = contact_length(parse_design(generated))
    if res.found and res.design is not None and n <= args.ref_max_n:
        from core.mechanics.design import design_to_dict

        t1 = time.perf_counter()
        ref = reference_check(
            design_to_dict(res.design), dtheta_deg=args.ref_step, lambda_search=False
        )
        row["ref_admits"] = bool(ref["admissible"])
        row["ref_failures"] = sorted(ref.get("failures", []))
        row["ref_seconds"] = time.perf_counter() - t1
    if not res.found and sample == "B" and n <= args.exist_max_n:

        def accept(d: dict[str, Any]) -> bool:
            return bool(reference_check(d, dtheta_deg=0.5, lambda_search=False)["admissible"])

        try:
            build_jaws_for_part(part, seed, accept=accept, max_tries=args.exist_tries)
            row["ref_exists"] = True
        except Exception:  # GeometryError: no generated design admitted
            row["ref_exists"] = False
    return row


def _parts(n: int, args: argparse.Namespace) -> int:
    return int(args.parts if n <= 20 else max(2, args.parts // 2))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="5,8,12,20,35,50", help="n of the agreement sample")
    ap.add_argument("--parts", type=int, default=6, help="parts per n of sample B (half above 20)")
    ap.add_argument("--admitted", type=int, default=8, help="parts of sample A")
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
    done = {(r["sample"], r["n"] if r["sample"] == "B" else 0, r["seed"]) for r in rows}
    sizes = [int(x) for x in args.sizes.split(",")]
    plan = [("A", 0, s) for s in range(args.admitted)]
    for n in sizes:
        plan += [("B", n, s) for s in range(_parts(n, args))]
    for n in [int(x) for x in args.timing_sizes.split(",")]:
        plan += [("B", n, s) for s in range(args.timing_seeds) if ("B", n, s) not in plan]
    for key in plan:
        if key in done:
            continue
        row = run_part(*key, args)
        rows.append(row)
        cache.write_text(json.dumps(rows, indent=1))
        print(json.dumps(row), flush=True)
    load1, steal1 = _load(), _steal()

    lines = [SECTION, ""]
    lines.append(
        f"Measured {started} - {utc_now()} on {machine()}. Load average at the start {load0}, "
        f"at the end {load1}; CPU steal (vmstat) {steal0} / {steal1}. Timings are upper bounds "
        "(2 cores shared by ~7 agents); default `SynthesisOptions` (48 candidates per jaw, 240 "
        "checks)."
    )
    ra = [r for r in rows if r["sample"] == "A" and r["seed"] < args.admitted]
    if ra:
        fa = [r for r in ra if r["found"]]
        ratios = [r["length_mm"] / r["generated_mm"] for r in fa if r.get("generated_mm")]
        lines += [
            "",
            f"**A, parts known to admit a jaw** (`admitted_random_design(seed)`, seeds 0-"
            f"{args.admitted - 1}, n = {min(r['n'] for r in ra)}-{max(r['n'] for r in ra)}): "
            f"design found on {len(fa)} of {len(ra)}; the reference admits "
            f"{sum(bool(r.get('ref_admits')) for r in fa)} of {len(fa)} found designs; total "
            "contact length / the generated admitted design's: median "
            f"{statistics.median(ratios) if ratios else float('nan'):.2f}, min "
            f"{min(ratios) if ratios else float('nan'):.2f}; synthesis time median "
            f"{statistics.median([r['seconds'] for r in ra]):.1f} s, max "
            f"{max(r['seconds'] for r in ra):.1f} s.",
            "",
            "**B, random parts** (`random_convex_part(seed, n)`):",
        ]
    lines += [
        "",
        "| n | parts | found | reference admits the found design | not found, reference "
        "found a design (miss) | not found, none found by the reference | agreement | "
        "median s | max s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    agree_all = total_all = 0
    for n in sizes:
        rs = [r for r in rows if r["sample"] == "B" and r["n"] == n and r["seed"] < _parts(n, args)]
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
        if r["requirement"] and r["sample"] == "B":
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
        rs = [
            r for r in rows if r["sample"] == "B" and r["n"] == n and r["seed"] < args.timing_seeds
        ]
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
