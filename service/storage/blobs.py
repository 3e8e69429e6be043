"""Content-addressed scan storage under the data directory.

A scan lives at ``<data_dir>/scans/<aa>/<bb>/<sha256>`` where ``aa``/``bb`` are the
first hex pairs of its SHA-256. Nothing user-supplied ever becomes a path: uploads
are first written to ``<data_dir>/tmp/upload-<random>`` (same file system) while hashing,
then moved into place with an atomic rename. Files are written once and never
modified; :meth:`BlobStore.discard` removes a file only when the database holds
no row for it (a refused request leaves no file).

Temp files of crashed uploads: the writer of a temp file holds an exclusive ``flock`` on it
until its request ends (:meth:`BlobStore.open_temp`); :meth:`BlobStore.sweep_temp` removes
files older than a given age that it can lock, so an upload in flight in any process of the
data directory is never removed.

Orphan blobs: a scan is stored (renamed into ``scans/``) before its rows are inserted, so a
crash between the two leaves a blob no row refers to. They are collected, not prevented
(:meth:`BlobStore.sweep_orphans`, at start and periodically with the temp files): a blob older
than the temp-file age that no scan row names is removed. An upload in flight is safe because
:meth:`BlobStore.commit` always renames the request's own temp file into place (identical
content replaces the stored copy), and that inode stays ``flock``-ed by the request until it
ends, rows included; the sweeper skips what it cannot lock, and removes only under the
exclusive lock of ``scans/.lock`` that every commit's rename holds shared, after checking the
name still is the inode it locked. File-system errors surface as storage faults
(service/storage/faults.py): a full disk as ``InsufficientStorage``, a read-only or
unwritable directory as ``StorageUnwritable``.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import logging
import os
import re
import secrets
import threading
import time
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from service.storage.db import free_bytes
from service.storage.faults import InsufficientStorage, StorageFault, os_faults

__all__ = ["BlobStore", "TempFile", "TempSweeper", "TempUpload"]

_log = logging.getLogger("jawqc.storage")

_SHA = re.compile(r"^[0-9a-f]{64}$")
_PROBE_BYTES = 4096  # one block: a 0-byte file proves nothing about free space


@dataclass(slots=True)
class TempUpload:
    """An upload spooled to the data directory's tmp folder."""

    path: Path
    sha256: str
    size: int


