"""Storage faults answer a specific problem, never 500; /readyz says so; nothing is lost.

Each test makes the fault for real (docs/api.md lists the problem types): a tmpfs filled to
the last byte, a read-only bind mount over the data directory, another connection holding the
database's write lock past the busy timeout, the SQLite file deleted under the running
service, a free-space threshold above the free space. Only without root is a full disk
injected (``ENOSPC`` from the temp-file writes). After each fault is cleared the same upload
is accepted once: no accepted upload is lost or duplicated.
"""

from __future__ import annotations

import contextlib
import errno
import sqlite3
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import create_engine, text

from service.storage import blobs as blobs_mod
from service.storage.faults import os_faults
from service.storage.models import InspectionRow
from tests.service.conftest import PG_URL, Svc, install_class, start
from tests.support.faults import can_mount, fill, read_only, tmpfs

SQLITE_ONLY = pytest.mark.parametrize("backend", ["sqlite"])


def _upload(svc: Svc, rev: str, scan: bytes, **kw: Any) -> Any:
    return svc.client.post(
        "/v1/inspections", files={"scan": ("jaw.ply", scan)},
        data={"class_revision": rev, "side": "right"}, headers=svc.h("operator"), **kw,
    )  # fmt: skip


def _chunked(svc: Svc, rev: str, scan: bytes) -> Any:
    """A raw upload without Content-Length (the size is unknown until the body ends)."""

    def body() -> Any:
        for i in range(0, len(scan), 65536):
            yield scan[i : i + 65536]

    return svc.client.post(
        "/v1/inspections", params={"class_revision": rev, "side": "right", "format": "ply"},
        content=body(), headers=svc.h("operator") | {"Content-Type": "application/octet-stream"},
    )  # fmt: skip


def _problem(r: Any, status: int, kind: str, *, retry: bool) -> None:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    assert r.json()["type"] == f"urn:jawqc:problem:{kind}", r.text
    assert ("Retry-After" in r.headers) is retry


def _inspections(svc: Svc) -> int:
    with svc.runtime.db.session() as s:
        return s.query(InspectionRow).count()


def _not_ready(svc: Svc, check: str, kind: str) -> dict[str, Any]:
    r = svc.client.get("/readyz")
    assert r.status_code == 503 and r.headers["Retry-After"], r.text
    doc: dict[str, Any] = r.json()
    assert doc["status"] == "unavailable" and doc[check].startswith(f"{kind}: "), doc
    return doc


def _ready(svc: Svc) -> None:
    r = svc.client.get("/readyz")
    assert r.status_code == 200, r.text


@SQLITE_ONLY
def test_fault_full_disk_answers_507(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes, tmp_path: Path, monkeypatch: Any
) -> None:
    """A data directory on a full file system: 507 for uploads (announced size or not), 503
    readiness; after space is freed the upload is accepted exactly once."""
    mounted = can_mount(tmp_path / "probe")
    fs = tmp_path / "fs"
    fs.mkdir()
    with tmpfs(fs, 24 << 20) if mounted else contextlib.nullcontext(fs):
        for svc in start(settings_factory(data_dir=fs / "var", min_free_bytes=0)):
            rev = install_class(svc.runtime, seed_tclass)
            assert _upload(svc, rev, seed_scan).status_code == 201
            _ready(svc)
            if mounted:
                filler = fill(fs)
            else:  # no root: the kernel cannot be asked, so the writes fail as on a full disk
                filler = fs / "filler"

                def full(self: Any, data: bytes) -> None:
                    with os_faults(f"writing {self.path.name}"):  # as TempFile.write does
                        raise OSError(errno.ENOSPC, "No space left on device")

                monkeypatch.setattr(blobs_mod.TempFile, "write", full)
                monkeypatch.setattr(blobs_mod.BlobStore, "free_bytes", lambda self: 0)
            if mounted:
                _not_ready(svc, "data_dir", "insufficient-storage")
            _problem(_upload(svc, rev, seed_scan), 507, "insufficient-storage", retry=False)
            _problem(_chunked(svc, rev, seed_scan), 507, "insufficient-storage", retry=False)
            r = svc.client.post("/v1/parts", json={"name": "on-a-full-disk"}, headers=svc.h())
            assert r.status_code in (201, 507), r.text  # SQLite may still fit a row in its WAL
            if r.status_code == 507:
                assert r.json()["type"] == "urn:jawqc:problem:insufficient-storage"
            assert _inspections(svc) == 1 and svc.runtime.blobs.temp_files() == []
            monkeypatch.undo()
            filler.unlink(missing_ok=True)
            _ready(svc)
            assert _upload(svc, rev, seed_scan).status_code == 201
            assert _inspections(svc) == 2 and len(svc.runtime.blobs.files()) == 1


