"""Peak memory of a large upload and of its inspection, against the point array (issue 11 item 3).

For each point count N (default 1 M, 5 M, 20 M) a synthetic scan of the seed jaw is written as
ASCII XYZ (the worst case: a text format counted in a streaming pass) and then measured twice,
each time in a separate process whose peak resident set (``VmHWM``) is read:

* **request**: ``jawqc serve`` (1 worker, embedded SQLite, ``JAWQC_JOB_WORKERS=0`` so no fit
  runs in it, ``JAWQC_SYNC_MAX_POINTS`` below N so the scan is only counted) receives the
  file as a raw ``POST /v1/inspections`` body streamed from disk, counts its points, stores it
  and answers 202. The server's ``VmHWM`` after the answer minus its ``VmHWM`` after start-up
  and one small upload is what receiving, counting and storing cost.
* **fit**: a fresh Python process does what a job's fit process does
  (``core.scan.formats.read_scan`` of the stored file, then ``core.scan.pipeline.inspect_scan``
  against the seed class); its ``VmHWM`` minus that of the same process
  stopping right before ``read_scan`` (Open3D imported) is what the inspection costs.

Both are divided by the point array, N x 3 float64 = 24 N bytes (targets: request <= 3 x,
fit <= 6 x, plus a constant). Writes a section into docs/benchmarks.md.

    .venv/bin/python benchmarks/bench_memory.py [--points 1000000 5000000 20000000] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
from _common import host, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Memory: large uploads and their inspection (bench_memory.py)"

FIT = """
import json, re, sys, time
from pathlib import Path
sys.path.insert(0, {root!r})
from core.mechanics.design import parse_design
from core.mechanics.tolerance_class import tolerance_class
from core.scan.formats import read_scan
from core.scan.pipeline import inspect_scan
import open3d  # (read_scan imports it lazily: part of the constant, not of the scan)
tc = tolerance_class(parse_design(Path({design!r}).read_text()))
def hwm():
    st = Path("/proc/self/status").read_text()
    return int(re.search(r"^VmHWM:\\s+(\\d+) kB", st, re.M).group(1)) * 1024
if sys.argv[2] == "baseline":
    print(json.dumps({{"hwm": hwm()}}))
    sys.exit(0)
t0 = time.perf_counter()
cloud = read_scan(sys.argv[1], "xyz")
t1 = time.perf_counter()
res = inspect_scan(cloud, tc, "right")
print(json.dumps({{"read_s": t1 - t0, "fit_s": time.perf_counter() - t1,
                  "verdict": str(res.verdict), "n": cloud.n_points, "hwm": hwm()}}))
