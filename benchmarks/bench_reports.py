"""Per-inspection report render times (issue 13): PDF (target <= 0.5 s), CSV and QIF 3.

Two inspections of the seed class from synthetic 200k-point scans (a PASS of jaw R and a FAIL
of jaw L with a tilted face, which carries a disposition); the report context is built once,
as the service builds it from the stored rows (overlay with the service's 2000 points), and
each renderer is timed in process after a warm-up call. Writes a section into
docs/benchmarks.md.

    .venv/bin/python benchmarks/bench_reports.py [--repeat N] [--no-write]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import sys
from pathlib import Path

from _common import machine, publish, time_calls, timing_row, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SECTION = "## Per-inspection reports: PDF, CSV, QIF render time (bench_reports.py)"


def _contexts() -> dict[str, object]:
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.scan.formats import scan_from_points
    from core.scan.nominal import nominal_from_class
    from core.scan.pipeline import inspect_scan
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw
    from service.jobs.tasks import OVERLAY_DIGITS, OVERLAY_POINTS, jsonable
    from service.reports.context import ReportContext, jawqc_version

    tc = tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))
    assert tc.lambda_max is not None
    cases = {
        "PASS, jaw R at J(lambda_max/2)": ("right", tc.lambda_max / 2, None),
        "FAIL, jaw L with L2 tilted 0.25 deg (disposition)": (
            "left",
            tc.lambda_max / 2,
            {"L2": (0.0, 0.25)},
        ),
    }
    out: dict[str, object] = {}
    for name, (side, lam, offsets) in cases.items():
        jaw = synth_jaw(nominal_from_class(tc, side), lam, offsets)
        pts, _ = sample_scan(jaw, SampleOptions(n_points=200_000, sigma=0.02), rng=3)
        res = inspect_scan(scan_from_points(pts), tc, side)
        out[name] = ReportContext(
            result=jsonable(res.to_dict()),
            overlay=jsonable(res.overlay_data(tc, max_points=OVERLAY_POINTS), OVERLAY_DIGITS),
            tclass=tc,
            inspected_at=dt.datetime.now(dt.UTC),
            inspection_id="00000000-0000-4000-8000-000000000000",
            serial="SN-BENCH-1",
            station="QC-1",
            operator="bench",
            lot="LOT-1",
            part_name="seed",
            design_name="seed",
            version=jawqc_version(),
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    from service.reports.context import REPORT_FORMATS

    contexts = _contexts()
    load = os.getloadavg()[0]
    rows, sizes = [], []
    for case, ctx in contexts.items():
        for fmt in REPORT_FORMATS:
            target = " (target <= 500 ms)" if fmt.name == "pdf" else ""
            ms = time_calls(lambda f=fmt, c=ctx: f.render(c), args.repeat)  # type: ignore[misc]
            rows.append(timing_row(f"{fmt.name.upper()} — {case}{target}", ms, 1))
            sizes.append(f"{fmt.name} {len(fmt.render(ctx)) / 1024:.0f} KiB")  # type: ignore[arg-type]
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {machine()}. 1-minute load average {load:.1f} at the start. "
        f"In process, after a warm-up call, {args.repeat} renders each; wall time in ms. The "
        "context (stored result, overlay with 2000 profile points, the class) is built once, "
        "as the service does from its rows; the inspection itself is not timed here.",
        "",
        "| report | median | p90 | min | n |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "Output sizes: " + ", ".join(sizes) + ".",
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    raise SystemExit(main())
