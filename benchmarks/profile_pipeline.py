"""Where the in-process inspection of a 200k-point scan spends its time (issue 12, target
<= 0.10 s): the pipeline's own stage timings and a cProfile of the same call.

A synthetic scan of the seed jaw R at J(lambda_max/2) (``core.scan.synth``: 200k points, sigma
0.02 mm, random pose) is inspected in process from memory (``ScanCloud``: no file reading)
``--repeat`` times after a warm-up; the median of each stage of ``result.timings`` is reported
with the median total, then one more call runs under cProfile and the functions with the
largest own time are listed. CPU time (``time.process_time``) is given beside the wall time:
the machine's 2 cores are shared, so wall times are upper bounds.

    .venv/bin/python benchmarks/profile_pipeline.py [--points 200000] [--repeat 7] [--write]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from _common import host, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SECTION = "## In-process inspection of 200k points: where the time goes (profile_pipeline.py)"


def _increments(stages: dict[str, list[float]]) -> list[str]:
    """Rows of the per-stage time: the pipeline's timings are cumulative from the start of
    ``measure_scan`` (clean, match, datum, fit), ``read`` is on its own."""
    rows = []
    prev: list[float] | None = None
    for k, v in stages.items():
        if k in ("total", "read"):
            continue
        inc = v if prev is None else [b - a for a, b in zip(prev, v, strict=True)]
        rows.append(f"| {k} | {statistics.median(inc):.3f} |")
        prev = v
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--write", action="store_true")
    a = ap.parse_args()

    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.formats import scan_from_points
    from core.scan.nominal import nominal_from_class
    from core.scan.pipeline import inspect_scan
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    tc = ToleranceClass.from_dict((ROOT / "samples" / "scans" / "seed-class.json").read_bytes())
    nominal = nominal_from_class(tc, "right")
    jaw = synth_jaw(nominal, tc.lambda_max / 2)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=a.points, sigma=0.02), rng=5)
    cloud = scan_from_points(np.asarray(pts))
    verdict = str(inspect_scan(cloud, tc, "right").verdict)  # warm-up
    walls: list[float] = []
    cpus: list[float] = []
    stages: dict[str, list[float]] = {}
    load0 = os.getloadavg()[0]
    for _ in range(a.repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = inspect_scan(cloud, tc, "right")
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        for k, v in res.timings.items():
            stages.setdefault(k, []).append(float(v))
    prof = cProfile.Profile()
    prof.enable()
    inspect_scan(cloud, tc, "right")
    prof.disable()
    load1 = os.getloadavg()[0]
    buf = io.StringIO()
    st = pstats.Stats(prof, stream=buf)
    total = sum(v[2] for v in st.stats.values())  # type: ignore[attr-defined]
    own = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:12]  # type: ignore[attr-defined]
    med = statistics.median
    lines = [
        SECTION,
        "",
        f"{utc_now()}, {host()}; load average {load0:.1f} before, {load1:.1f} after (2 shared "
        f"cores: wall times are upper bounds). `inspect_scan` of a {a.points:,}-point synthetic "
        f"scan of the seed jaw R from memory (no file reading), {a.repeat} calls after a "
        f"warm-up; verdict {verdict}. Target (issue 12): <= 0.10 s.",
        "",
        f"Total: median wall {med(walls):.3f} s (min {min(walls):.3f}), median CPU "
        f"{med(cpus):.3f} s (min {min(cpus):.3f}).",
        "",
        "| stage (`result.timings`, cumulative from the stage before) | median s of the stage |",
        "|---|---|",
        *_increments(stages),
        "",
        f"cProfile of one call ({total:.2f} s own time in total under the profiler), the "
        "functions with the largest own time:",
        "",
        "| function | own s | share | calls |",
        "|---|---|---|---|",
    ]
    for (file, line, fn), (_, ncalls, tt, _, _) in own:
        where = f"{Path(file).name}:{line}({fn})" if line else fn
        lines.append(f"| `{where}` | {tt:.3f} | {100 * tt / total:.0f} % | {ncalls} |")
    return publish(SECTION, lines, a.write)


if __name__ == "__main__":
    raise SystemExit(main())
