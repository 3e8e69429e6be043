"""Scan inspection benchmark: file -> verdict time, CLI cold start, peak memory, vertex accuracy.

Writes the section "## Scan inspection (bench_inspect.py)" of docs/benchmarks.md.

* speed: median wall time of ``core.scan.pipeline.inspect_scan(path, class, "right")`` on binary PLY
  scans of the seed jaw R at J(lambda_max/2) with 100k, 1M and 2M points (sigma 0.02 mm,
  random pose), in process after a warm-up inspection, no pictures;
* peak memory: peak RSS (``VmHWM``) of a fresh process that imports, reads and inspects one file;
* CLI cold start: ``jawqc inspect FILE --class CLASS --side right`` as a subprocess, and a bare
  ``python -c "import core.scan.pipeline, open3d"`` for the import share;
* accuracy: |measured - true| of every vertex (both jaws, 8 per scan pair) over seeds, at sigma
  0.01 / 0.03 / 0.06 mm with 200k points: median and p95.

Usage: ``.venv/bin/python benchmarks/bench_inspect.py [--quick] [--no-write]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import host, replace_section, utc_now

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Scan inspection (bench_inspect.py)"
VENV_BIN = Path(sys.executable).parent


_ONE = """
import resource, sys, time
t0 = time.perf_counter()
from core.scan.pipeline import inspect_scan
from core.mechanics.tolerance_class import ToleranceClass
tc = ToleranceClass.from_dict(open(sys.argv[2]).read())
t1 = time.perf_counter()
r = inspect_scan(sys.argv[1], tc, "right")
t2 = time.perf_counter()
# VmHWM (peak RSS of this process image, kB); ru_maxrss can carry the parent's peak over fork
hwm = [ln.split()[1] for ln in open("/proc/self/status") if ln.startswith("VmHWM")]
peak = int(hwm[0]) if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(peak, t1 - t0, t2 - t1, r.verdict)
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and seeds")
    ap.add_argument(
        "--no-write", action="store_true", help="print only, do not edit docs/benchmarks.md"
    )
    args = ap.parse_args(argv)

    import numpy as np

    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.scan.formats import scan_from_points, write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.pipeline import inspect_scan
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    tc = tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))
    lam = tc.lambda_max / 2
    tmp = Path(tempfile.mkdtemp(prefix="jawqc-bench-"))
    cls = tmp / "class.json"
    cls.write_text(json.dumps(tc.to_dict()))
    nom_r = nominal_from_class(tc, "right")

    sizes = [100_000, 1_000_000, 2_000_000]
    reps = {100_000: 7, 1_000_000: 7, 2_000_000: 5}
    if args.quick:
        reps = {k: 3 for k in reps}
    files: dict[int, Path] = {}
    for n in sizes:
        pts, _ = sample_scan(
            synth_jaw(nom_r, lam), SampleOptions(n_points=n, sigma=0.02), rng=100 + n % 97
        )
        files[n] = write_scan(pts, tmp / f"r{n}.ply")
    # warm-up (imports, Open3D initialisation)
    inspect_scan(files[100_000], tc, "right")
    speed_rows = []
    stage_rows = []
    for n in sizes:
        ts, stages, cpu = [], [], []
        verdict = ""
        for _ in range(reps[n]):
            t = time.perf_counter()
            c0 = time.process_time()
            r = inspect_scan(files[n], tc, "right")
            ts.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c0)
            stages.append(r.timings)
            verdict = r.verdict
        med = statistics.median(ts)
        speed_rows.append(
            (
                n,
                med,
                min(ts),
                max(ts),
                len(ts),
                verdict,
                files[n].stat().st_size,
                statistics.median(cpu),
            )
        )
        keys = ["read", "clean", "match", "datum", "fit", "total"]
        med_st = {k: statistics.median(s[k] for s in stages) for k in keys}
        # the timings are cumulative from the start of measure_scan (except read/total)
        stage_rows.append((n, med_st))
        print(
            f"{n:>9} points: median {med * 1000:.0f} ms (min {min(ts) * 1000:.0f}, n={len(ts)}) {verdict}"
        )

    mem_rows = []
    for n in sizes:
        out = subprocess.run(
            [sys.executable, "-c", _ONE, str(files[n]), str(cls)],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=ROOT,
            check=True,
        ).stdout.split()
        mem_rows.append((n, int(out[0]) / 1024.0, float(out[1]), float(out[2]), out[3]))
        print(f"{n:>9} points: peak RSS {int(out[0]) / 1024:.0f} MiB")

    cli = [
        str(VENV_BIN / "jawqc"),
        "inspect",
        str(files[100_000]),
        "--class",
        str(cls),
        "--side",
        "right",
    ]
    cold, imp = [], []
    for _ in range(3 if args.quick else 5):
        t = time.perf_counter()
        subprocess.run(cli, capture_output=True, timeout=300, check=True)
        cold.append(time.perf_counter() - t)
        t = time.perf_counter()
        subprocess.run(
            [
                sys.executable,
                "-c",
                "import core.scan.pipeline, core.mechanics.tolerance_class, open3d",
            ],
            check=True,
            timeout=300,
        )
        imp.append(time.perf_counter() - t)
    print(
        f"CLI cold start (100k): median {statistics.median(cold):.2f} s; imports {statistics.median(imp):.2f} s"
    )

    acc_rows = []
    seeds = range(4 if args.quick else 12)
    for sigma in (0.01, 0.03, 0.06):
        errs = []
        for seed in seeds:
            for side in ("right", "left"):
                jaw = synth_jaw(nominal_from_class(tc, side), lam)
                pts, truth = sample_scan(
                    jaw, SampleOptions(n_points=200_000, sigma=sigma), rng=1000 + seed
                )
                r = inspect_scan(scan_from_points(pts), tc, side)
                for pair in r.measured.vertices:
                    for mv in pair:
                        tv = np.array(truth["vertices"][mv.label])
                        errs.append(
                            float(np.hypot(*(mv.point - tv)))
                            if mv.point is not None
                            else float("nan")
                        )
        e = np.array(errs)
        ok = e[np.isfinite(e)]
        acc_rows.append(
            (
                sigma,
                float(np.median(ok)),
                float(np.percentile(ok, 95)),
                float(ok.max()),
                len(ok),
                len(e),
            )
        )
        print(
            f"sigma {sigma}: median {np.median(ok) * 1000:.2f} um, p95 {np.percentile(ok, 95) * 1000:.2f} um"
        )

    now = utc_now()
    try:
        load = os.getloadavg()
        load_s = (
            f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) at the end"
        )
    except OSError:
        load_s = "load unknown"
    lines = [
        SECTION,
        "",
        f"Measured {now} on {host()}; {load_s} — other sessions share the 2 cores, so times are "
        "upper bounds for an idle machine.",
        "",
        "Scans: the seed jaw R at J(λ_max/2) (λ = 14.659 mm), noise σ = 0.02 mm along the normal, "
        "random pose, binary little-endian PLY (doubles) written by `core.scan.formats.write_scan`. "
        'File → verdict = `inspect_scan(path, class, "right")` in process after one warm-up '
        "inspection, no pictures (read, check, clean, axis, match both sides, datum, fits, "
        "judgement, Problem (1)).",
        "",
        "| points | file MB | median s | min s | max s | CPU s (median, all threads) | runs | verdict | target |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n, med, lo, hi, k, verdict, size, cpu_s in speed_rows:
        target = "≤ 0.5 s" if n == 1_000_000 else ""
        lines.append(
            f"| {n:,} | {size / 1e6:.1f} | {med:.3f} | {lo:.3f} | {hi:.3f} | {cpu_s:.3f} | {k} | {verdict} | {target} |"
        )
    lines += [
        "",
        "Median stage times (s, cumulative from the start of the pipeline after reading; `read` separate):",
        "",
        "| points | read | clean | match | datum | fit | total |",
        "|---|---|---|---|---|---|---|",
    ]
    for n, st in stage_rows:
        lines.append(
            f"| {n:,} | {st['read']:.3f} | {st['clean']:.3f} | {st['match']:.3f} | {st['datum']:.3f} | "
            f"{st['fit']:.3f} | {st['total']:.3f} |"
        )
    lines += [
        "",
        "Peak memory: peak RSS (`VmHWM`) of a fresh Python process that imports, reads the class "
        "and inspects one file (the imports alone — Open3D, numpy, scipy, shapely — are ~80 MiB).",
        "",
        "| points | peak RSS MiB | imports + class s | inspect s (cold) | verdict |",
        "|---|---|---|---|---|",
    ]
    for n, mib, t_imp, t_insp, verdict in mem_rows:
        lines.append(f"| {n:,} | {mib:.0f} | {t_imp:.2f} | {t_insp:.2f} | {verdict} |")
    lines += [
        "",
        f"CLI cold start, `jawqc inspect` on the 100k file (process start to exit, JSON to a pipe): median "
        f"{statistics.median(cold):.2f} s over {len(cold)} runs; of which a bare "
        f'`python -c "import core.scan.pipeline, core.mechanics.tolerance_class, open3d"` takes '
        f"{statistics.median(imp):.2f} s.",
        "",
        f"Vertex accuracy: 200 000 points per scan, both jaws at J(λ_max/2), {len(seeds)} seeds × 2 jaws × "
        "4 vertices per σ, random pose, no outliers; error = |measured − true| in the profile plane "
        "(truth from the generator, DESIGN.md §5 step 4 rule).",
        "",
        "| σ mm | median µm | p95 µm | max µm | vertices | target |",
        "|---|---|---|---|---|---|",
    ]
    for sigma, med, p95, mx, k, tot in acc_rows:
        target = "p95 ≤ 5 µm" if sigma == 0.03 else ""
        lines.append(
            f"| {sigma} | {med * 1000:.2f} | {p95 * 1000:.2f} | {mx * 1000:.2f} | {k}/{tot} | {target} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if not args.no_write:
        replace_section(SECTION, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
