"""Coverage of the stated U on realistic virtual scans (issue 12: >= 95 % per kind).

Each case builds a seed jaw (R or L) in a random state - lambda uniform in [2, lambda_max - 2]
or the target lambda_max / 2, each contact face offset by N(0, 0.01) mm and tilted by
N(0, 0.02) deg - and scans it with the virtual structured-light scanner of
``core.scan.scanner`` (ray casting with camera and projector occlusion, grazing dropout,
noise along the ray, mixed pixels, per-view registration error): set-ups ``end`` (standing on
its end face on the table, the scanner's 3 default views) and ``free`` (4 views, 2 of them from
below so that D2 is seen), 320-480 pixels wide, sigma 0.015-0.03 mm,
registration error 0.002-0.008 mm. By default the scene goes to the pipeline as the scanner
delivers it (a table under ``end``, a toe clamp in every 8th scan, mixed pixels) and the
pipeline finds the jaw in it; ``--crop`` cuts the objects by the scanner's per-point labels
first (mixed pixels within 2 mm of the jaw's box stay). Each scan is inspected with the scanner's sigma and registration error
(what a registered station states), and every characteristic is compared with its truth:

* ``lambda:T``: the truth's lambda_i;
* ``vertex:V``: |true vertex - class A| (the true characteristic value);
* ``profile:F``: the largest distance of the true face line from the nominal line over the
  measured evaluated length (true faces are straight: form 0).

Coverage = fraction with |measured - true| <= U. Written to docs/benchmarks.md.

    .venv/bin/python benchmarks/bench_coverage.py [--scans 56] [--seed 12] [--crop] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from _common import machine, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SECTION = "## Coverage of the stated U on virtual scans (bench_coverage.py)"
KINDS = ("lambda", "vertex_position", "profile")


def _true_profile(truth_seg: np.ndarray, nom: Any, k: int, t_from: float, t_to: float) -> float:
    """Largest distance of the true (straight) face from the nominal line over [t_from, t_to]
    (mm from the nominal p along the nominal segment)."""
    p0, e0, n0 = nom.segments[k, 0], nom.direction(k), nom.outward_normal(k)
    a, b = truth_seg
    d = (b - a) / np.hypot(*(b - a))
    nt = np.array([-d[1], d[0]])
    out = 0.0
    for t in (t_from, t_to):
        q = p0 + t * e0
        dev = float((a - q) @ nt) / float(n0 @ nt)  # along n0 from the nominal to the true line
        out = max(out, abs(dev))
    return out


def run_case(tc: Any, i: int, gen: np.random.Generator, crop: bool) -> list[dict[str, Any]]:
    from core.scan.formats import scan_from_points
    from core.scan.nominal import nominal_from_class
    from core.scan.pipeline import InspectOptions, inspect_scan
    from core.scan.scanner import SceneOptions, scan_scene
    from core.scan.synth import synth_jaw

    side = "right" if i % 2 == 0 else "left"
    nom = nominal_from_class(tc, side)
    lam = tc.lambda_max / 2 if i % 3 == 0 else float(gen.uniform(2.0, tc.lambda_max - 2.0))
    labels = nom.labels()
    offsets = {lab: (float(gen.normal(0.0, 0.01)), float(gen.normal(0.0, 0.02))) for lab in labels}
    jaw = synth_jaw(nom, lam, offsets)
    setup = "end" if i % 4 != 3 else "free"
    sigma = float(gen.uniform(0.015, 0.03))
    reg = float(gen.uniform(0.002, 0.008))
    opt = SceneOptions(
        setup=setup,
        objects=(("table", "clamp") if i % 8 == 5 else ("table",)) if setup == "end" else (),
        # held in the air, the jaw's bottom face D2 needs views from below as well
        views=() if setup == "end" else ("front-left", "front-right", (0.0, -40.0), (180.0, -40.0)),
        pixels=int(gen.choice([320, 400, 480])),
        sigma=sigma,
        registration_error=reg,
    )
    sc = scan_scene(jaw, opt, rng=int(gen.integers(0, 2**31 - 1)))
    objects = ("table", "vise", "clamp", "clutter", "mixed")
    jaw_pts = np.isin(sc.labels, [j for j, n in enumerate(sc.names) if n not in objects])
    P = np.asarray(sc.points)
    lo, hi = P[jaw_pts].min(axis=0) - 2.0, P[jaw_pts].max(axis=0) + 2.0
    mixed = sc.labels == (sc.names.index("mixed") if "mixed" in sc.names else -1)
    near = np.all((P - lo >= 0) & (hi - P >= 0), axis=1)  # mixed pixels at the jaw's edges stay
    pts = P[jaw_pts | (mixed & near)] if crop else P
    t0 = time.perf_counter()
    res = inspect_scan(
        scan_from_points(pts),
        tc,
        side,
        options=InspectOptions(scanner_sigma=sigma, registration_error=reg),
    )
    dt_s = time.perf_counter() - t0
    truth = sc.truth
    rows = []
    A = nom.contact
    for c in res.characteristics:
        if str(c.kind) not in KINDS or c.value is None:
            continue
        if c.kind == "lambda":
            true = float(truth["lambda_i"][c.feature])
        elif c.kind == "vertex_position":
            true = float(np.hypot(*(np.asarray(truth["vertices"][c.feature]) - A)))
        else:
            k = labels.index(c.feature)
            det = c.details or {}
            true = _true_profile(
                np.asarray(truth["segments"][k]), nom, k, det["evaluated_from"], det["evaluated_to"]
            )
        rows.append(
            {
                "case": i,
                "side": side,
                "setup": setup,
                "kind": str(c.kind),
                "name": c.name,
                "method": c.method,
                "value": c.value,
                "true": true,
                "U": c.U,
                "err": c.value - true,
                "covered": abs(c.value - true) <= c.U,
                "n_points": len(pts),
                "seconds": dt_s,
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=56)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--json", default=None, help="also write every row here")
    ap.add_argument("--crop", action="store_true", help="cut the table and objects by label")
    args = ap.parse_args(argv)
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    tc = tolerance_class(parse_design((ROOT / "samples/seed/design.json").read_bytes()))
    gen = np.random.default_rng(args.seed)
    rows: list[dict[str, Any]] = []
    failed: list[str] = []
    t0 = time.perf_counter()
    for i in range(args.scans):
        try:
            rows += run_case(tc, i, gen, args.crop)
        except Exception as exc:  # an inspection that errors is reported, not hidden
            failed.append(f"case {i}: {type(exc).__name__}: {exc}")
        print(f"case {i + 1}/{args.scans}: {len(rows)} rows", flush=True)
    wall = time.perf_counter() - t0
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    lines = [
        SECTION,
        "",
        f"{utc_now()}; {machine()}; {args.scans} virtual scans (seed {args.seed}), "
        f"{wall:.0f} s wall for scanning and inspecting all of them (load above: an upper bound).",
        "",
        "| kind | characteristics | covered (abs(measured - true) <= U) | coverage | median U mm "
        "| median abs err mm | worst abs err / U |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind in KINDS:
        sel = [r for r in rows if r["kind"] == kind]
        if not sel:
            continue
        cov = sum(r["covered"] for r in sel)
        worst = max(sel, key=lambda r: abs(r["err"]) / max(r["U"], 1e-12))
        lines.append(
            f"| {kind} | {len(sel)} | {cov} | {100.0 * cov / len(sel):.1f} % "
            f"| {float(np.median([r['U'] for r in sel])):.4f} "
            f"| {float(np.median([abs(r['err']) for r in sel])):.4f} "
            f"| {abs(worst['err']) / max(worst['U'], 1e-12):.2f} ({worst['name']}, case "
            f"{worst['case']}) |"
        )
    n_pts = [r["n_points"] for r in rows]
    secs = sorted({(r["case"], r["seconds"]) for r in rows})
    lines += [
        "",
        f"Scans ({'table and objects cut by label' if args.crop else 'whole scenes'}): set-ups end "
        "(on the table, a toe clamp in every 8th; 3 views) and free (4 views, 2 from below), "
        f"{min(n_pts) if n_pts else 0}-{max(n_pts) if n_pts else 0} points, sigma "
        "0.015-0.03 mm, registration error 0.002-0.008 mm; inspection median "
        f"{float(np.median([s for _, s in secs])) if secs else 0:.2f} s per scan.",
    ]
    if failed:
        lines += ["", f"Inspections that raised ({len(failed)}):", ""]
        lines += [f"- {f}" for f in failed]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    raise SystemExit(main())