class TempFile:
    """A new temp file open for writing, locked (``flock``) until :meth:`close`.

    Writes go through :meth:`write` (a full disk raises ``InsufficientStorage``); the lock
    tells :meth:`BlobStore.sweep_temp` of every process that the upload is in flight.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        with os_faults(f"creating a temp file in {path.parent}"):
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BaseException:
            os.close(fd)
            path.unlink(missing_ok=True)
            raise
        self._fh: BinaryIO = os.fdopen(fd, "wb", buffering=0)

    def write(self, data: bytes) -> None:
        with os_faults(f"writing {self.path.name} in {self.path.parent}"):
            view = memoryview(data)
            while view:
                view = view[self._fh.write(view) or 0 :]

    def close(self, *, remove: bool = True) -> None:
        """Release the lock (and remove the file unless it was moved away or ``remove=False``)."""
        if remove:  # (a read-only directory keeps it: the sweeper of a later start removes it)
            with contextlib.suppress(OSError):
                self.path.unlink(missing_ok=True)
        self._fh.close()


class BlobStore:
    """Write-once, content-addressed files under ``root``.

    Parameters
    ----------
    data_dir : the data directory (``scans/`` and ``tmp/`` live in it)
    min_free_bytes : int, bytes the file system keeps free: uploads that would go below it
        are refused (:meth:`check_space`) and :meth:`probe` reports the directory as full
    """

    def __init__(self, data_dir: Path, *, min_free_bytes: int = 0) -> None:
        self.root = Path(data_dir).resolve()
        self.scans = self.root / "scans"
        self.tmp = self.root / "tmp"
        self.min_free_bytes = min_free_bytes
        self.lock = threading.Lock()

    def ensure(self) -> None:
        with os_faults(f"creating the folders of {self.root}"):
            self.scans.mkdir(parents=True, exist_ok=True)
            self.tmp.mkdir(parents=True, exist_ok=True)

    def path_for(self, sha256: str) -> Path:
        """Path of the blob with this digest (digest validated, never a user path)."""
        if not _SHA.match(sha256):
            raise ValueError("not a sha256 hex digest")
        return self.scans / sha256[:2] / sha256[2:4] / sha256

    def new_temp(self) -> Path:
        with os_faults(f"creating {self.tmp}"):
            self.tmp.mkdir(parents=True, exist_ok=True)
        return self.tmp / f"upload-{secrets.token_hex(12)}"

    def open_temp(self) -> TempFile:
        """A new locked temp file for an upload (close it when the request ends)."""
        return TempFile(self.new_temp())

    def write_temp(self, data: bytes) -> TempUpload:
        """Spool bytes to a temp file (used by tests and small uploads)."""
        path = self.new_temp()
        with os_faults(f"writing {path}"):
            path.write_bytes(data)
        return TempUpload(path, hashlib.sha256(data).hexdigest(), len(data))

    def free_bytes(self) -> int | None:
        """Bytes available on the data directory's file system (None: cannot tell)."""
        return free_bytes(self.root if self.root.exists() else self.root.parent)

    def check_space(self, need: int = 0) -> None:
        """Raise ``InsufficientStorage`` unless ``need`` bytes fit above ``min_free_bytes``."""
        free = self.free_bytes()
        if free is not None and free < self.min_free_bytes + need:
            what = f"an upload of {need} bytes" if need else "uploads"
            raise InsufficientStorage(
                f"{free} bytes are free in {self.root}: too little for {what} "
                f"(JAWQC_MIN_FREE_BYTES keeps {self.min_free_bytes} bytes free)"
            )

    def commit(self, upload: TempUpload) -> tuple[Path, bool]:
        """Move a temp upload into place; returns (path, created). Identical content is shared.

        The temp file is renamed into place even when the blob exists (same bytes: readers of
        the old copy keep their open file), so the stored inode is the one the request's
        :class:`TempFile` holds locked until it ends: :meth:`sweep_orphans` never takes the
        blob of a request whose rows are not written yet. ``created`` is False when the blob
        existed (another row may use it: the caller must not discard it).
        """
        dest = self.path_for(upload.sha256)
        with self.lock, os_faults(f"storing the scan in {self.scans}"):
            existed = dest.exists()
            dest.parent.mkdir(parents=True, exist_ok=True)
            with open(upload.path, "rb") as fh:
                os.fsync(fh.fileno())
            with self._scans_lock(fcntl.LOCK_SH):
                os.replace(upload.path, dest)
            return dest, not existed

    @contextlib.contextmanager
    def _scans_lock(self, how: int) -> Iterator[None]:
        """``flock`` of ``scans/.lock``: commits rename under it shared, the orphan sweep
        removes under it exclusive."""
        fd = os.open(self.scans / ".lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, how)
            yield
        finally:
            os.close(fd)

    def sweep_orphans(
        self,
        max_age: float,
        referenced: Callable[[Collection[str]], Collection[str]],
        *,
        now: float | None = None,
    ) -> list[Path]:
        """Remove blobs older than ``max_age`` seconds that no scan row names; returns them.

        ``referenced(digests)`` answers which of the digests have a scan row. A blob whose
        inode is locked (an upload in flight: see :meth:`commit`) is skipped; so is one whose
        name was replaced by a commit meanwhile.
        """
        now = time.time() if now is None else now
        if not self.scans.is_dir():
            return []
        old: dict[str, Path] = {}
        for p in self.files():
            with contextlib.suppress(OSError):
                if _SHA.match(p.name) and now - p.stat().st_mtime >= max_age:
                    old[p.name] = p
        if not old:
            return []
        unreferenced = set(old) - set(referenced(list(old)))
        removed: list[Path] = []
        for sha in sorted(unreferenced):
            p = old[sha]
            try:
                fd = os.open(p, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
            except OSError:
                continue
            try:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    continue  # the blob of an upload in flight
                if now - os.fstat(fd).st_mtime < max_age or referenced([sha]):
                    continue  # (a row came meanwhile)
                with self.lock, self._scans_lock(fcntl.LOCK_EX):
                    if os.stat(p).st_ino != os.fstat(fd).st_ino:
                        continue  # a commit replaced it: that upload's blob
                    p.unlink()
                removed.append(p)
            except OSError:
                continue
            finally:
                os.close(fd)
        return removed

    def discard(self, sha256: str) -> None:
        """Remove a blob written by a request that was then refused (caller checked no row)."""
        with self.lock, os_faults(f"removing a refused scan from {self.scans}"):
            self.path_for(sha256).unlink(missing_ok=True)

    def exists(self, sha256: str) -> bool:
        return self.path_for(sha256).is_file()

    def files(self) -> list[Path]:
        """All stored blobs (for tests and operations)."""
        return sorted(
            p for p in self.scans.rglob("*") if p.is_file() and not p.name.startswith(".")
        )

    def temp_files(self) -> list[Path]:
        return sorted(p for p in self.tmp.glob("*") if p.is_file()) if self.tmp.exists() else []

    def sweep_temp(self, max_age: float, *, now: float | None = None) -> list[Path]:
        """Remove temp files last written more than ``max_age`` seconds ago that no process
        holds (a writer's ``flock``); returns the files removed."""
        now = time.time() if now is None else now
        removed: list[Path] = []
        for p in self.temp_files():
            try:
                if now - p.stat().st_mtime < max_age:
                    continue
                fd = os.open(p, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
            except OSError:
                continue
            try:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    continue  # an upload in flight (this or another process)
                if os.fstat(fd).st_ino != p.stat().st_ino:
                    continue  # the name was reused meanwhile
                p.unlink()
                removed.append(p)
            except OSError:
                continue
            finally:
                os.close(fd)
        return removed

    def probe(self) -> None:
        """A real write: free space above ``min_free_bytes``, one block written and fsynced in
        ``tmp/``, renamed into ``scans/`` (as a blob is stored) and removed. Raises the
        storage fault that an upload would meet."""
        self.check_space()
        self.ensure()
        name = f"probe-{secrets.token_hex(8)}"
        path, dest = self.tmp / name, self.scans / f".{name}"
        with os_faults(f"writing to {self.root}"):
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
                try:
                    os.write(fd, b"\0" * _PROBE_BYTES)
                    os.fsync(fd)
                finally:
                    os.close(fd)
                os.replace(path, dest)
                dest.unlink()
            finally:
                with contextlib.suppress(OSError):
                    path.unlink(missing_ok=True)
                with contextlib.suppress(OSError):
                    dest.unlink(missing_ok=True)

    def writable(self) -> bool:
        """True when :meth:`probe` passes."""
        try:
            self.probe()
            return True
        except StorageFault:
            return False


class TempSweeper:
    """Removes stale temp files (:meth:`BlobStore.sweep_temp`) and, given ``referenced``,
    orphan blobs (:meth:`BlobStore.sweep_orphans`) now and then every
    ``min(max_age / 2, 600)`` seconds in a daemon thread."""

    def __init__(
        self,
        blobs: BlobStore,
        max_age: float,
        referenced: Callable[[Collection[str]], Collection[str]] | None = None,
    ) -> None:
        self.blobs = blobs
        self.max_age = max_age
        self.referenced = referenced
        self.interval = min(max_age / 2, 600.0)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def sweep(self) -> list[Path]:
        removed = self.blobs.sweep_temp(self.max_age)
        if removed:
            _log.info("removed stale temp files", extra={"count": len(removed)})
        if self.referenced is not None:
            orphans = self.blobs.sweep_orphans(self.max_age, self.referenced)
            if orphans:
                _log.info("removed orphan scan files", extra={"count": len(orphans)})
            removed += orphans
        return removed

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="jawqc-temp-sweeper", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            try:
                self.sweep()
            except Exception:
                _log.exception("temp sweep failed")