"""


def _vm_hwm(pid: int) -> int:
    """Peak resident set of a process in bytes (``VmHWM`` of /proc/<pid>/status)."""
    m = re.search(r"^VmHWM:\s+(\d+) kB", Path(f"/proc/{pid}/status").read_text(), re.M)
    assert m is not None
    return int(m.group(1)) * 1024


def _write_scan(path: Path, n_points: int) -> None:
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    tc = tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))
    jaw = synth_jaw(nominal_from_class(tc, "right"), (tc.lambda_max or 0.0) / 2)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=n_points), rng=3)
    write_scan(pts, path, ascii=True)


def _fit_rss(path: Path, mode: str) -> tuple[int, dict[str, Any]]:
    """Peak RSS (bytes, its own ``VmHWM`` at the end: ``ru_maxrss`` would count the memory of
    the forked benchmark process before ``exec``) of a process doing a fit's work on ``path``
    (or stopping before it)."""
    code = FIT.format(root=str(ROOT), design=str(ROOT / "samples" / "seed" / "design.json"))
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(path), mode], cwd=ROOT, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None
    out = proc.stdout.read()
    if proc.wait() != 0:
        raise SystemExit(f"fit process failed ({proc.returncode})")
    doc: dict[str, Any] = json.loads(out)
    return int(doc["hwm"]), doc


def _request_rss(path: Path, tmp: Path, n_points: int) -> dict[str, Any]:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_service import _free_port, _stop

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    tmp.mkdir(parents=True, exist_ok=True)
    log = tmp / "serve.log"
    env = os.environ | {
        "JAWQC_DATA_DIR": str(tmp / "var"),
        "JAWQC_PORT": str(port),
        "JAWQC_LOG_LEVEL": "WARNING",
        "JAWQC_JOB_WORKERS": "0",
        "JAWQC_SYNC_MAX_POINTS": "1000",
        "JAWQC_MAX_UPLOAD_BYTES": str(2 << 30),
        "JAWQC_MAX_POINTS": str(10 * n_points),
    }
    env.pop("JAWQC_DATABASE_URL", None)
    exe = Path(sys.executable).with_name("jawqc")
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [str(exe), "serve", "--workers", "1"], cwd=ROOT, env=env, stdout=out,
            stderr=subprocess.STDOUT,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline or proc.poll() is not None:
                raise SystemExit(f"server not ready: {log.read_text()[-2000:]}")
            time.sleep(0.2)
        m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", log.read_text())
        assert m is not None
        h = {"X-API-Key": m.group(1), "Content-Type": "application/octet-stream"}
        rev = httpx.get(f"{base}/v1/tolerance-classes", headers=h).json()["data"][0]["revision"]
        url = f"{base}/v1/inspections?class_revision={rev}&side=right&format=xyz"
        warm = httpx.post(url, content=b"1 2 3\n" * 2000, headers=h, timeout=60)
        assert warm.status_code == 202, warm.text
        before = _vm_hwm(proc.pid)
        t0 = time.perf_counter()
        with open(path, "rb") as fh:
            r = httpx.post(url, content=fh, headers=h, timeout=3600)
        wall = time.perf_counter() - t0
        assert r.status_code == 202, r.text
        assert r.json()["scan"]["n_points"] == n_points, r.text
        after = _vm_hwm(proc.pid)
        return {"before": before, "after": after, "wall": wall}
    finally:
        _stop(proc)


def _mb(b: float) -> str:
    return f"{b / 1e6:,.0f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, nargs="+", default=[1_000_000, 5_000_000, 20_000_000])
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(dir=ROOT / "var" if (ROOT / "var").is_dir() else None) as t:
        tmp = Path(t)
        for n in args.points:
            path = tmp / f"scan-{n}.xyz"
            _write_scan(path, n)
            size = path.stat().st_size
            load0 = os.getloadavg()[0]
            req = _request_rss(path, tmp / f"req-{n}", n)
            base, _ = _fit_rss(path, "baseline")
            peak, fit = _fit_rss(path, "fit")
            load1 = os.getloadavg()[0]
            arr = 24 * n
            rows.append(
                f"| {n:,} | {size / 1e6:,.0f} | {_mb(arr)} | {_mb(req['before'])} | "
                f"{_mb(req['after'])} | {(req['after'] - req['before']) / arr:.2f} | "
                f"{req['wall']:.1f} | {_mb(base)} | {_mb(peak)} | {(peak - base) / arr:.2f} | "
                f"{fit['read_s']:.1f} + {fit['fit_s']:.1f} | {fit['verdict']} | "
                f"{load0:.1f} / {load1:.1f} |"
            )
            print(rows[-1], flush=True)
            path.unlink()
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {host()} (`benchmarks/bench_memory.py`; method in its "
        "docstring). Synthetic ASCII XYZ scans of the seed jaw; the array is the point array "
        "N x 3 float64. *Request*: peak RSS (VmHWM) of the `jawqc serve` worker before the upload "
        "(after start and a small upload) and after receiving, counting (one streaming pass) "
        "and storing it, the scan queued (202). *Fit*: VmHWM of a process doing a job's "
        "work (`read_scan` + `inspect_scan`), the baseline the same process stopping before "
        "`read_scan`. The 1-minute load average before / after each row is the last column "
        "(the machine was shared).",
        "",
        "| points | file MB | array MB | request before MB | request peak MB | request (peak - before) / array | upload s | fit baseline MB | fit peak MB | fit (peak - baseline) / array | read + fit s | verdict | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "Targets (issue 11 item 3): request <= 3 x the array, fit <= 6 x, each plus a constant.",
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
