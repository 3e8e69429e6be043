"""Engine factory and transactions.

SQLite (embedded default) runs in WAL mode with a busy timeout and
``foreign_keys=ON``. Write transactions on SQLite begin with ``BEGIN IMMEDIATE``
(so two writers queue on the busy timeout instead of failing on a read-to-write
lock upgrade); read transactions stay deferred so readers never block. On
PostgreSQL an optional schema is put on the ``search_path`` (tests use a unique
schema per run) and ``lock_timeout`` is the same busy timeout.

Storage faults (service/storage/faults.py) instead of driver errors: every driver error
that means "full", "locked", "read-only", "missing" or "unreachable" is re-raised by the
engine as its :class:`~service.storage.faults.StorageFault`. The SQLite file is watched:
once opened, new connections open it with ``mode=rw`` (a deleted file is never silently
re-created empty), a connection to another file than the first one opened is refused, and
every write transaction checks at ``BEGIN`` and again at ``COMMIT`` that the path still
names the file that was opened (device and inode) — a write into a deleted database is
refused with :class:`~service.storage.faults.DatabaseMissing` instead of acknowledged.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import sqlite3
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any
from urllib.parse import quote

from sqlalchemy import Engine, MetaData, create_engine, event, make_url, text
from sqlalchemy.engine import ExceptionContext
from sqlalchemy.orm import DeclarativeBase, Session, sessionmaker

from service.storage.faults import (
    DatabaseLocked,
    DatabaseMissing,
    DatabaseUnavailable,
    InsufficientStorage,
    StorageFault,
    StorageUnwritable,
)

if TYPE_CHECKING:
    from service.settings import Settings

__all__ = ["NAMING_CONVENTION", "Base", "Database", "free_bytes"]

NAMING_CONVENTION = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}

#: an SQLite I/O error with less free space than this on the file's device means "full"
_NEARLY_FULL = 1 << 20


class Base(DeclarativeBase):
    """Declarative base with a constraint naming convention (stable migration names)."""

    metadata = MetaData(naming_convention=NAMING_CONVENTION)


def free_bytes(path: Path) -> int | None:
    """Bytes available to this process on the file system of ``path`` (None: cannot tell)."""
    try:
        st = os.statvfs(path)
    except OSError:
        return None
    return int(st.f_bavail * st.f_frsize)


class Database:
    """An engine plus the two session factories (read = deferred, write = immediate).

    Parameters
    ----------
    url : SQLAlchemy URL (``sqlite:///<path>`` or ``postgresql+psycopg://…``)
    schema : PostgreSQL schema put on the ``search_path``
    busy_timeout : float, seconds a write waits for the lock of another writer before it
        fails with :class:`~service.storage.faults.DatabaseLocked` (SQLite ``busy_timeout``,
        PostgreSQL ``lock_timeout``)
    """

    def __init__(
        self,
        url: str,
        *,
        schema: str | None = None,
        echo: bool = False,
        busy_timeout: float = 30.0,
    ) -> None:
        self.url = url
        self.schema = schema
        self.busy_timeout = busy_timeout
        self.is_sqlite = url.startswith("sqlite")
        self.sqlite_path = _sqlite_file(url) if self.is_sqlite else None
        self._identity: tuple[int, int] | None = None  # (st_dev, st_ino) of the file opened
        self._identity_lock = threading.Lock()
        kwargs: dict[str, Any] = {"echo": echo, "future": True}
        if self.sqlite_path is not None:
            kwargs["creator"] = self._connect_sqlite
        elif self.is_sqlite:
            kwargs["connect_args"] = {"check_same_thread": False, "timeout": busy_timeout}
        else:
            kwargs["pool_pre_ping"] = True
            kwargs["pool_size"] = 10
            kwargs["max_overflow"] = 20
            options = f"-clock_timeout={round(busy_timeout * 1000)}"
            if schema:
                options += f" -csearch_path={schema}"
            kwargs["connect_args"] = {"options": options}
        self.engine: Engine = create_engine(url, **kwargs)
        event.listen(self.engine, "handle_error", self._translate)
        if self.is_sqlite:
            _install_sqlite_hooks(self)
        self.write_engine: Engine = self.engine.execution_options(jawqc_write=True)
        self._read = sessionmaker(self.engine, expire_on_commit=False)
        self._write = sessionmaker(self.write_engine, expire_on_commit=False)

    @classmethod
    def from_settings(cls, settings: Settings) -> Database:
        """The database of ``settings`` (URL, schema, busy timeout)."""
        return cls(
            settings.effective_database_url,
            schema=settings.database_schema,
            busy_timeout=settings.database_busy_timeout_seconds,
        )

    def session(self, *, write: bool = False) -> Session:
        """A new session (caller closes it); ``write=True`` on SQLite begins IMMEDIATE."""
        return (self._write if write else self._read)()

    @contextlib.contextmanager
    def transaction(self) -> Iterator[Session]:
        """One write transaction: commit on success, roll back on any exception."""
        with self.session(write=True) as s, s.begin():
            yield s

    def ensure_schema(self) -> None:
        """Create the SQLite file's folder or the PostgreSQL schema named in settings."""
        if self.sqlite_path is not None:
            self.sqlite_path.parent.mkdir(parents=True, exist_ok=True)
        if self.schema and not self.is_sqlite:
            with self.engine.connect() as c:
                c.execute(text(f'CREATE SCHEMA IF NOT EXISTS "{self.schema}"'))
                c.commit()

    def check_file(self) -> None:
        """Raise :class:`DatabaseMissing` when the SQLite path no longer names the file that
        was opened (deleted, or replaced by another file); no-op for PostgreSQL."""
        path, opened = self.sqlite_path, self._identity
        if path is None or opened is None:
            return
        try:
            st = os.stat(path)
        except FileNotFoundError:
            raise DatabaseMissing(
                f"the database file {path} was deleted while the service ran; "
                "restore it from the backup and restart the service"
            ) from None
        except OSError as exc:
            raise StorageUnwritable(
                f"cannot look at the database file {path}: {exc.strerror}"
            ) from exc
        if (st.st_dev, st.st_ino) != opened:
            raise DatabaseMissing(
                f"the database file {path} was replaced while the service ran; "
                "restart the service to open the new file"
            )

    def check_files(self) -> None:
        """SQLite: the folder and the database files that exist (``-wal``, ``-shm``) must be
        writable by this process — SQLite maps an unwritable ``-shm`` read-only and may then
        die of SIGBUS — and the path must still name the file opened. Raises
        :class:`StorageUnwritable` (or :class:`DatabaseMissing`) with the file named.

        Only permission checks (``access(2)``), never an open: closing another descriptor of
        the file would drop SQLite's POSIX locks in this process.
        """
        path = self.sqlite_path
        if path is None:
            return
        eff = os.access in os.supports_effective_ids
        folder = path.parent
        if folder.exists() and not os.access(folder, os.W_OK | os.X_OK, effective_ids=eff):
            raise StorageUnwritable(
                f"the database folder {folder} is not writable by this process: "
                "fix its owner or permissions"
            )
        for p in (path, path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm")):
            if p.exists() and not os.access(p, os.R_OK | os.W_OK, effective_ids=eff):
                raise StorageUnwritable(
                    f"the database file {p} is not writable by this process: "
                    "fix its owner or permissions (or remove a stale -shm/-wal file while "
                    "no jawqc process runs)"
                )
        self.check_file()

    def free_bytes(self) -> int | None:
        """Free bytes on the SQLite file's device (None for PostgreSQL)."""
        return None if self.sqlite_path is None else free_bytes(self.sqlite_path.parent)

    @contextlib.contextmanager
    def migration_lock(self, lock_dir: Path) -> Iterator[None]:
        """Serialise migrations/seeding between processes (file lock + PG advisory lock)."""
        lock_dir.mkdir(parents=True, exist_ok=True)
        with open(lock_dir / ".migrate.lock", "w") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                if self.is_sqlite:
                    yield
                else:
                    with self.engine.connect() as c:
                        # wait for the other starter however long (this transaction only)
                        c.execute(text("SET LOCAL lock_timeout = 0"))
                        c.execute(text("SELECT pg_advisory_lock(794511)"))
                        c.commit()
                        try:
                            yield
                        finally:
                            c.execute(text("SELECT pg_advisory_unlock(794511)"))
                            c.commit()
            finally:
                fcntl.flock(fh, fcntl.LOCK_UN)

    def ping(self) -> None:
        """Raise when the database does not answer."""
        with self.engine.connect() as c:
            c.execute(text("SELECT 1"))

    def dispose(self) -> None:
        self.engine.dispose()

    # --- internals -------------------------------------------------------------------------

    def _connect_sqlite(self) -> sqlite3.Connection:
        """A DBAPI connection to the file: created when this Database never saw it, else
        ``mode=rw`` (never re-created empty) and refused when it is another file."""
        path = self.sqlite_path
        assert path is not None
        mode = "rwc" if self._identity is None else "rw"
        conn = sqlite3.connect(
            f"file:{quote(str(path))}?mode={mode}",
            uri=True,
            timeout=self.busy_timeout,
            check_same_thread=False,
        )
        try:
            st = os.stat(path)
            with self._identity_lock:
                if self._identity is None:
                    self._identity = (st.st_dev, st.st_ino)
            self.check_file()
        except BaseException:
            conn.close()
            raise
        return conn

    def _translate(self, ctx: ExceptionContext) -> BaseException | None:
        """``handle_error`` hook: a driver error that is a storage fault becomes that fault."""
        if ctx.is_pre_ping:
            return None  # let the pool reconnect
        fault = self.fault_of(ctx.original_exception)
        if self.is_sqlite and isinstance(fault, StorageUnwritable | DatabaseMissing):
            # a connection opened read-only (or on a dead file) stays so: replace this one
            ctx.is_disconnect = True
            ctx.invalidate_pool_on_disconnect = False
        return fault

    def fault_of(self, exc: BaseException) -> StorageFault | None:
        """The storage fault a driver error means (None: a bug or a constraint, not a fault)."""
        if isinstance(exc, StorageFault):
            return exc
        if isinstance(exc, sqlite3.Error):
            return self._sqlite_fault(exc)
        sqlstate = getattr(exc, "sqlstate", None)
        if self.is_sqlite or type(exc).__module__.split(".")[0] != "psycopg":
            return None
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if sqlstate == "53100":
            return InsufficientStorage(f"the database server is out of disk space: {msg}")
        if sqlstate in ("55P03", "40P01"):
            return DatabaseLocked(f"the database lock was not granted in time: {msg}")
        if sqlstate == "25006":
            return StorageUnwritable(f"the database is read-only: {msg}")
        if sqlstate in ("3D000", "3F000", "42P01"):
            return DatabaseMissing(f"the database or its tables are missing: {msg}")
        unreachable = (
            sqlstate is None or sqlstate.startswith("08") or sqlstate in ("57P01", "57P03")
        )
        if unreachable and type(exc).__name__ in ("OperationalError", "InterfaceError"):
            return DatabaseUnavailable(f"the database server does not answer: {msg}")
        return None

    def _sqlite_fault(self, exc: sqlite3.Error) -> StorageFault | None:
        name = str(getattr(exc, "sqlite_errorname", ""))
        path = self.sqlite_path or Path("database")
        if name.startswith(("SQLITE_BUSY", "SQLITE_LOCKED")):
            return DatabaseLocked(
                f"another writer held the database lock for more than {self.busy_timeout:g} s"
            )
        if name == "SQLITE_FULL":
            return InsufficientStorage(f"the file system of {path} is full")
        if name.startswith("SQLITE_READONLY"):
            return StorageUnwritable(f"the database {path} cannot be written ({exc})")
        if name.startswith("SQLITE_CANTOPEN"):
            if self.sqlite_path is not None and not self.sqlite_path.exists():
                return DatabaseMissing(f"the database file {path} does not exist")
            return StorageUnwritable(f"the database {path} cannot be opened ({exc})")
        if name.startswith("SQLITE_IOERR"):
            free = self.free_bytes()
            if free is not None and free < _NEARLY_FULL:
                return InsufficientStorage(f"the file system of {path} is full ({exc})")
            return StorageUnwritable(f"the database {path} cannot be written ({exc})")
        return None


def _sqlite_file(url: str) -> Path | None:
    """The file of an SQLite URL (None: in memory or an URI filename)."""
    u = make_url(url)
    if not u.database or u.database == ":memory:" or u.database.startswith("file:"):
        return None
    if u.query:
        return None  # options in the URL: keep SQLAlchemy's own connect
    return Path(u.database).resolve()


def _install_sqlite_hooks(db: Database) -> None:
    busy_ms = round(db.busy_timeout * 1000)

    @event.listens_for(db.engine, "connect")
    def _on_connect(dbapi_conn: Any, _rec: Any) -> None:
        dbapi_conn.isolation_level = None  # we emit BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute(f"PRAGMA busy_timeout={busy_ms}")
        cur.close()

    @event.listens_for(db.engine, "begin")
    def _on_begin(conn: Any) -> None:
        immediate = conn.get_execution_options().get("jawqc_write", False)
        if immediate:
            db.check_file()
        conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")

    @event.listens_for(db.engine, "commit")
    def _on_commit(_conn: Any) -> None:
        db.check_file()  # the last moment before a write is acknowledged
