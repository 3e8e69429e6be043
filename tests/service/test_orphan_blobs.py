"""Orphan scan files (issue 11 item 10): a crash between storing the blob and inserting its rows
leaves a blob no row names; the sweep (at start and periodically) removes it once it is older
than the temp-file age, and never the blob of an upload in flight (its inode stays locked by
the request until the rows are in)."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from service.storage.blobs import BlobStore
from tests.service.conftest import install_class, start

ROOT = Path(__file__).resolve().parents[2]

#: an upload that stores its blob and then hangs before its rows (the request in flight)
IN_FLIGHT = """
import hashlib, sys, time
from pathlib import Path
from service.storage.blobs import BlobStore, TempUpload
blobs = BlobStore(Path(sys.argv[1]))
data = sys.argv[2].encode()
t = blobs.open_temp()
t.write(data)
blobs.commit(TempUpload(t.path, hashlib.sha256(data).hexdigest(), len(data)))
print("stored", flush=True)
time.sleep(60)
"""


def _age(path: Path, seconds: float) -> None:
    past = time.time() - seconds
    os.utime(path, (past, past))


def _crashed_upload(blobs: BlobStore, data: bytes) -> Path:
    """What a process killed between the blob commit and the row insert leaves."""
    up = blobs.write_temp(data)
    path, created = blobs.commit(up)
    assert created and path.exists()
    return path


def test_an_orphan_of_a_crash_is_collected_at_start(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    settings = settings_factory(temp_max_age_seconds=3600)
    blobs = BlobStore(settings.data_dir)
    blobs.ensure()
    orphan = _crashed_upload(blobs, b"a scan whose rows were never written")
    young = _crashed_upload(blobs, b"an orphan younger than the temp-file age")
    _age(orphan, 7200)
    for svc in start(settings):
        assert not orphan.exists()  # collected at start
        assert young.exists()  # (could still be an upload finishing: kept until old)
        rev = install_class(svc.runtime, seed_tclass)
        r = svc.client.post(
            "/v1/inspections", files={"scan": ("s.ply", seed_scan)},
            data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"),
        )  # fmt: skip
        assert r.status_code == 201, r.text
        stored = svc.runtime.blobs.path_for(hashlib.sha256(seed_scan).hexdigest())
        _age(stored, 7200)
        _age(young, 7200)
        assert svc.runtime.sweeper.sweep() == [young]  # the periodic sweep
        assert stored.exists()  # a scan row names it: never an orphan


def test_the_blob_of_an_upload_in_flight_is_never_removed(tmp_path: Path) -> None:
    """Another process stored its blob and has not written its rows yet (it holds the lock);
    an old orphan with the same content is replaced by that upload's own file, so neither a
    new nor a shared blob of an upload in flight is taken."""
    blobs = BlobStore(tmp_path / "var")
    blobs.ensure()
    shared = _crashed_upload(blobs, b"same bytes")
    _age(shared, 7200)
    holders = [
        subprocess.Popen(
            [sys.executable, "-c", IN_FLIGHT, str(blobs.root), text],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            text=True,
        )
        for text in ("same bytes", "new bytes")
    ]
    try:
        for h in holders:
            assert h.stdout is not None and h.stdout.readline().strip() == "stored"
        new = blobs.path_for(hashlib.sha256(b"new bytes").hexdigest())
        for p in (shared, new):
            _age(p, 7200)
        assert blobs.sweep_orphans(3600, lambda digests: set()) == []
        assert shared.exists() and new.exists()
    finally:
        for h in holders:
            h.kill()
            h.wait()
            if h.stdout is not None:
                h.stdout.close()
    # their processes died before writing rows: now both are orphans
    assert sorted(blobs.sweep_orphans(3600, lambda digests: set())) == sorted([shared, new])
    assert blobs.files() == []
