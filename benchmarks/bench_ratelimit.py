"""Cost of the rate limiter (service/ratelimit.py) on ``GET /v1/inspections/{id}``.

Two measurements, written as one section of docs/benchmarks.md:

1. **In process** (no network, no load generator): one client sends sequential GETs of one
   stored inspection straight into the ASGI app (httpx.ASGITransport) and the mean time per
   request is compared between apps on the same database that differ only in the limiter:
   off, on with leased tokens (the service), and on with one store call per request
   (``RateLimiter.max_lease = 1``: the "one UPSERT per request" design). SQLite and, when they
   answer, PostgreSQL (127.0.0.1:5432/test) and Redis (127.0.0.1:6379). The store call itself
   and the in-process fast path are timed alone as well. Wall and CPU time per request are
   both reported: on a shared machine only the CPU time is stable.
2. With ``--http``: ``jawqc serve --workers 2`` (SQLite) under ``wrk`` (when installed),
   limiter off vs on (default bursts and leases, rates raised so nothing is refused).

    .venv/bin/python benchmarks/bench_ratelimit.py [--no-write] [--http] [--rounds 15]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import timeit
import uuid
from pathlib import Path
from typing import Any

import httpx
from _common import host, publish, utc_now
from sqlalchemy import create_engine, select, text

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Rate limiter overhead (bench_ratelimit.py)"
PG_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/test"
REDIS_URL = "redis://127.0.0.1:6379/9"
OFF = {"rate_limit_key_per_second": 0, "rate_limit_client_per_second": 0,
       "rate_limit_auth_failures_per_second": 0}  # fmt: skip
NEVER_REFUSE = {"rate_limit_key_per_second": 1e6, "rate_limit_client_per_second": 1e6}


def _pg_up() -> bool:
    try:
        eng = create_engine(PG_URL, connect_args={"connect_timeout": 2})
        with eng.connect() as c:
            c.execute(text("SELECT 1"))
        eng.dispose()
        return True
    except Exception:
        return False


def _redis_up() -> bool:
    try:
        import redis

        return bool(redis.Redis.from_url(REDIS_URL, socket_connect_timeout=1).ping())
    except Exception:
        return False


def _app(base: dict[str, Any], **kw: Any) -> Any:
    from service.main import create_app
    from service.settings import Settings

    app = create_app(Settings(**(base | kw)))
    app.state.runtime.start()
    return app


async def _per_request_us(
    app: Any, url: str, headers: dict[str, str], n: int
) -> tuple[float, float]:
    """(wall, CPU of this process) µs per sequential GET; CPU time excludes the time the
    process waits for a core, so it stays meaningful on a shared machine."""
    transport = httpx.ASGITransport(app=app)
    async with httpx.AsyncClient(transport=transport, base_url="http://bench") as c:
        for _ in range(20):  # warm-up: first leases, caches
            (await c.get(url, headers=headers)).raise_for_status()
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(n):
            r = await c.get(url, headers=headers)
            if r.status_code != 200:
                raise SystemExit(f"{r.status_code}: {r.text}")
        return (time.perf_counter() - t0) / n * 1e6, (time.process_time() - c0) / n * 1e6


def _store_us(app: Any, n: int = 300) -> float:
    from service.ratelimit import Policy

    store = app.state.runtime.limiter.store
    policy = Policy("bench", rate=1e6, burst=10**9)
    store.take("bench:x", 1, policy, time.time())
    t0 = time.perf_counter()
    for _ in range(n):
        store.take("bench:x", 1, policy, time.time())
    return (time.perf_counter() - t0) / n * 1e6


def _fast_path() -> tuple[float, float]:
    """ns of ``RateLimiter.local`` (a leased token spent) and of a whole ``await hit()`` on
    the fast path, the call each request makes twice (client and key bucket)."""
    from service.ratelimit import MemoryBucketStore, Policy, RateLimiter

    limiter = RateLimiter(MemoryBucketStore())
    policy = Policy("key", rate=1e6, burst=10**9, lease=10**8)
    limiter.take(policy, "k")
    n = 100_000
    local = min(timeit.repeat(lambda: limiter.local(policy, "k"), number=n, repeat=5)) / n * 1e9

    async def hits() -> float:
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                await limiter.hit(policy, "k")
            best = min(best, time.perf_counter() - t0)
        return best / n * 1e9

    return local, asyncio.run(hits())


def in_process(args: argparse.Namespace, tmp: Path) -> list[dict[str, Any]]:
    from bench_service import _scan_bytes

    from service.storage.models import ToleranceClassRow

    scan = _scan_bytes(tmp, args.points)
    databases: list[tuple[str, dict[str, Any], str | None]] = [
        ("SQLite", {"data_dir": tmp / "var-sqlite"}, None)
    ]
    if _pg_up():
        schema = f"jawqc_bench_{uuid.uuid4().hex[:8]}"
        databases.append(
            ("PostgreSQL", {"data_dir": tmp / "var-pg", "database_url": PG_URL,
                            "database_schema": schema}, schema)
        )  # fmt: skip
    redis = _redis_up()
    rows: list[dict[str, Any]] = []
    for db_name, db_kw, schema in databases:
        base = {"seed": True, "job_workers": 0, "log_level": "WARNING"} | db_kw
        apps: dict[str, Any] = {"off": _app(base, **OFF)}
        rt = apps["off"].state.runtime
        key = rt.bootstrap_key
        h = {"X-API-Key": key}
        with rt.db.session() as s:
            rev = s.scalars(select(ToleranceClassRow.revision)).first()  # the seed class
        assert rev is not None
        created = asyncio.run(_upload(apps["off"], rev, scan, h))
        url = f"/v1/inspections/{created}"
        apps["leased, database"] = _app(base, **NEVER_REFUSE)
        apps["per request, database"] = _app(base, **NEVER_REFUSE)
        apps["per request, database"].state.runtime.limiter.max_lease = 1
        if redis:
            apps["leased, Redis"] = _app(base, redis_url=REDIS_URL, **NEVER_REFUSE)
            apps["per request, Redis"] = _app(base, redis_url=REDIS_URL, **NEVER_REFUSE)
            apps["per request, Redis"].state.runtime.limiter.max_lease = 1
        wall: dict[str, list[float]] = {name: [] for name in apps}
        cpu: dict[str, list[float]] = {name: [] for name in apps}
        for _ in range(args.rounds):  # interleaved, so drift in machine load hits all alike
            for name, app in apps.items():
                w, c = asyncio.run(_per_request_us(app, url, h, args.requests))
                wall[name].append(w)
                cpu[name].append(c)
        for name in apps:
            store = _store_us(apps[name]) if name.startswith("leased") else None
            rows.append({"db": db_name, "limiter": name, "wall": statistics.median(wall[name]),
                         "wall_min": min(wall[name]), "cpu": statistics.median(cpu[name]),
                         "cpu_min": min(cpu[name]), "store_us": store})  # fmt: skip
        for app in apps.values():
            app.state.runtime.stop()
        if schema:
            eng = create_engine(PG_URL)
            with eng.begin() as c:
                c.execute(text(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE'))
            eng.dispose()
    return rows


async def _upload(app: Any, rev: str, scan: bytes, h: dict[str, str]) -> str:
    transport = httpx.ASGITransport(app=app)
    async with httpx.AsyncClient(transport=transport, base_url="http://bench", timeout=300) as c:
        r = await c.post("/v1/inspections", files={"scan": ("b.ply", scan)},
                         data={"class_revision": rev, "side": "right"}, headers=h)  # fmt: skip
        if r.status_code != 201:
            raise SystemExit(r.text)
        return str(r.json()["id"])


def over_http(args: argparse.Namespace, tmp: Path) -> list[dict[str, Any]]:
    from bench_service import _free_port, _ready, _scan_bytes, _stop, _wrk

    scan = _scan_bytes(tmp, args.points)
    exe = Path(sys.executable).with_name("jawqc")
    out: list[dict[str, Any]] = []
    variants = {"off": OFF, "on (default bursts, rates raised)": NEVER_REFUSE}
    for name, kw in variants.items():
        port = _free_port()
        base = f"http://127.0.0.1:{port}"
        log = tmp / f"serve-{port}.log"
        env = {k: v for k, v in os.environ.items() if not k.startswith("JAWQC_")} | {
            "JAWQC_DATA_DIR": str(tmp / f"var-http-{port}"),
            "JAWQC_PORT": str(port),
            "JAWQC_WORKERS": "2",
            "JAWQC_LOG_LEVEL": "WARNING",
        } | {f"JAWQC_{k.upper()}": str(v) for k, v in kw.items()}  # fmt: skip
        with open(log, "wb") as fh:
            proc = subprocess.Popen([str(exe), "serve"], cwd=ROOT, env=env, stdout=fh,
                                    stderr=subprocess.STDOUT)  # fmt: skip
        try:
            _ready(proc, base, log, 2)
            m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", log.read_text())
            assert m, log.read_text()
            h = {"X-API-Key": m.group(1)}
            rev = httpx.get(f"{base}/v1/tolerance-classes", headers=h).json()["data"][0]["revision"]
            r = httpx.post(f"{base}/v1/inspections", files={"scan": ("b.ply", scan)},
                           data={"class_revision": rev, "side": "right"}, headers=h, timeout=300)  # fmt: skip
            url = f"{base}/v1/inspections/{r.json()['id']}"
            _wrk(url, h, connections=16, seconds=1)  # warm-up
            res = [_wrk(url, h, connections=16, seconds=args.http_seconds) for _ in range(2)]
            best = max(res, key=lambda x: x["rps"])
            out.append({"limiter": name, **best})
        finally:
            _stop(proc)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--requests", type=int, default=200, help="sequential GETs per round")
    ap.add_argument("--points", type=int, default=20_000, help="points of the stored scan")
    ap.add_argument("--http", action="store_true", help="also jawqc serve --workers 2 + wrk")
    ap.add_argument("--http-seconds", type=float, default=8.0)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as t:
        tmp = Path(t)
        local_ns, hit_ns = _fast_path()
        rows = in_process(args, tmp)
        http = over_http(args, tmp) if args.http and shutil.which("wrk") else []
    load1 = os.getloadavg()[0]
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {host()}; 1-minute load average {load0:.1f} before and "
        f"{load1:.1f} after (other work shared the 2 cores, so wall times are inflated and "
        "noisy; the CPU times and the component costs below are the reliable figures).",
        "",
        "**Components** (in process, best of 5): spending a leased token "
        f"(`RateLimiter.local`) {local_ns:.0f} ns; a whole `await RateLimiter.hit()` on that "
        f"path {hit_ns:.0f} ns. A request makes two such calls (client, key). The store call "
        "behind a lease is in the table (*store call*); with the default leases it is paid "
        "once per 100 requests of a client and once per 50 of a key.",
        "",
        f"**GET /v1/inspections/{{id}}** in process: one client, {args.requests} sequential GETs "
        f"per round straight into the ASGI app (httpx.ASGITransport, no sockets), {args.rounds} "
        "rounds interleaved over apps on the same database that differ only in the limiter; µs "
        "per request, median and min over the rounds, as wall time and as CPU time of the "
        "process (which leaves out waiting for a core, and also the work of a PostgreSQL or "
        "Redis server). Every request passes the client and the key bucket (rates raised so "
        "nothing is refused; bursts and leases as by default). *per request* caps the lease at "
        '1 token: two store round trips per request, the "one UPSERT per request" design.',
        "",
        "| database | limiter | wall median µs | wall min µs | CPU median µs | CPU min µs | store call µs |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        store = "" if r["store_us"] is None else f"{r['store_us']:.0f}"
        lines.append(f"| {r['db']} | {r['limiter']} | {r['wall']:.0f} | {r['wall_min']:.0f} | "
                     f"{r['cpu']:.0f} | {r['cpu_min']:.0f} | {store} |")  # fmt: skip
    if http:
        lines += [
            "",
            "**Over HTTP**: `jawqc serve --workers 2` (SQLite), wrk 4.1 (1 thread, 16 keep-alive "
            f"connections, best of 2 runs of {args.http_seconds:g} s after a 1 s warm-up) on the "
            "same 2 cores, one key and one client address.",
            "",
            "| limiter | requests | non-2xx | req/s | p50 ms | p99 ms |",
            "|---|---|---|---|---|---|",
        ]
        for x in http:
            lines.append(f"| {x['limiter']} | {x['n']} | {x['errors']} | {x['rps']:.0f} | "
                         f"{x['p50']:.1f} | {x['p99']:.1f} |")  # fmt: skip
    lines.append("")
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    sys.exit(main())
