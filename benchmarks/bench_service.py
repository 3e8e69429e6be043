"""HTTP throughput and latency of ``jawqc serve`` on loopback (issue 5 benchmarks).

Starts ``jawqc serve`` with 1 and then 2 uvicorn workers on a fresh data directory (embedded
SQLite, seed preloaded), and drives it with a small asyncio + httpx load generator in this
process:

* GET /v1/inspections/{id} of one stored inspection, ``--get-concurrency`` clients for
  ``--get-seconds`` seconds;
* POST /v1/inspections of a synthetic 200k-point binary PLY of the seed jaw (synchronous:
  201 with the verdict), ``--upload-concurrency`` clients for ``--upload-requests`` requests.

Reports requests/s and p50/p99 latency and writes a section into docs/benchmarks.md. The
load generator shares the machine's cores with the server, so figures are lower bounds.

    .venv/bin/python benchmarks/bench_service.py [--no-write]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
import numpy as np
from _common import host, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Service: HTTP throughput and latency (bench_service.py)"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start(data: Path, port: int, workers: int, log: Path) -> subprocess.Popen[bytes]:
    exe = Path(sys.executable).with_name("jawqc")
    cmd = [str(exe), "serve", "--workers", str(workers)]
    env = os.environ | {
        "JAWQC_DATA_DIR": str(data),
        "JAWQC_PORT": str(port),
        "JAWQC_LOG_LEVEL": "WARNING",
        # one key from one address: raise the rates so the load is measured, not refused
        # (bursts and leases stay at their defaults, so the limiter still runs as deployed)
        "JAWQC_RATE_LIMIT_KEY_PER_SECOND": "1000000",
        "JAWQC_RATE_LIMIT_CLIENT_PER_SECOND": "1000000",
    }
    env.pop("JAWQC_DATABASE_URL", None)
    with open(log, "wb") as out:
        return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT)


def _ready(proc: subprocess.Popen[bytes], base: str, log: Path, workers: int) -> None:
    deadline = time.monotonic() + 300  # two workers starting at load 15-20 took > 120 s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise SystemExit(f"server exited: {log.read_text()[-2000:]}")
        try:
            if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                time.sleep(1.0 * workers)  # let every worker finish its start-up
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise SystemExit("server not ready")


def _stop(proc: subprocess.Popen[bytes]) -> None:
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _scan_bytes(tmp: Path, n_points: int) -> bytes:
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.scan.formats import write_scan
    from core.scan.nominal import nominal_from_class
    from core.scan.synth import SampleOptions, sample_scan, synth_jaw

    tc = tolerance_class(parse_design((ROOT / "samples" / "seed" / "design.json").read_text()))
    jaw = synth_jaw(nominal_from_class(tc, "right"), (tc.lambda_max or 0.0) / 2)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=n_points), rng=3)
    path = tmp / "bench.ply"
    write_scan(pts, path)
    return path.read_bytes()


async def _drive(
    make: Any,
    concurrency: int,
    *,
    seconds: float | None = None,
    total: int | None = None,
    keepalive: bool = True,
) -> dict[str, Any]:
    """``concurrency`` clients issuing ``make(client)`` back to back. ``keepalive=False`` opens a
    new connection per request: the kernel spreads *connections* over uvicorn's workers
    (SO_REUSEPORT), so with a few keep-alive connections they may all land on one worker."""
    lat: list[float] = []
    errors = 0
    issued = 0
    stop_at = time.perf_counter() + (seconds or 1e9)
    limits = httpx.Limits(
        max_connections=concurrency, max_keepalive_connections=concurrency if keepalive else 0
    )
    async with httpx.AsyncClient(limits=limits, timeout=300) as client:

        async def one_client() -> None:
            nonlocal errors, issued
            while time.perf_counter() < stop_at and (total is None or issued < total):
                issued += 1
                t0 = time.perf_counter()
                r = await make(client)
                lat.append(time.perf_counter() - t0)
                if r.status_code >= 400:
                    errors += 1

        t_start = time.perf_counter()
        await asyncio.gather(*(one_client() for _ in range(concurrency)))
        wall = time.perf_counter() - t_start
    a = np.array(lat) * 1000
    return {
        "n": len(lat),
        "errors": errors,
        "rps": len(lat) / wall,
        "p50": float(np.percentile(a, 50)),
        "p99": float(np.percentile(a, 99)),
        "wall": wall,
    }


def _ms(v: str) -> float:
    m = re.match(r"([\d.]+)(us|ms|s)", v)
    assert m, v
    return float(m.group(1)) * {"us": 1e-3, "ms": 1.0, "s": 1000.0}[m.group(2)]


def _tree_cpu(pid: int) -> float:
    """CPU seconds (user + system) used so far by process ``pid`` and its living descendants
    (the uvicorn supervisor, its workers and their fit children; Linux /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    total, todo = 0.0, [pid]
    while todo:
        p = todo.pop()
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / tick  # utime, stime
            for task in Path(f"/proc/{p}/task").iterdir():
                todo += [int(c) for c in (task / "children").read_text().split()]
        except (OSError, ValueError):
            continue  # the process ended meanwhile
    return total


def _wrk(
    url: str,
    headers: dict[str, str],
    *,
    connections: int,
    seconds: float,
    lua: Path | None = None,
    server: int | None = None,
) -> dict[str, Any]:
    """Run wrk (1 thread: it shares the 2 cores) and parse req/s and latency percentiles; with
    ``server`` (the pid of ``jawqc serve``) also the CPU the server used meanwhile."""
    cmd = [
        "wrk",
        "-t1",
        f"-c{connections}",
        f"-d{max(1, round(seconds))}s",
        "--latency",
        "--timeout",
        "300s",
    ]
    for k, v in headers.items():
        cmd += ["-H", f"{k}: {v}"]
    if lua is not None:
        cmd += ["-s", str(lua)]
    load = os.getloadavg()[0]
    cpu0 = _tree_cpu(server) if server is not None else 0.0
    t0 = time.perf_counter()
    proc = subprocess.Popen([*cmd, url], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    out = proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    server_cpu = (_tree_cpu(server) - cpu0) if server is not None else float("nan")
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"wrk failed: {out}")
    rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out).group(1))  # type: ignore[union-attr]
    n = int(re.search(r"(\d+) requests in", out).group(1))  # type: ignore[union-attr]
    err = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    pct = dict(re.findall(r"^\s+(50|99)%\s+(\S+)", out, re.M))
    return {
        "n": n,
        "errors": int(err.group(1)) if err else 0,
        "rps": rps,
        "p50": _ms(pct["50"]),
        "p99": _ms(pct["99"]),
        # wrk's own CPU time over the run's wall time: the share of a core the load generator
        # took from the machine (1.0 = one core)
        "gen_cpu": (usage.ru_utime + usage.ru_stime) / wall,
        # the server's CPU over the run: its share of the machine (cores) and per request
        # (ms), which is what the throughput on a machine with free cores is bound by
        "server_cpu": server_cpu / wall,
        "server_ms": server_cpu / max(n, 1) * 1000,
        "load": load,
        "steal": _steal_percent(),
    }


