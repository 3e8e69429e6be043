"""``jawqc serve`` killed with SIGKILL: its fit processes die with it, and the temp file of an
upload it was receiving is removed at the next start — but never an upload still in flight.
Also: an unwritable SQLite ``-shm`` stops ``jawqc serve`` at start with one line (exit 1)."""

from __future__ import annotations

import os
import re
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.support.faults import read_only

ROOT = Path(__file__).resolve().parents[2]


def _cmd() -> list[str]:
    exe = Path(sys.executable).with_name("jawqc")
    return [str(exe), "serve"] if exe.exists() else [sys.executable, "-m", "service.cli", "serve"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    def __init__(self, tmp: Path, name: str, **env: str) -> None:
        self.port = _free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        self.log = tmp / f"{name}.log"
        self.data = tmp / "var"
        full = os.environ | {
            "JAWQC_DATA_DIR": str(self.data),
            "JAWQC_PORT": str(self.port),
            "JAWQC_LOG_LEVEL": "WARNING",
        }
        full.pop("JAWQC_DATABASE_URL", None)
        with open(self.log, "wb") as out:
            self.proc = subprocess.Popen(
                _cmd(), cwd=ROOT, env=full | env, stdout=out, stderr=subprocess.STDOUT
            )
        deadline = time.monotonic() + 180  # two uvicorn workers on a loaded 2-core machine
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(f"jawqc serve exited {self.proc.returncode}: {self.log.read_text()}")
            try:
                if httpx.get(f"{self.base}/readyz", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        else:
            pytest.fail(f"jawqc serve not ready: {self.log.read_text()[-3000:]}")

    def key(self) -> str:
        m = re.search(r"bootstrap admin API key .*: (jawqc_\S+)", self.log.read_text())
        assert m, self.log.read_text()
        return m.group(1)

    def kill9(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def servers() -> Iterator[list[Server]]:
    started: list[Server] = []
    yield started
    for s in started:
        s.stop()


def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            children.setdefault(ppid, []).append(int(entry.name))
    out: set[int] = set()
    todo = [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.add(c)
            todo.append(c)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("workers", ["1", "2"])
def test_fault_server_killed_its_fit_processes_die(
    tmp_path: Path, seed_tclass: Any, seed_scan: bytes, servers: list[Server], workers: str
) -> None:
    """With ``--workers 2`` the uvicorn workers die with their supervisor too (else they
    would go on serving, unmanaged, and their fits with them)."""
    srv = Server(
        tmp_path, "serve", JAWQC_JOB_EXECUTOR="process", JAWQC_SYNC_MAX_POINTS="1000",
        JAWQC_JOB_POLL_SECONDS="0.1", JAWQC_WORKERS=workers,
    )  # fmt: skip
    servers.append(srv)
    h = {"X-API-Key": srv.key()}
    r = httpx.post(
        f"{srv.base}/v1/inspections", files={"scan": ("a.ply", seed_scan)},
        data={"class_revision": seed_tclass.revision, "side": "right"}, headers=h, timeout=30,
    )  # fmt: skip
    assert r.status_code == 202, r.text
    deadline = time.monotonic() + 60
    uvicorn_workers = int(workers) if int(workers) > 1 else 0  # spawned too
    spawned: set[int] = set()
    while time.monotonic() < deadline and len(spawned) <= uvicorn_workers:
        spawned = {p for p in _descendants(srv.proc.pid) if b"spawn_main" in _cmdline(p)}
        time.sleep(0.05)
    assert len(spawned) > uvicorn_workers, "no fit process was started"
    db = sqlite3.connect(srv.data / "jawqc.sqlite3", timeout=10)
    try:  # until the fit reports progress from inside the pipeline
        while time.monotonic() < deadline:
            stages = {row[0] for row in db.execute("SELECT stage FROM jobs")}
            if stages - {"queued", "running"}:
                break
            time.sleep(0.01)
    finally:
        db.close()
    # a slow job: with the database's write lock held here, the fit cannot write its progress
    # or its outcome, so it is still busy when the server dies
    # (held until the end: an orphaned fit would wait for it, alive, for the busy timeout)
    lock = sqlite3.connect(srv.data / "jawqc.sqlite3", isolation_level=None, timeout=10)
    lock.execute("BEGIN IMMEDIATE")
    try:
        family = _descendants(srv.proc.pid)  # fit process(es) and multiprocessing's helpers
        srv.kill9()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and any(_alive(p) for p in family):
            time.sleep(0.05)
        left = {p: _cmdline(p) for p in family if _alive(p)}
    finally:
        lock.rollback()
        lock.close()
    assert not left, f"still running after the server was killed: {left}"


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


class SlowUpload(threading.Thread):
    """A raw upload whose body stalls after its first chunk until :meth:`finish`."""

    def __init__(self, base: str, key: str, revision: str, scan: bytes) -> None:
        super().__init__(daemon=True)
        self.url = f"{base}/v1/inspections"
        self.key, self.revision, self.scan = key, revision, scan
        self.go_on = threading.Event()
        self.result: Any = None

    def body(self) -> Iterator[bytes]:
        yield self.scan[:65536]
        self.go_on.wait(60)
        yield self.scan[65536:]

    def run(self) -> None:
        try:
            self.result = httpx.post(
                self.url, content=self.body(), timeout=60,
                params={"class_revision": self.revision, "side": "right", "format": "ply"},
                headers={"X-API-Key": self.key, "Content-Type": "application/octet-stream"},
            )  # fmt: skip
        except httpx.HTTPError as exc:
            self.result = exc

    def finish(self) -> Any:
        self.go_on.set()
        self.join(60)
        return self.result


def _uploads(data: Path) -> list[Path]:
    return sorted((data / "tmp").glob("upload-*"))


def test_fault_server_killed_mid_upload_leaves_no_temp_file(
    tmp_path: Path, seed_tclass: Any, seed_scan: bytes, servers: list[Server]
) -> None:
    env = {"JAWQC_TEMP_MAX_AGE_SECONDS": "1", "JAWQC_JOB_EXECUTOR": "thread"}
    srv = Server(tmp_path, "serve1", **env)
    servers.append(srv)
    key = srv.key()
    up = SlowUpload(srv.base, key, seed_tclass.revision, seed_scan)
    up.start()
    deadline = time.monotonic() + 30
    while not _uploads(srv.data) and time.monotonic() < deadline:
        time.sleep(0.02)
    crashed = _uploads(srv.data)
    assert len(crashed) == 1
    srv.kill9()
    assert isinstance(up.finish(), httpx.HTTPError)  # the client saw the connection die
    assert _uploads(srv.data) == crashed  # the crash left its temp file behind
    time.sleep(1.1)  # older than JAWQC_TEMP_MAX_AGE_SECONDS

    srv = Server(tmp_path, "serve2", **env)  # the start removes it
    servers.append(srv)
    assert _uploads(srv.data) == []
    h = {"X-API-Key": key}
    assert httpx.get(f"{srv.base}/v1/inspections", headers=h).json()["count"] == 0

    # an upload in flight for longer than the max age survives the periodic sweeps
    up = SlowUpload(srv.base, key, seed_tclass.revision, seed_scan)
    up.start()
    deadline = time.monotonic() + 30
    while not _uploads(srv.data) and time.monotonic() < deadline:
        time.sleep(0.02)
    in_flight = _uploads(srv.data)
    assert len(in_flight) == 1
    time.sleep(2.5)  # > max age + one sweep interval (max age / 2)
    assert _uploads(srv.data) == in_flight
    r = up.finish()
    assert r.status_code == 201, r
    assert httpx.get(f"{srv.base}/v1/inspections", headers=h).json()["count"] == 1
    assert _uploads(srv.data) == []


def test_fault_unwritable_shm_stops_serve_with_one_line(tmp_path: Path) -> None:
    """A -shm file this process cannot write (left by another user, a read-only mount) would
    make SQLite map it read-only and die of SIGBUS later: `jawqc serve` refuses to start."""
    from service.runtime import Runtime
    from service.settings import Settings

    data = tmp_path / "var"
    boot = Runtime(Settings(data_dir=data, seed=False, bootstrap_admin=False, job_workers=0))
    boot.prepare(announce=False)
    boot.db.dispose()
    shm = data / "jawqc.sqlite3-shm"
    shm.write_bytes(b"")
    env = os.environ | {"JAWQC_DATA_DIR": str(data), "JAWQC_PORT": str(_free_port())}
    env.pop("JAWQC_DATABASE_URL", None)
    with read_only(shm):
        run = subprocess.run(_cmd(), env=env, cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert run.returncode == 1, run.stdout + run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1, run.stderr
    assert lines[0].startswith("jawqc: error: cannot prepare the service: ")
    assert "jawqc.sqlite3-shm is not writable" in lines[0]
