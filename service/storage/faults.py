"""Storage faults: the ways a write fails that are not bugs, named in service terms.

::

    StorageFault
     ├── InsufficientStorage   the file system is full (ENOSPC, EDQUOT, SQLITE_FULL, PG 53100)
     ├── StorageUnwritable     a directory or the database cannot be written (EROFS, EACCES,
     │                         SQLITE_READONLY, SQLite I/O errors, a read-only PostgreSQL)
     ├── DatabaseLocked        the write lock was not granted within the busy timeout
     │                         (SQLITE_BUSY, PG lock_not_available / deadlock)
     ├── DatabaseMissing       the SQLite file was deleted or replaced since it was opened;
     │                         the PostgreSQL database, schema or a table does not exist
     └── DatabaseUnavailable   the PostgreSQL server does not answer

Each class has a ``kind`` (the slug of its problem type, ``urn:jawqc:problem:<kind>``);
service/problems.py maps it to an HTTP status and ``/readyz`` reports it by the same name.
:func:`from_os_error` and :func:`os_faults` translate file-system errors; the database
engine translates driver errors itself (service/storage/db.py).
"""

from __future__ import annotations

import contextlib
import errno
from collections.abc import Iterator
from typing import ClassVar

__all__ = [
    "DatabaseLocked",
    "DatabaseMissing",
    "DatabaseUnavailable",
    "InsufficientStorage",
    "StorageFault",
    "StorageUnwritable",
    "from_os_error",
    "os_faults",
]


class StorageFault(Exception):
    """A write (or the storage it needs) failed for a reason outside the request."""

    kind: ClassVar[str] = "storage-fault"


class InsufficientStorage(StorageFault):
    kind = "insufficient-storage"


class StorageUnwritable(StorageFault):
    kind = "storage-unwritable"


class DatabaseLocked(StorageFault):
    kind = "database-locked"


class DatabaseMissing(StorageFault):
    kind = "database-missing"


class DatabaseUnavailable(StorageFault):
    kind = "database-unavailable"


_FULL = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}
_UNWRITABLE = {errno.EROFS, errno.EACCES, errno.EPERM, errno.EIO, errno.ENOTDIR, errno.EEXIST}


def from_os_error(exc: OSError, what: str) -> StorageFault | None:
    """The fault behind a file-system error while doing ``what`` (None: not a storage fault)."""
    reason = exc.strerror or type(exc).__name__
    if exc.errno in _FULL:
        return InsufficientStorage(f"{what}: {reason}")
    if exc.errno in _UNWRITABLE:
        return StorageUnwritable(f"{what}: {reason}")
    return None


@contextlib.contextmanager
def os_faults(what: str) -> Iterator[None]:
    """Re-raise a file-system error inside the block as its :class:`StorageFault`."""
    try:
        yield
    except OSError as exc:
        fault = from_os_error(exc, what)
        if fault is None:
            raise
        raise fault from exc