@SQLITE_ONLY
def test_fault_free_space_threshold(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    """Less free space than JAWQC_MIN_FREE_BYTES: uploads 507 before a byte is written."""
    for svc in start(settings_factory(min_free_bytes=1 << 62)):
        rev = install_class(svc.runtime, seed_tclass)
        doc = _not_ready(svc, "data_dir", "insufficient-storage")
        assert doc["database"].startswith("insufficient-storage: ") and doc["free_bytes"] > 0
        r = _upload(svc, rev, seed_scan)
        _problem(r, 507, "insufficient-storage", retry=False)
        assert "JAWQC_MIN_FREE_BYTES" in r.json()["detail"]
        assert _inspections(svc) == 0 and svc.runtime.blobs.temp_files() == []


@SQLITE_ONLY
def test_fault_read_only_data_dir(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    """The data directory turns read-only under the running service: 503 storage-unwritable
    with Retry-After, readiness 503; writable again: accepted once."""
    for svc in start(settings_factory()):
        rev = install_class(svc.runtime, seed_tclass)
        root = svc.runtime.blobs.root
        with read_only(root):
            _not_ready(svc, "data_dir", "storage-unwritable")
            _problem(_upload(svc, rev, seed_scan), 503, "storage-unwritable", retry=True)
            _problem(_chunked(svc, rev, seed_scan), 503, "storage-unwritable", retry=True)
        assert _inspections(svc) == 0 and svc.runtime.blobs.files() == []
        _ready(svc)
        assert _upload(svc, rev, seed_scan).status_code == 201
        assert _inspections(svc) == 1 and svc.runtime.blobs.temp_files() == []


def test_fault_database_locked(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes, backend: str
) -> None:
    """Another writer holds the lock past the busy timeout: 503 database-locked with
    Retry-After (and readiness 503 on SQLite, where the lock is the whole database)."""
    for svc in start(settings_factory(database_busy_timeout_seconds=0.3)):
        rev = install_class(svc.runtime, seed_tclass)
        _ready(svc)
        db = svc.runtime.db
        if backend == "sqlite":
            assert db.sqlite_path is not None
            locker: Any = sqlite3.connect(db.sqlite_path, isolation_level=None)
            locker.execute("BEGIN IMMEDIATE")
        else:
            engine = create_engine(PG_URL)
            locker = engine.connect()
            locker.execute(text(f'SET search_path TO "{db.schema}"'))
            locker.execute(text("SET LOCAL idle_in_transaction_session_timeout = '30s'"))
            locker.execute(text("LOCK TABLE inspections, parts IN EXCLUSIVE MODE"))
        try:
            _problem(_upload(svc, rev, seed_scan), 503, "database-locked", retry=True)
            r = svc.client.post("/v1/parts", json={"name": "while-locked"}, headers=svc.h())
            _problem(r, 503, "database-locked", retry=True)
            if backend == "sqlite":
                _not_ready(svc, "database", "database-locked")
        finally:
            locker.rollback()
            locker.close()
            if backend != "sqlite":
                engine.dispose()
        assert svc.runtime.blobs.files() == [] and svc.runtime.blobs.temp_files() == []
        _ready(svc)
        assert _upload(svc, rev, seed_scan).status_code == 201
        assert _inspections(svc) == 1


@SQLITE_ONLY
@pytest.mark.parametrize("which", ["file", "file+wal+shm"])
def test_fault_deleted_database(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes, which: str
) -> None:
    """The SQLite file is deleted under the running service: every write answers 503
    database-missing (none is acknowledged into the dead file), readiness 503, and the file
    is not silently re-created."""
    settings = settings_factory()
    for svc in start(settings):
        rev = install_class(svc.runtime, seed_tclass)
        assert _upload(svc, rev, seed_scan).status_code == 201
        path = svc.runtime.db.sqlite_path
        assert path is not None
        path.unlink()
        if which != "file":
            for suffix in ("-wal", "-shm"):
                path.with_name(path.name + suffix).unlink(missing_ok=True)
        _not_ready(svc, "database", "database-missing")
        _problem(_upload(svc, rev, seed_scan), 503, "database-missing", retry=True)
        r = svc.client.post("/v1/parts", json={"name": "into-the-void"}, headers=svc.h())
        _problem(r, 503, "database-missing", retry=True)
        svc.runtime.db.engine.dispose()  # new connections: refused, the file is not re-created
        r = svc.client.post("/v1/parts", json={"name": "into-the-void"}, headers=svc.h())
        _problem(r, 503, "database-missing", retry=True)
        assert not path.exists()
        assert len(svc.runtime.blobs.files()) == 1  # the refused upload kept no file
    for svc in start(settings):  # a restart starts an empty database: nothing was acknowledged
        assert _inspections(svc) == 0


@SQLITE_ONLY
def test_fault_database_locked_during_a_sync_fit_answers_202(
    settings_factory: Any, seed_tclass: Any, seed_scan: bytes
) -> None:
    """The scan was accepted (rows committed) but its outcome cannot be written: the request
    answers 202 with the job, and the job finishes once the lock is gone — one inspection."""
    settings = settings_factory(database_busy_timeout_seconds=0.5, job_lease_seconds=1.0)
    for svc in start(settings):
        rev = install_class(svc.runtime, seed_tclass)
        path = svc.runtime.db.sqlite_path
        assert path is not None
        answer: list[Any] = []
        upload = threading.Thread(
            target=lambda s=svc, c=rev, out=answer: out.append(_upload(s, c, seed_scan))
        )
        watch = sqlite3.connect(path, isolation_level=None, timeout=10)
        try:
            upload.start()
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:  # the rows are committed: the fit runs now
                if watch.execute("SELECT count(*) FROM inspections").fetchone()[0]:
                    break
                time.sleep(0.002)
            watch.execute("BEGIN IMMEDIATE")
            upload.join(30)
        finally:
            watch.rollback()
            watch.close()
        r = answer[0]
        assert r.status_code == 202, r.text
        assert r.json()["state"] == "running" and r.headers["Location"].startswith("/v1/jobs/")
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            job = svc.client.get(r.headers["Location"], headers=svc.h()).json()
            if job["state"] in ("succeeded", "failed"):
                break
            time.sleep(0.1)
        assert job["state"] == "succeeded" and job["attempts"] == 2, job
        assert _inspections(svc) == 1
