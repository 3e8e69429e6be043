"""A 50-scan batch of 200k-point scans through ``jawqc serve``, end to end (issue 13).

Starts ``jawqc serve`` (1 uvicorn worker, embedded SQLite, seed class preloaded) on a fresh
data directory for each run and measures, over loopback with httpx:

* **50 single uploads**: ``POST /v1/inspections`` of each scan one after the other (each is
  synchronous at 200k points: 201 with the verdict), total wall time;
* **one batch**: ``POST /v1/batches`` of the same 50 scans (multipart: 50 ``scan`` parts and a
  CSV manifest, 240 MB), the time to the 202 (every scan stored and queued), then polling
  ``GET /v1/batches/{id}`` every 0.5 s until ``completed``, total wall time; and
  ``report.pdf`` of the finished batch.

Each with ``JAWQC_JOB_WORKERS`` 1 (the default) and 2; the ratio is batch / singles at the
same setting. The 50 scans are 25 right and 25 left jaws of the seed class at
J(lambda_max / 2) with different noise seeds (and so different bytes).

    .venv/bin/python benchmarks/bench_batch.py [--scans 50] [--points 200000] [--no-write]
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
from _common import machine, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
SECTION = "## Batch of 50 scans through the service (bench_batch.py)"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _scans(n: int, points: int, tmp: Path) -> list[tuple[str, str, bytes]]:
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    tc = tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))
    out = []
    for i in range(n):
        side = "right" if i % 2 == 0 else "left"
        jaw = synth_jaw(nominal_from_class(tc, side), (tc.lambda_max or 0.0) / 2)
        pts, _ = sample_scan(jaw, SampleOptions(n_points=points), rng=100 + i)
        path = tmp / f"jaw-{i:02d}.ply"
        write_scan(pts, path)
        out.append((path.name, side, path.read_bytes()))
    return out


def _serve(data: Path, port: int, job_workers: int, log: Path) -> subprocess.Popen[bytes]:
    exe = Path(sys.executable).with_name("jawqc")
    env = os.environ | {
        "JAWQC_DATA_DIR": str(data),
        "JAWQC_PORT": str(port),
        "JAWQC_LOG_LEVEL": "WARNING",
        "JAWQC_JOB_WORKERS": str(job_workers),
    }
    env.pop("JAWQC_DATABASE_URL", None)
    with open(log, "wb") as fh:
        proc = subprocess.Popen(
            [str(exe), "serve"], cwd=ROOT, env=env, stdout=fh, stderr=subprocess.STDOUT
        )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise SystemExit(f"server exited: {log.read_text()[-2000:]}")
        try:
            if httpx.get(f"{base}/readyz", timeout=2).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        time.sleep(0.3)
    raise SystemExit("server not ready")


def _stop(proc: subprocess.Popen[bytes]) -> None:
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _session(
    tmp: Path, job_workers: int, tag: str
) -> tuple[subprocess.Popen[bytes], str, dict[str, str], str]:
    port = _free_port()
    log = tmp / f"serve-{tag}.log"
    proc = _serve(tmp / f"var-{tag}", port, job_workers, log)
    m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", log.read_text())
    assert m, log.read_text()
    base, h = f"http://127.0.0.1:{port}", {"X-API-Key": m.group(1)}
    rev = httpx.get(f"{base}/v1/tolerance-classes", headers=h).json()["data"][0]["revision"]
    return proc, base, h, rev


def singles(scans: list[tuple[str, str, bytes]], tmp: Path, job_workers: int) -> dict[str, Any]:
    proc, base, h, rev = _session(tmp, job_workers, f"single-{job_workers}")
    try:
        with httpx.Client(timeout=600) as c:
            t0 = time.perf_counter()
            verdicts = []
            for i, (name, side, data) in enumerate(scans):
                r = c.post(
                    f"{base}/v1/inspections",
                    files={"scan": (name, data)},
                    headers=h,
                    data={"class_revision": rev, "side": side, "serial": f"SN-{i // 2}"},
                )
                assert r.status_code == 201, r.text[:300]
                verdicts.append(r.json()["verdict"])
            wall = time.perf_counter() - t0
    finally:
        _stop(proc)
    return {"wall": wall, "verdicts": verdicts}


def batch(scans: list[tuple[str, str, bytes]], tmp: Path, job_workers: int) -> dict[str, Any]:
    proc, base, h, rev = _session(tmp, job_workers, f"batch-{job_workers}")
    manifest = "file,side,serial,station,lot\n" + "".join(
        f"{name},{side},SN-{i // 2},QC-1,L-1\n" for i, (name, side, _) in enumerate(scans)
    )
    files = [("scan", (name, data)) for name, _, data in scans]
    files.append(("manifest", ("manifest.csv", manifest.encode())))
    try:
        with httpx.Client(timeout=600) as c:
            t0 = time.perf_counter()
            r = c.post(f"{base}/v1/batches", files=files, data={"class_revision": rev}, headers=h)
            accepted = time.perf_counter() - t0
            assert r.status_code == 202, r.text[:500]
            loc = base + r.headers["Location"]
            while True:
                body = c.get(loc, headers=h).json()
                if body["state"] == "completed":
                    break
                time.sleep(0.5)
            wall = time.perf_counter() - t0
            t1 = time.perf_counter()
            pdf = c.get(f"{loc}/report.pdf", headers=h)
            pdf_s = time.perf_counter() - t1
            assert pdf.status_code == 200
    finally:
        _stop(proc)
    return {
        "wall": wall,
        "accepted": accepted,
        "counts": body["counts"],
        "pdf_s": pdf_s,
        "pdf_kib": len(pdf.content) / 1024,
        "mb": sum(len(d) for _, _, d in scans) / 1e6,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scans", type=int, default=50)
    ap.add_argument("--points", type=int, default=200_000)
    ap.add_argument("--job-workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        scans = _scans(args.scans, args.points, tmp)
        load0 = os.getloadavg()[0]
        for jw in args.job_workers:
            s = singles(scans, tmp, jw)
            b = batch(scans, tmp, jw)
            v = b["counts"]["by_verdict"]
            rows.append(
                f"| {jw} | {s['wall']:.1f} | {b['accepted']:.1f} | {b['wall']:.1f} | "
                f"{b['wall'] / s['wall']:.2f} | {b['wall'] / args.scans:.2f} | "
                f"{v['pass']}/{v['fail']}/{v['inconclusive']} | {b['pdf_s']:.2f} ({b['pdf_kib']:.0f} KiB) |"
            )
            print(rows[-1], flush=True)
        load1 = os.getloadavg()[0]
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {machine()}. 1-minute load average {load0:.1f} before and "
        f"{load1:.1f} after. {args.scans} binary PLY scans of {args.points:,} points "
        f"({b['mb']:.0f} MB together), half jaw R and half jaw L; `jawqc serve` with one uvicorn "
        "worker, embedded SQLite, a fresh data directory per run; client: httpx on the same "
        "machine. *Singles*: the scans uploaded one after the other (each synchronous, 201 "
        f"with the verdict). *Batch*: one `POST /v1/batches` ({args.scans} `scan` parts + "
        "manifest; 202 once every scan is stored and queued), then `GET /v1/batches/{id}` "
        "every 0.5 s until completed. Times in s.",
        "",
        f"| JAWQC_JOB_WORKERS | {args.scans} singles | batch: 202 after | batch: completed after | ratio batch / singles | s per scan (batch) | pass/fail/inconclusive | batch report.pdf |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "The singles are inspected in the request threads on the cloud the request has read; "
        "the batch's items by the job pool: each job worker owns one spawned fit process (its "
        "first job pays the process start and imports), which reads the stored scan again and "
        "reports progress to the job row. With two job workers the pool uses both cores, as "
        "far as the machine's other load leaves them free.",
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    raise SystemExit(main())
