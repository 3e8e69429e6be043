"""Content-addressed scan storage under the data directory.

A scan lives at ``<data_dir>/scans/<aa>/<bb>/<sha256>`` where ``aa``/``bb`` are the
first hex pairs of its SHA-256. Nothing user-supplied ever becomes a path: uploads
are first written to ``<data_dir>/tmp/<random>`` (same file system) while hashing,
then moved into place with an atomic rename. Files are written once and never
modified; :meth:`BlobStore.discard` removes a file only when the database holds
no row for it (a refused request leaves no file).
"""

from __future__ import annotations

import hashlib
import os
import re
import secrets
import threading
from dataclasses import dataclass
from pathlib import Path

__all__ = ["BlobStore", "TempUpload"]

_SHA = re.compile(r"^[0-9a-f]{64}$")


@dataclass(slots=True)
class TempUpload:
    """An upload spooled to the data directory's tmp folder."""

    path: Path
    sha256: str
    size: int


class BlobStore:
    """Write-once, content-addressed files under ``root``."""

    def __init__(self, data_dir: Path) -> None:
        self.root = Path(data_dir).resolve()
        self.scans = self.root / "scans"
        self.tmp = self.root / "tmp"
        self.lock = threading.Lock()

    def ensure(self) -> None:
        self.scans.mkdir(parents=True, exist_ok=True)
        self.tmp.mkdir(parents=True, exist_ok=True)

    def path_for(self, sha256: str) -> Path:
        """Path of the blob with this digest (digest validated, never a user path)."""
        if not _SHA.match(sha256):
            raise ValueError("not a sha256 hex digest")
        return self.scans / sha256[:2] / sha256[2:4] / sha256

    def new_temp(self) -> Path:
        self.tmp.mkdir(parents=True, exist_ok=True)
        return self.tmp / f"upload-{secrets.token_hex(12)}"

    def write_temp(self, data: bytes) -> TempUpload:
        """Spool bytes to a temp file (used by tests and small uploads)."""
        path = self.new_temp()
        path.write_bytes(data)
        return TempUpload(path, hashlib.sha256(data).hexdigest(), len(data))

    def commit(self, upload: TempUpload) -> tuple[Path, bool]:
        """Move a temp upload into place; returns (path, created). Identical content is shared."""
        dest = self.path_for(upload.sha256)
        with self.lock:
            if dest.exists():
                upload.path.unlink(missing_ok=True)
                return dest, False
            dest.parent.mkdir(parents=True, exist_ok=True)
            with open(upload.path, "rb") as fh:
                os.fsync(fh.fileno())
            os.replace(upload.path, dest)
            return dest, True

    def discard(self, sha256: str) -> None:
        """Remove a blob written by a request that was then refused (caller checked no row)."""
        with self.lock:
            self.path_for(sha256).unlink(missing_ok=True)

    def exists(self, sha256: str) -> bool:
        return self.path_for(sha256).is_file()

    def files(self) -> list[Path]:
        """All stored blobs (for tests and operations)."""
        return sorted(p for p in self.scans.rglob("*") if p.is_file())

    def temp_files(self) -> list[Path]:
        return sorted(p for p in self.tmp.glob("*") if p.is_file()) if self.tmp.exists() else []

    def writable(self) -> bool:
        """True when a file can be created in the data directory (readiness)."""
        try:
            probe = self.new_temp()
            probe.write_bytes(b"")
            probe.unlink()
            return True
        except OSError:
            return False
