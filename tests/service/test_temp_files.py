"""Temp files: uploads spool only into ``<data_dir>/tmp``; stale ones are swept, never one in
flight (the writer's flock, held by another process here)."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest

from service.storage.blobs import BlobStore, TempSweeper
from tests.service.conftest import install_class, start, synth_scan_bytes

HOLD = """
import sys, time
from pathlib import Path
from service.storage.blobs import BlobStore
t = BlobStore(Path(sys.argv[1])).open_temp()
t.write(b"half an upload")
print(t.path, flush=True)
time.sleep(60)
"""


def _age(path: Path, seconds: float) -> None:
    past = time.time() - seconds
    os.utime(path, (past, past))


def test_sweep_removes_stale_temp_files_but_never_one_in_flight(tmp_path: Path) -> None:
    blobs = BlobStore(tmp_path / "var")
    blobs.ensure()
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(blobs.root)], stdout=subprocess.PIPE, text=True,
        cwd=Path(__file__).resolve().parents[2],
    )  # fmt: skip
    try:
        assert holder.stdout is not None
        in_flight = Path(holder.stdout.readline().strip())
        crashed = blobs.tmp / "upload-crashed"
        crashed.write_bytes(b"left by a killed worker")
        young = blobs.tmp / "upload-young"
        young.write_bytes(b"just created, no lock yet")
        _age(in_flight, 7200)
        _age(crashed, 7200)
        assert blobs.sweep_temp(3600) == [crashed]
        assert in_flight.exists() and young.exists() and not crashed.exists()
    finally:
        holder.kill()
        holder.wait()
        if holder.stdout is not None:
            holder.stdout.close()
    assert blobs.sweep_temp(3600) == [in_flight]  # its writer is gone: now it is stale
    assert blobs.temp_files() == [young]


def test_sweeper_runs_at_start_and_periodically(settings_factory: Any) -> None:
    settings = settings_factory(temp_max_age_seconds=0.4)
    stale = Path(settings.data_dir) / "tmp" / "upload-from-before"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"x")
    _age(stale, 10)
    for svc in start(settings):
        assert not stale.exists()  # removed at start
        later = svc.runtime.blobs.tmp / "upload-later"
        later.write_bytes(b"y")
        deadline = time.monotonic() + 10
        while later.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not later.exists()  # removed by the periodic sweep (every 0.2 s here)
    assert TempSweeper(BlobStore(settings.data_dir), 3600).interval == 600


def test_multipart_upload_never_touches_the_system_temp_dir(
    settings_factory: Any, seed_tclass: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A 2.4 MB file part (Starlette would roll it over to the system temp directory past
    1 MiB) is written only into the data directory's tmp/, byte for byte."""
    scan = synth_scan_bytes(seed_tclass, n_points=100_000, tmp=tmp_path)
    assert len(scan) > 2 << 20
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "no-system-temp-dir"))
    for svc in start(settings_factory(sync_max_points=0, job_workers=0)):
        rev = install_class(svc.runtime, seed_tclass)
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("big.ply", scan)},
            data={"class_revision": rev, "side": "right", "serial": "SN-big", "station": "QC-1"},
            headers=svc.h("operator"),
        )  # fmt: skip
        assert r.status_code == 202, r.text
        body = r.json()
        assert body["serial"] == "SN-big" and body["station"] == "QC-1"
        assert body["scan"]["sha256"] == hashlib.sha256(scan).hexdigest()
        assert svc.runtime.blobs.path_for(body["scan"]["sha256"]).read_bytes() == scan
        assert svc.runtime.blobs.temp_files() == []


def test_multipart_limits_are_400(settings_factory: Any, seed_tclass: Any) -> None:
    for svc in start(settings_factory()):
        rev = install_class(svc.runtime, seed_tclass)
        form = {"class_revision": rev, "side": "right"}
        h = svc.h("operator")
        two = [("scan", ("a.ply", b"ply")), ("other", ("b.ply", b"ply"))]
        r = svc.client.post("/v1/inspections", files=two, data=form, headers=h)
        assert r.status_code == 400 and "one file part" in r.json()["detail"]
        many = form | {f"f{i}": "x" for i in range(40)}
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("a.ply", b"p")}, data=many, headers=h
        )
        assert r.status_code == 400 and "too many fields" in r.json()["detail"]
        big = form | {"serial": "x" * (1 << 20 | 1)}
        r = svc.client.post("/v1/inspections", files={"scan": ("a.ply", b"p")}, data=big, headers=h)
        assert r.status_code == 400 and "larger than" in r.json()["detail"]
        assert svc.runtime.blobs.temp_files() == [] and svc.runtime.blobs.files() == []
