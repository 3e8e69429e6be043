"""Engine factory and transactions.

SQLite (embedded default) runs in WAL mode with a busy timeout and
``foreign_keys=ON``. Write transactions on SQLite begin with ``BEGIN IMMEDIATE``
(so two writers queue on the busy timeout instead of failing on a read-to-write
lock upgrade); read transactions stay deferred so readers never block. On
PostgreSQL an optional schema is put on the ``search_path`` (tests use a unique
schema per run).
"""

from __future__ import annotations

import contextlib
import fcntl
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sqlalchemy import Engine, MetaData, create_engine, event, text
from sqlalchemy.orm import DeclarativeBase, Session, sessionmaker

__all__ = ["NAMING_CONVENTION", "Base", "Database"]

NAMING_CONVENTION = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


class Base(DeclarativeBase):
    """Declarative base with a constraint naming convention (stable migration names)."""

    metadata = MetaData(naming_convention=NAMING_CONVENTION)


class Database:
    """An engine plus the two session factories (read = deferred, write = immediate)."""

    def __init__(self, url: str, *, schema: str | None = None, echo: bool = False) -> None:
        self.url = url
        self.schema = schema
        self.is_sqlite = url.startswith("sqlite")
        kwargs: dict[str, Any] = {"echo": echo, "future": True}
        if self.is_sqlite:
            kwargs["connect_args"] = {"check_same_thread": False, "timeout": 30}
        else:
            kwargs["pool_pre_ping"] = True
            kwargs["pool_size"] = 10
            kwargs["max_overflow"] = 20
            if schema:
                kwargs["connect_args"] = {"options": f"-csearch_path={schema}"}
        self.engine: Engine = create_engine(url, **kwargs)
        if self.is_sqlite:
            _install_sqlite_hooks(self.engine)
        self.write_engine: Engine = self.engine.execution_options(jawqc_write=True)
        self._read = sessionmaker(self.engine, expire_on_commit=False)
        self._write = sessionmaker(self.write_engine, expire_on_commit=False)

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
        if self.is_sqlite:
            path = self.url.split("///", 1)[-1]
            if path and path != ":memory:":
                Path(path).parent.mkdir(parents=True, exist_ok=True)
        if self.schema and not self.is_sqlite:
            with self.engine.connect() as c:
                c.execute(text(f'CREATE SCHEMA IF NOT EXISTS "{self.schema}"'))
                c.commit()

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


def _install_sqlite_hooks(engine: Engine) -> None:
    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_conn: Any, _rec: Any) -> None:
        dbapi_conn.isolation_level = None  # we emit BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute("PRAGMA busy_timeout=30000")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Any) -> None:
        immediate = conn.get_execution_options().get("jawqc_write", False)
        conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")