def _steal_percent() -> float:
    """CPU steal of the VM over one second, in % (vmstat's ``st``); NaN without vmstat."""
    try:
        out = subprocess.run(["vmstat", "1", "2"], capture_output=True, text=True, timeout=10)
        return float(out.stdout.strip().splitlines()[-1].split()[-1])
    except (OSError, ValueError, IndexError, subprocess.SubprocessError):
        return float("nan")


def run_one(
    workers: int, scan: bytes, args: argparse.Namespace, tmp: Path
) -> dict[str, dict[str, Any]]:
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    data = tmp / f"var-{workers}"
    log = tmp / f"serve-{workers}.log"
    proc = _start(data, port, workers, log)
    try:
        _ready(proc, base, log, workers)
        m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", log.read_text())
        assert m, log.read_text()
        h = {"X-API-Key": m.group(1)}
        rev = httpx.get(f"{base}/v1/tolerance-classes", headers=h).json()["data"][0]["revision"]
        form = {"class_revision": rev, "side": "right"}
        first = httpx.post(
            f"{base}/v1/inspections",
            files={"scan": ("b.ply", scan)},
            data=form,
            headers=h,
            timeout=300,
        )
        assert first.status_code == 201, first.text
        url = f"{base}/v1/inspections/{first.json()['id']}"

        async def get(c: httpx.AsyncClient) -> httpx.Response:
            return await c.get(url, headers=h)

        async def post(c: httpx.AsyncClient) -> httpx.Response:
            return await c.post(
                f"{base}/v1/inspections", files={"scan": ("b.ply", scan)}, data=form, headers=h
            )

        if args.wrk:
            _wrk(url, h, connections=args.get_concurrency, seconds=1)  # warm-up
            g = _wrk(
                url, h, connections=args.get_concurrency, seconds=args.get_seconds, server=proc.pid
            )
            (tmp / "scan.ply").write_bytes(scan)
            lua = tmp / "upload.lua"
            lua.write_text(
                f'wrk.method = "POST"\nlocal f = io.open("{tmp / "scan.ply"}", "rb")\n'
                'wrk.body = f:read("*a")\nf:close()\n'
                'wrk.headers["Content-Type"] = "application/octet-stream"\n'
            )
            up_url = f"{base}/v1/inspections?class_revision={rev}&side=right&format=ply"
            u = _wrk(
                up_url,
                h,
                connections=args.upload_concurrency,
                seconds=args.upload_seconds,
                lua=lua,
                server=proc.pid,
            )
        else:
            asyncio.run(_drive(get, args.get_concurrency, seconds=1.0))  # warm-up
            g = asyncio.run(_drive(get, args.get_concurrency, seconds=args.get_seconds))
            u = asyncio.run(
                _drive(post, args.upload_concurrency, seconds=args.upload_seconds, keepalive=False)
            )
        u["verdict"] = first.json()["verdict"]
        u["fit_s"] = first.json()["fit_seconds"]
        return {"get": g, "upload": u}
    finally:
        _stop(proc)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--points", type=int, default=200_000)
    ap.add_argument("--get-concurrency", type=int, default=16)
    ap.add_argument("--get-seconds", type=float, default=10.0)
    ap.add_argument("--upload-concurrency", type=int, default=2)
    ap.add_argument("--upload-seconds", type=float, default=20.0)
    ap.add_argument(
        "--httpx",
        dest="wrk",
        action="store_false",
        help="use the httpx generator even if wrk exists",
    )
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    args.wrk = args.wrk and shutil.which("wrk") is not None
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        scan = _scan_bytes(tmp, args.points)
        results = {w: run_one(w, scan, args, tmp) for w in args.workers}
    load1 = os.getloadavg()[0]
    now = utc_now()
    lines = [
        SECTION,
        "",
        f"Measured {now} on {host()}. `jawqc serve --workers N`, embedded SQLite (WAL) in a fresh data "
        f"directory, job executor default; load generator: {'wrk 4.1 (1 thread)' if args.wrk else 'asyncio + httpx'} "
        "on the same machine over loopback (it competes with the server for the 2 cores, so these are lower bounds). "
        f"1-minute load average {load0:.1f} before and {load1:.1f} after the run (other work shared the "
        "machine; a quiet machine gives higher figures).",
        "",
        f"* GET: `GET /v1/inspections/{{id}}` of one stored inspection, {args.get_concurrency} concurrent "
        f"keep-alive connections for {args.get_seconds:g} s after a 1 s warm-up.",
        f"* Upload: synchronous `POST /v1/inspections` ({'raw body' if args.wrk else 'multipart'}) of a "
        f"{len(scan) / 1e6:.1f} MB binary PLY with {args.points:,} points of the seed jaw (201 with the "
        f"verdict), {args.upload_concurrency} concurrent clients for {args.upload_seconds:g} s, a new "
        "connection per upload; each request stores the scan and runs the full core.scan.pipeline fit. "
        "(The kernel spreads connections, not requests, over uvicorn's workers: with 2 keep-alive "
        "connections both land on one of 2 workers half the time, which made the 2-worker upload "
        "rate a coin flip between ~2.2 and ~4.8 req/s in earlier runs of this script.)",
        "",
        "| workers | request | requests | errors | req/s | p50 ms | p99 ms | generator CPU (cores) "
        "| server CPU (cores) | server CPU ms/request | load before | steal % after |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for w, r in results.items():
        for name, label in (
            ("get", "GET inspection"),
            ("upload", f"upload {args.points // 1000}k points"),
        ):
            x = r[name]
            lines.append(
                f"| {w} | {label} | {x['n']} | {x['errors']} | {x['rps']:.1f} | {x['p50']:.1f} | "
                f"{x['p99']:.1f} | {x.get('gen_cpu', float('nan')):.2f} | "
                f"{x.get('server_cpu', float('nan')):.2f} | {x.get('server_ms', float('nan')):.2f} | "
                f"{x.get('load', float('nan')):.1f} | {x.get('steal', float('nan')):.0f} |"
            )
    first = next(iter(results.values()))["upload"]
    lines += [
        "",
        f"Single-upload fit time (core.scan.pipeline, in the request): {first['fit_s']:.2f} s; verdict "
        f"`{first['verdict']}`. The upload rate is bound by the fit (CPU); a second worker helps only "
        "as far as the 2 cores are free of the load generator.",
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
