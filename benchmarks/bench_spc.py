"""SPC over 100,000 characteristic rows (issue 13: answer in <= 1 s on SQLite).

A fresh SQLite database (WAL, migrated like ``jawqc serve``) gets one tolerance class and
14,286 completed inspections of the seed jaws (half right, half left, 7 characteristics each:
3 lambda, 1 vertex position, 2 profiles, admissibility = 100,002 characteristic rows) spread
over 30 days, 4 stations and 10 lots, written through the same repository functions a finished
job uses (``repo.add_inspection`` + ``repo.add_characteristics``). Then
``GET /v1/tolerance-classes/{revision}/spc.json|csv|pdf`` is timed through the app in process
(TestClient: routing, auth, the two queries, core.spc, rendering), after one warm-up call; and
the same with ``station=`` and ``created_after=`` filters, and ``points=true``. With
``--postgres`` the same on the PostgreSQL at 127.0.0.1:5432 (own schema, dropped afterwards).

    .venv/bin/python benchmarks/bench_spc.py [--repeat N] [--postgres] [--no-write]
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import sys
import tempfile
import time
import uuid
from pathlib import Path
from typing import Any

from _common import machine, publish, time_calls, timing_row, utc_now

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SECTION = "## SPC over 100,000 characteristic rows (bench_spc.py)"
N_INSPECTIONS = 14_286
PG_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/test"


def _chars(side: str, rng: Any) -> list[dict[str, Any]]:
    s = "R" if side == "right" else "L"
    out = []
    for name in (f"{s}1.p", f"{s}1.q", f"{s}2.p"):
        out.append(
            {
                "name": f"lambda:{name}",
                "kind": "lambda",
                "feature": name,
                "value": float(rng.normal(14.66, 0.05)),
                "lower": 0.0,
                "upper": 29.318,
                "U": 0.012,
                "decision": "conform",
                "reason": "",
            }
        )
    out.append(
        {
            "name": f"vertex:{s}2.q",
            "kind": "vertex_position",
            "feature": f"{s}2.q",
            "value": float(abs(rng.normal(0.01, 0.005))),
            "lower": None,
            "upper": 0.1,
            "U": 0.01,
            "decision": "conform",
            "reason": "",
        }
    )
    for face in (f"{s}1", f"{s}2"):
        v = float(abs(rng.normal(0.012, 0.006)))
        out.append(
            {
                "name": f"profile:{face}",
                "kind": "profile",
                "feature": face,
                "value": v,
                "lower": None,
                "upper": 0.05,
                "U": 0.006,
                "decision": "conform" if v < 0.044 else "inconclusive",
                "reason": "",
            }
        )
    out.append(
        {
            "name": "admissibility",
            "kind": "admissibility",
            "feature": "jaw",
            "value": 1.0,
            "lower": 1.0,
            "upper": None,
            "U": 0.0,
            "decision": "conform",
            "reason": "",
        }
    )
    return out


def _populate(rt: Any) -> tuple[str, int]:
    import numpy as np

    from service.reports.context import characteristic_records
    from service.storage import repo

    rng = np.random.default_rng(2026)
    with rt.db.transaction() as s:
        part = repo.create_part(session=s, name="bench")
        design = repo.create_design(
            session=s,
            part_id=part.id,
            name="seed",
            digest="d" * 64,
            document={},
            admissible=True,
            failures=[],
        )
        rev = "e" * 64
        repo.store_class(
            session=s,
            design_id=design.id,
            revision=rev,
            t_vertex=0.1,
            t_profile=0.1,
            scanner_sigma=0.02,
            lambda_max=29.318,
            binding=None,
            document={},
        )
        repo.add_scan(session=s, sha256="0" * 64, size=1, fmt="ply", n_points=200_000)
    t0 = dt.datetime(2026, 11, 1, tzinfo=dt.UTC)
    rows = 0
    for start in range(0, N_INSPECTIONS, 1000):
        with rt.db.transaction() as s:
            for i in range(start, min(start + 1000, N_INSPECTIONS)):
                side = "right" if i % 2 == 0 else "left"
                chars = _chars(side, rng)
                ident = str(uuid.UUID(int=i + 1))
                row = repo.add_inspection(
                    session=s,
                    inspection_id=ident,
                    class_revision=rev,
                    side=side,
                    serial=f"SN-{i // 2:05d}",
                    station=f"QC-{i % 4 + 1}",
                    operator="bench",
                    lot=f"L-{i % 10}",
                    scan_sha256="0" * 64,
                    filename=None,
                    state="completed",
                    idempotency_key=None,
                    fingerprint="b",
                    synchronous=False,
                    api_key_id=None,
                )
                row.created_at = t0 + dt.timedelta(seconds=i * 30 * 86400 / N_INSPECTIONS)
                row.verdict = (
                    "pass" if all(c["decision"] == "conform" for c in chars) else "inconclusive"
                )
                row.result = {"characteristics": chars}
                rows += repo.add_characteristics(
                    session=s,
                    inspection_id=ident,
                    rows=characteristic_records({"characteristics": chars}),
                )
    return rev, rows


def _run(settings: Any, repeat: int, label: str) -> tuple[list[str], str]:
    from fastapi.testclient import TestClient

    from service.main import create_app
    from service.storage import repo

    app = create_app(settings)
    with TestClient(app) as client:
        rt = app.state.runtime
        t = time.perf_counter()
        rev, n_rows = _populate(rt)
        fill = time.perf_counter() - t
        with rt.db.transaction() as s:
            _, key = repo.create_api_key(session=s, name="bench", role="operator")
        h = {"X-API-Key": key}
        base = f"/v1/tolerance-classes/{rev}"
        cases = [
            ("spc.json (target <= 1000 ms)", f"{base}/spc.json", {}),
            ("spc.csv", f"{base}/spc.csv", {}),
            ("spc.json?station=QC-2 (25,000 rows)", f"{base}/spc.json", {"station": "QC-2"}),
            (
                "spc.json?created_after=2026-11-24 (~23,000 rows)",
                f"{base}/spc.json",
                {"created_after": "2026-11-24T00:00:00Z"},
            ),
            ("spc.json?points=true (every value, ~7 MB)", f"{base}/spc.json", {"points": "true"}),
            ("spc.pdf (charts of 100,000 values, thinned for drawing)", f"{base}/spc.pdf", {}),
        ]
        rows, sizes = [], []
        for name, url, params in cases:

            def call(u: str = url, p: dict[str, str] = params) -> None:
                r = client.get(u, params=p, headers=h)
                assert r.status_code == 200, r.text[:300]

            n = max(3, repeat // 3) if "pdf" in url or "points" in params else repeat
            cpu0 = time.process_time()
            wall = time_calls(call, n)
            cpu = (time.process_time() - cpu0) * 1e3 / (n + 1)  # (+ the warm-up call)
            rows.append(timing_row(f"{label}: {name}", wall, 0) + f" {cpu:.0f} |")
            sizes.append(
                f"{name.split(' ')[0]} {len(client.get(url, params=params, headers=h).content) / 1024:.0f} KiB"
            )
        doc = client.get(f"{base}/spc.json", headers=h).json()
        lam = next(s for s in doc["series"] if s["name"] == "lambda:R1.p")
        note = (
            f"{label}: {n_rows} characteristic rows in {N_INSPECTIONS} inspections written in "
            f"{fill:.0f} s; {len(doc['series'])} series, e.g. lambda:R1.p n = "
            f"{lam['stats']['n']}, Cpk = {lam['stats']['cpk']['value']:.2f}. Sizes: "
            + ", ".join(sizes)
            + "."
        )
    return rows, note


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--postgres", action="store_true")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    from service.settings import Settings

    load = os.getloadavg()[0]
    rows, notes = [], []
    with tempfile.TemporaryDirectory() as tmp:
        st = Settings(data_dir=Path(tmp), seed=False, job_workers=0, log_level="WARNING")
        r, n = _run(st, args.repeat, "SQLite")
        rows += r
        notes.append(n)
    if args.postgres:
        from sqlalchemy import create_engine, text

        schema = f"bench_spc_{uuid.uuid4().hex[:8]}"
        with tempfile.TemporaryDirectory() as tmp:
            st = Settings(
                data_dir=Path(tmp),
                seed=False,
                job_workers=0,
                log_level="WARNING",
                database_url=PG_URL,
                database_schema=schema,
            )
            try:
                r, n = _run(st, args.repeat, "PostgreSQL")
                rows += r
                notes.append(n)
            finally:
                eng = create_engine(PG_URL)
                with eng.begin() as c:
                    c.execute(text(f'DROP SCHEMA IF EXISTS "{schema}" CASCADE'))
                eng.dispose()
    lines = [
        SECTION,
        "",
        f"Measured {utc_now()} on {machine()}. 1-minute load average {load:.1f} at the start. "
        "Through the app in process (FastAPI TestClient: auth, the two queries — values joined "
        "with their inspections by the (class_revision, created_at) index, and the finished "
        "inspections for the yields —, core.spc, rendering), after a warm-up call; wall time in "
        "ms, and the process's CPU time per request (all threads; it does not grow with the "
        "machine's load as the wall time does).",
        "",
        "| request | median | p90 | min | n | CPU ms per request |",
        "|---|---|---|---|---|---|",
        *rows,
        "",
        *notes,
        "",
    ]
    return publish(SECTION, lines, not args.no_write)


if __name__ == "__main__":
    raise SystemExit(main())
