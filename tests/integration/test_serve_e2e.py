"""End to end: ``jawqc serve`` as a subprocess on a free port, a scan uploaded over HTTP."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import httpx
import pytest

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

ROOT = Path(__file__).resolve().parents[2]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(data_dir: Path, port: int, log: Path, db_env: dict[str, str]) -> subprocess.Popen[bytes]:
    exe = Path(sys.executable).with_name("jawqc")
    cmd = [str(exe), "serve"] if exe.exists() else [sys.executable, "-m", "service.cli", "serve"]
    env = os.environ | {
        "JAWQC_DATA_DIR": str(data_dir),
        "JAWQC_PORT": str(port),
        "JAWQC_LOG_LEVEL": "WARNING",
    }
    env.pop("JAWQC_DATABASE_URL", None)
    env |= db_env
    with open(log, "wb") as out:
        return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT)


def _wait_ready(
    proc: subprocess.Popen[bytes], base: str, log: Path, timeout: float = 90
) -> list[str]:
    """Wait until /readyz answers 200; returns the output lines so far."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"jawqc serve exited {proc.returncode}: {log.read_text()[-3000:]}")
        try:
            if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                return log.read_text().splitlines()
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    pytest.fail(f"jawqc serve not ready: {log.read_text()[-3000:]}")


def _stop(proc: subprocess.Popen[bytes]) -> None:
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


@pytest.fixture(params=["sqlite", pytest.param("postgres", marks=pytest.mark.postgres)])
def db_env(request: pytest.FixtureRequest) -> Iterator[dict[str, str]]:
    from tests.service.conftest import PG_UP, PG_URL, drop_schema

    if request.param == "sqlite":
        yield {}
        return
    if not PG_UP:
        pytest.skip("PostgreSQL at 127.0.0.1:5432 is not answering")
    schema = f"jawqc_e2e_{uuid.uuid4().hex[:12]}"
    yield {"JAWQC_DATABASE_URL": PG_URL, "JAWQC_DATABASE_SCHEMA": schema}
    drop_schema(schema)


def test_jawqc_serve_inspects_an_uploaded_scan(
    tmp_path: Path, seed_tclass: ToleranceClass, db_env: dict[str, str]
) -> None:
    from tests.service.conftest import synth_scan_bytes

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    proc = _serve(tmp_path / "var", port, tmp_path / "serve1.log", db_env)
    try:
        lines = _wait_ready(proc, base, tmp_path / "serve1.log")
        text = "\n".join(lines)
        m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", text)
        assert m, text
        key = m.group(1)
        assert f"http://127.0.0.1:{port}/" in text
        h = {"X-API-Key": key}
        assert "jawqc" in httpx.get(f"{base}/", timeout=5).text
        classes = httpx.get(f"{base}/v1/tolerance-classes", headers=h, timeout=5).json()
        assert classes["count"] == 1  # the seed class, preloaded
        revision = classes["data"][0]["revision"]
        assert revision == seed_tclass.revision
        scan = synth_scan_bytes(seed_tclass, tmp=tmp_path)
        r = httpx.post(
            f"{base}/v1/inspections",
            files={"scan": ("SN-e2e.ply", scan)},
            data={"class_revision": revision, "side": "right", "serial": "SN-e2e"},
            headers=h | {"Idempotency-Key": "e2e-1"},
            timeout=120,
        )
        assert r.status_code == 201, r.text
        verdict = r.json()["verdict"]
        assert verdict in ("pass", "fail", "inconclusive")
        got = httpx.get(f"{base}{r.headers['Location']}", headers=h, timeout=5).json()
        assert got["verdict"] == verdict and got["serial"] == "SN-e2e"
        assert (
            f'jawqc_inspections_total{{verdict="{verdict}"}} 1.0'
            in httpx.get(f"{base}/metrics").text
        )

        # an MES retrying one upload from 4 connections at once gets one inspection
        def retry() -> tuple[int, str]:
            r = httpx.post(
                f"{base}/v1/inspections",
                files={"scan": ("SN-dup.ply", scan)},
                data={"class_revision": revision, "side": "right", "serial": "SN-dup"},
                headers=h | {"Idempotency-Key": "e2e-dup"},
                timeout=120,
            )
            return r.status_code, r.json()["id"]

        with ThreadPoolExecutor(4) as pool:
            answers = list(pool.map(lambda _: retry(), range(4)))
        assert {code for code, _ in answers} <= {201, 202} and len({i for _, i in answers}) == 1

        # the same bytes from 3 stations at once (distinct keys): 3 inspections sharing one scan
        def station(k: int) -> tuple[int, str, str]:
            r = httpx.post(
                f"{base}/v1/inspections",
                files={"scan": ("same.ply", scan)},
                data={"class_revision": revision, "side": "right", "station": f"QC-{k}"},
                headers=h | {"Idempotency-Key": f"e2e-station-{k}"},
                timeout=120,
            )
            return r.status_code, r.json()["id"], r.json()["scan"]["sha256"]

        with ThreadPoolExecutor(3) as pool:
            many = list(pool.map(station, range(3)))
        assert [c for c, _, _ in many] == [201, 201, 201]
        assert len({i for _, i, _ in many}) == 3 and len({sha for _, _, sha in many}) == 1
    finally:
        _stop(proc)
    # a restart keeps everything and prints no new key
    proc = _serve(tmp_path / "var", port, tmp_path / "serve2.log", db_env)
    try:
        lines = _wait_ready(proc, base, tmp_path / "serve2.log")
        assert not any("bootstrap admin API key" in ln for ln in lines)
        listed = httpx.get(f"{base}/v1/inspections", headers=h, timeout=5).json()
        assert listed["count"] == 5
        assert httpx.get(f"{base}/v1/tolerance-classes", headers=h, timeout=5).json()["count"] == 1
    finally:
        _stop(proc)


