"""Readiness probes of the storage: would a write succeed now?

:func:`probe_database` makes a real write — an insert in a transaction that is rolled back,
so nothing is kept — after the checks of :meth:`Database.check_files` (SQLite: the file is
still the one opened, its folder, ``-wal`` and ``-shm`` writable) and, for SQLite, the free
space of the file's device. The data directory's probe is :meth:`BlobStore.probe`. Both
raise the :class:`~service.storage.faults.StorageFault` a request would meet.
"""

from __future__ import annotations

import uuid

from sqlalchemy import insert, text

from service.storage.db import Database
from service.storage.faults import InsufficientStorage
from service.storage.models import PartRow, utcnow

__all__ = ["probe_database"]


def probe_database(db: Database, *, wait: float, min_free_bytes: int = 0) -> None:
    """Raise the storage fault a write would meet now (waiting at most ``wait`` seconds for
    another writer's lock)."""
    db.check_files()
    free = db.free_bytes()
    if free is not None and free < min_free_bytes:
        raise InsufficientStorage(
            f"{free} bytes are free for the database {db.sqlite_path} "
            f"(JAWQC_MIN_FREE_BYTES keeps {min_free_bytes})"
        )
    wait_ms = max(1, round(wait * 1000))
    with db.write_engine.connect() as conn:
        raw = conn.connection.dbapi_connection if db.is_sqlite else None
        if raw is not None:
            raw.execute(f"PRAGMA busy_timeout={wait_ms}")
        try:
            trans = conn.begin()  # SQLite: BEGIN IMMEDIATE (takes the write lock)
            try:
                if not db.is_sqlite:
                    conn.execute(text(f"SET LOCAL lock_timeout = {wait_ms}"))
                ident = str(uuid.uuid4())
                conn.execute(
                    insert(PartRow).values(
                        id=ident, name=f"readyz-probe-{ident}", description="", created_at=utcnow()
                    )
                )
            finally:
                trans.rollback()
        finally:
            if raw is not None:
                raw.execute(f"PRAGMA busy_timeout={round(db.busy_timeout * 1000)}")
