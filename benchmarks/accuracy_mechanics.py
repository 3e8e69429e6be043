"""Dense fast-vs-reference comparison of Problem (1) and lambda_max (MECHANICS.md §11 contract).

For N generated designs per kind (scaled/jittered seeds the reference admits, random convex
parts with jaws built per MECHANICS.md that the reference admits, and unfiltered random designs
that mostly fail), run the brute-force reference (tests/reference, theta step 0.01 deg) and the
fast implementation (core.mechanics.admissibility.check_admissible, core.mechanics.tolerance_class.tolerance_class)
and record: agreement of verdicts, code sets and identified contacts, max |delta fail_theta|,
max margin differences and max |delta lambda_max|. Designs whose reference margins are within
1e-3 of their scale are counted but excluded from the agreement figures (§11).

Usage: .venv/bin/python benchmarks/accuracy_mechanics.py [--n 8] [--step 0.01] [--no-write]
Writes the section "accuracy_mechanics" of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import json
import math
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
from tests.reference.compare import compare  # noqa: E402
from tests.reference.corpus import (  # noqa: E402
    admitted_random_design,
    admitted_seed_jitter,
    friction_from_zero,
    refined_design,
    scaled_design,
    single_tip_seed,
    well_conditioned,
)
from tests.support.generators import build_jaws_for_part, jitter_seed_design, random_convex_part  # noqa: E402

#: max |v| of the seed part (mm): the λ contract 1e-4 mm is scaled by rho / SEED_RHO
SEED_RHO = 103.2506

#: seeds of the "raw" recipe whose class is bound by form closure (scan of 3000 seeds)
FC_BOUND_SEEDS = (1136, 1957, 2164, 2324, 2834)


def designs(n: int) -> list[tuple[str, dict[str, Any]]]:
    out: list[tuple[str, dict[str, Any]]] = [
        ("seed", json.loads((ROOT / "samples/seed/design.json").read_text())),
        ("seed-paper", json.loads((ROOT / "samples/seed/design-paper-labels.json").read_text())),
    ]
    for s in FC_BOUND_SEEDS:
        rng = np.random.default_rng(s)
        out.append((f"fc-bound-{s}", build_jaws_for_part(random_convex_part(rng), rng)))
    for s in range(n):
        out.append((f"jitter-{s}", admitted_seed_jitter(1000 + s)))
    for s in range(n):
        out.append((f"random-{s}", admitted_random_design(2000 + s)))
    for s in range(n):
        rng = np.random.default_rng(3000 + s)
        out.append((f"raw-{s}", build_jaws_for_part(random_convex_part(rng), rng)))
    for s in range(n):
        rng = np.random.default_rng(4000 + s)
        out.append(
            (f"jitter3-{s}", jitter_seed_design(rng, scale=float(rng.uniform(0.5, 2)), jitter=3.0))
        )
    for s in range(n):
        rng = np.random.default_rng(5000 + s)
        d = build_jaws_for_part(random_convex_part(rng), rng)
        d["toppling_vertex"] = max(
            (w for g in d["jaws"]["right"]["segments"] for w in g), key=lambda w: w[1]
        )
        d["pushing_vertex"] = min(
            (w for g in d["jaws"]["left"]["segments"] for w in g), key=lambda w: w[1]
        )
        out.append((f"declared-{s}", d))
    return out + issue10_designs(n)


#: name prefixes of the issue 10 item 7 designs
ISSUE10_PREFIXES = ("tip1-", "near-", "mu0-", "scaled-", "refined-")

#: part sizes of the refined designs (issue 10 item 7: 100-300 vertices)
BIG_NS = (100, 200, 300)


def issue10_designs(n: int) -> list[tuple[str, dict[str, Any]]]:
    """Issue 10 item 7: single-tip LENGTH bindings, tips within 0.1 mm of A / A', friction ranges
    containing 0, scaled parts, and parts with 100-300 vertices (tests.reference.corpus)."""
    seed = json.loads((ROOT / "samples/seed/design.json").read_text())
    out: list[tuple[str, dict[str, Any]]] = []
    for side in ("right", "left"):
        for length in (20.0, 10.0, 1.0):
            out.append((f"tip1-{side[0]}-{length:g}", single_tip_seed(seed, side, length)))
        for length in (0.1, 0.07, 0.04):  # the tip within 0.1 mm of A / A'
            out.append((f"near-{side[0]}-{length:g}", single_tip_seed(seed, side, length)))
    for g, sf in ((0.2, None), (None, 0.5), (0.3, 1.0), (5.0, 5.0)):
        out.append((f"mu0-{g}-{sf}", friction_from_zero(seed, g, sf)))
    for s in range(max(1, n // 3)):
        out.append(
            (f"mu0-jitter-{s}", friction_from_zero(admitted_seed_jitter(1000 + s), 0.1, 0.3))
        )
    for k in (1e-3, 1e-1, 10.0, 1e3):
        out.append((f"scaled-seed-{k:g}", scaled_design(seed, k)))
        out.append((f"scaled-tip1-{k:g}", scaled_design(single_tip_seed(seed, "right", 10.0), k)))
    bases = [admitted_random_design(2000 + s) for s in range(max(1, n // 3))]
    for b, base in enumerate(bases):
        for nv in BIG_NS:
            big = refined_design(base, nv)
            if big is not None:
                out.append((f"refined-{b}-{nv}", big))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=6, help="designs per kind (5 kinds)")
    ap.add_argument("--step", type=float, default=0.01, help="reference theta step, deg")
    ap.add_argument(
        "--big-step", type=float, default=0.05, help="reference theta step for >= 100 vertices"
    )
    ap.add_argument(
        "--only-issue10",
        action="store_true",
        help="only the issue 10 item 7 designs, in their own section accuracy_mechanics_issue10",
    )
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--json", type=Path, default=None, help="also dump per-design rows here")
    args = ap.parse_args()
    from core.mechanics.admissibility import check_admissible
    from core.mechanics.tolerance_class import tolerance_class

    rows = []
    t_ref = t_fast = 0.0
    for name, d in issue10_designs(args.n) if args.only_issue10 else designs(args.n):
        v = np.asarray(d["part"]["vertices"], float)
        rho = float(np.max(np.hypot(v[:, 0], v[:, 1])))
        t0 = time.perf_counter()
        step = args.big_step if len(v) >= 100 else args.step
        ref = reference_check(d, dtheta_deg=step, lambda_grid=4, recheck_jmin=False)
        t1 = time.perf_counter()
        design = parse_design(d)
        fast = check_admissible(design).to_dict()
        tc = tolerance_class(design)
        t2 = time.perf_counter()
        t_ref += t1 - t0
        t_fast += t2 - t1
        c = compare(fast, ref)
        lam_f = tc.lambda_max
        lam_r = ref["lambda_max"]
        c["d_lambda"] = (
            abs(lam_f - lam_r)
            if lam_f is not None and lam_r is not None
            else (0.0 if lam_f is None and lam_r is None else math.inf)
        )
        c["binding"] = (tc.binding, ref.get("lambda", {}).get("binding"))
        c["binding_equal"] = str(tc.binding) == str(ref.get("lambda", {}).get("binding"))
        c["lambda_ok"] = c["d_lambda"] <= 1e-4 * max(rho / SEED_RHO, 1e-12)
        c["big"] = len(v) >= 100
        c["name"] = name
        c["conditioned"] = well_conditioned(ref, rho)
        c["ref_admissible"] = ref["admissible"]
        rows.append(c)
        print(
            f"{name:12s} cond={c['conditioned']!s:5s} ref={ref['failures']} fast={c['fast_codes']} "
            f"dth={c['d_fail_theta']} dlam={c['d_lambda']:.2e} dm={max(c['d_margins'].values(), default=0):.2e}",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1, default=str))
    cond = [r for r in rows if r["conditioned"]]
    i10 = [r for r in rows if r["name"].startswith(ISSUE10_PREFIXES)]
    bigs = [r for r in i10 if r["big"]]
    adm = [r for r in cond if r["ref_admissible"]]

    def cnt(key: str, rs: list[dict[str, Any]]) -> str:
        return f"{sum(1 for r in rs if r.get(key))}/{len(rs)}"

    def mx(vals: list[float | None]) -> str:
        vs = [v for v in vals if v is not None]
        return "n/a" if not vs else f"{max(vs):.3g}"

    margin_names = sorted({k for r in adm for k in r["d_margins"]})
    lines = [
        "## Mechanics accuracy: fast vs brute-force reference (MECHANICS.md §11)",
        "",
        f"Measured {utc_now()} on {machine()}.",
        "",
        f"Method: `benchmarks/accuracy_mechanics.py --n {args.n} --step {args.step}`. "
        f"{len(rows)} designs: the two seeds of MECHANICS.md §13, {len(FC_BOUND_SEEDS)} random "
        "designs whose class is bound by form closure, and generated designs (tests.support.generators): "
        f"{args.n} scaled/jittered seeds and {args.n} "
        "random convex parts with jaws built per MECHANICS.md, both kept only if the reference "
        f"admits them; {args.n} unfiltered random designs, {args.n} seeds jittered by 3 mm and "
        f"{args.n} unfiltered random designs with A, A' declared (highest jaw-R, lowest jaw-L "
        "endpoint, so that toppling and trajectory run even when identification fails); most of "
        "the last three kinds fail. Issue 10 item 7 adds (tests/reference/corpus.py): the seed "
        "with the segment ending at A or A' cut to 20, 10, 1 mm (single-tip LENGTH bindings) and "
        "to 0.1, 0.07, 0.04 mm (tip within 0.1 mm of the contact), friction ranges from 0 on the "
        "seed and on admitted jittered seeds, the seed and a single-tip seed scaled by 1e-3, 1e-1, "
        "10, 1e3, and admitted random designs refined to 100, 200, 300 vertices (reference at "
        f"{args.big_step} deg for those); λ_max is compared at 1e-4 mm x rho/rho_seed with the "
        "same binding. Reference: tests/reference/brute.py at "
        f"{args.step} deg, 3-point friction grids, LP wedge test, shapely sweeps, lambda by scan + "
        "bisection to 1e-6 mm. Fast: `check_admissible` + `tolerance_class`. Designs with a "
        "reference margin within 1e-3 of its scale are excluded from the agreement rows (§11). "
        "|Δ fail_theta| compares the fast onset with the reference's first failing sample.",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| designs (well-conditioned / total) | {len(cond)}/{len(rows)} |",
        f"| reference-admissible among well-conditioned | {len(adm)} |",
        f"| equal verdicts | {cnt('verdict_equal', cond)} |",
        f"| equal code sets | {cnt('codes_equal', cond)} |",
        f"| equal identified contacts | {cnt('contacts_equal', [r for r in cond if 'contacts_equal' in r])} |",
        f"| max abs Δ fail_theta (deg) | {mx([r['d_fail_theta'] for r in cond])} |",
        f"| max abs Δ lambda_max (mm) | {mx([r['d_lambda'] for r in cond])} |",
        f"| lambda_max within 1e-4 mm x scale, same binding (all designs) | "
        f"{sum(1 for r in rows if r['lambda_ok'] and r['binding_equal'])}/{len(rows)} |",
        f"| issue 10 item 7 designs: equal verdicts / codes / lambda within contract | "
        f"{cnt('verdict_equal', i10)} / {cnt('codes_equal', i10)} / {cnt('lambda_ok', i10)} |",
        f"| of which 100-300 vertices (reference at {args.big_step} deg) | "
        f"{cnt('verdict_equal', bigs)} / {cnt('codes_equal', bigs)} / {cnt('lambda_ok', bigs)} |",
        f"| max abs Δ trajectory depth proxy per jaw (mm, diagnostic) | {mx([r.get('d_depth') for r in cond])} |",
    ]
    for k in margin_names:
        lines.append(
            f"| max abs Δ margin {k} (admissible designs) | {mx([r['d_margins'].get(k) for r in adm])} |"
        )
    lines += [
        f"| reference time, total (s) | {t_ref:.1f} |",
        f"| fast time, total (s) | {t_fast:.2f} |",
    ]
    bad = [
        r
        for r in cond
        if not (r["verdict_equal"] and r["codes_equal"] and r["lambda_ok"] and r["binding_equal"])
    ]
    if bad:
        lines += ["", "Disagreements (well-conditioned designs):", ""]
        for r in bad:
            lines.append(
                f"- `{r['name']}`: reference {r['ref_codes']}, fast {r['fast_codes']}, "
                f"binding {r['binding']}, |Δλ| {r['d_lambda']:.2e}"
            )
    if args.only_issue10:  # the corpus sentence of the full run does not apply
        lines = [
            ln
            if not ln.startswith("Method:")
            else (
                f"Method: `benchmarks/accuracy_mechanics.py --only-issue10 --n {args.n} --step "
                f"{args.step} --big-step {args.big_step}`: {len(rows)} designs of issue 10 item 7 "
                "(tests/reference/corpus.py): the seed with the segment ending at A or A' cut to "
                "20, 10, 1 mm (single-tip LENGTH bindings, names tip1-*) and to 0.1, 0.07, 0.04 mm "
                "(tip within 0.1 mm of the contact, near-*), friction ranges from 0 on the seed and "
                "on an admitted jittered seed (mu0-*), the seed and a single-tip seed scaled by "
                "1e-3, 1e-1, 10, 1e3 (scaled-*), and an admitted random design refined to 100, "
                "200, 300 vertices (refined-*). Reference: tests/reference/brute.py at "
                f"{args.step} deg ({args.big_step} deg for >= 100 vertices), λ by scan + "
                "bisection; λ_max compared at 1e-4 mm x rho/rho_seed with the same binding."
            )
            for ln in lines
        ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        section = "accuracy_mechanics_issue10" if args.only_issue10 else "accuracy_mechanics"
        if args.only_issue10:
            body = body.replace(
                "## Mechanics accuracy: fast vs brute-force reference (MECHANICS.md §11)",
                "## Mechanics accuracy, issue 10 item 7 designs only (accuracy_mechanics.py "
                "--only-issue10)",
                1,
            )
        write_section(ROOT / "docs" / "benchmarks.md", section, body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