def test_two_workers_share_the_job_table(tmp_path: Path, seed_tclass: ToleranceClass) -> None:
    """`--workers 2`: both processes migrate/seed safely and each queued job runs exactly once."""
    from tests.service.conftest import synth_scan_bytes

    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    log = tmp_path / "serve.log"
    exe = Path(sys.executable).with_name("jawqc")
    cmd = [str(exe), "serve"] if exe.exists() else [sys.executable, "-m", "service.cli", "serve"]
    env = os.environ | {
        "JAWQC_DATA_DIR": str(tmp_path / "var"),
        "JAWQC_PORT": str(port),
        "JAWQC_WORKERS": "2",
        "JAWQC_SYNC_MAX_POINTS": "1000",
        "JAWQC_JOB_EXECUTOR": "thread",
        "JAWQC_JOB_POLL_SECONDS": "0.2",
        "JAWQC_LOG_LEVEL": "WARNING",
    }
    env.pop("JAWQC_DATABASE_URL", None)
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT)
    try:
        lines = _wait_ready(proc, base, log)
        key = next(ln.rsplit(" ", 1)[1] for ln in lines if "bootstrap admin API key" in ln)
        h = {"X-API-Key": key}
        time.sleep(1)  # both workers up
        assert httpx.get(f"{base}/v1/tolerance-classes", headers=h).json()["count"] == 1
        scan = synth_scan_bytes(seed_tclass, tmp=tmp_path, n_points=8000)
        jobs = []
        for i in range(3):
            r = httpx.post(
                f"{base}/v1/inspections",
                files={"scan": (f"{i}.ply", scan)},
                data={"class_revision": seed_tclass.revision, "side": "right", "serial": f"SN-{i}"},
                headers=h,
                timeout=60,
            )
            assert r.status_code == 202, r.text
            jobs.append(r.headers["Location"])
        deadline = time.monotonic() + 90
        done: list[dict[str, Any]] = []
        while time.monotonic() < deadline:
            done = [httpx.get(f"{base}{j}", headers=h).json() for j in jobs]
            if all(j["state"] in ("succeeded", "failed") for j in done):
                break
            time.sleep(0.3)
        assert [j["state"] for j in done] == ["succeeded"] * 3
        assert [j["attempts"] for j in done] == [1, 1, 1]  # never claimed twice
        assert sum("bootstrap admin API key" in ln for ln in log.read_text().splitlines()) == 1
    finally:
        _stop(proc)


def test_serve_refuses_bad_settings_and_unreachable_database(tmp_path: Path) -> None:
    exe = Path(sys.executable).with_name("jawqc")
    cmd = [str(exe), "serve"] if exe.exists() else [sys.executable, "-m", "service.cli", "serve"]
    env = os.environ | {"JAWQC_DATA_DIR": str(tmp_path / "var")}
    bad = subprocess.run(
        cmd, env=env | {"JAWQC_PORT": "99999"}, capture_output=True, text=True, timeout=60
    )
    assert bad.returncode == 2 and bad.stderr.startswith("jawqc: error: setting port")
    down = subprocess.run(
        cmd,
        env=env | {"JAWQC_DATABASE_URL": "postgresql+psycopg://nobody@127.0.0.1:1/x"},
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert down.returncode == 1 and "cannot prepare the service" in down.stderr
    assert len(down.stderr.strip().splitlines()) == 1
