"""Storage without HTTP: migrations, keyword-only repo functions, job leases, blobs.

Runs on SQLite and, when it answers, on the real PostgreSQL (own schema per test).
"""

from __future__ import annotations

import datetime as dt
import time
from pathlib import Path
from typing import Any

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import update

from service.jobs import queue
from service.storage import repo
from service.storage.blobs import BlobStore
from service.storage.db import Base, Database
from service.storage.migrate import upgrade
from service.storage.models import JobRow, utcnow


@pytest.fixture
def db(settings_factory: Any) -> Any:
    s = settings_factory()
    database = Database(s.effective_database_url, schema=s.database_schema)
    upgrade(database)
    upgrade(database)  # idempotent
    yield database
    database.dispose()


def test_migrations_match_models(db: Database) -> None:
    """The Alembic head creates exactly the tables/columns/indexes the ORM declares."""
    with db.engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
    assert diff == []


def test_api_key_is_hashed_and_revocable(db: Database) -> None:
    with db.transaction() as s:
        row, key = repo.create_api_key(session=s, name="station 1", role="operator")
        assert key not in (row.key_hash, row.prefix) and key.startswith("jawqc_")
    with db.session() as s:
        assert repo.authenticate(session=s, key=key).id == row.id  # type: ignore[union-attr]
        assert repo.authenticate(session=s, key=key + "x") is None
        assert repo.authenticate(session=s, key="not-a-key") is None
    with db.transaction() as s:
        repo.revoke_api_key(session=s, key_id=row.id)
    with db.session() as s:
        assert repo.authenticate(session=s, key=key) is None


def test_cursor_pagination_visits_every_row_once(db: Database) -> None:
    with db.transaction() as s:
        ids = {repo.create_part(session=s, name=f"p{i:02d}").id for i in range(23)}
    seen: list[str] = []
    cursor = None
    while True:
        with db.session() as s:
            page = repo.list_parts(session=s, cursor=cursor, limit=5)
        assert page.count == 23
        seen += [p.id for p in page.items]
        cursor = page.next_cursor
        if cursor is None:
            break
    assert len(seen) == 23 and set(seen) == ids
    with pytest.raises(repo.InvalidCursor), db.session() as s:
        repo.list_parts(session=s, cursor="garbage!", limit=5)


def _job(db: Database) -> str:
    with db.transaction() as s:
        return queue.create_job(session=s, kind="inspection", inspection_id=None).id


def test_claim_is_exclusive_and_expired_lease_resumes(db: Database) -> None:
    job_id = _job(db)
    first = queue.claim_next(db=db, lease_seconds=60, max_attempts=3)
    assert first is not None and first.job_id == job_id and first.attempt == 1
    assert queue.claim_next(db=db, lease_seconds=60, max_attempts=3) is None  # leased
    # the holder dies: its lease expires, another worker resumes the job
    with db.transaction() as s:
        s.execute(update(JobRow).values(lease_expires_at=utcnow() - dt.timedelta(seconds=1)))
    second = queue.claim_next(db=db, lease_seconds=60, max_attempts=3)
    assert second is not None and second.job_id == job_id and second.attempt == 2
    # the old holder can neither report nor finish any more
    assert not queue.report_progress(
        db=db, job_id=job_id, token=first.token, progress=0.5, stage="x"
    )
    with db.transaction() as s:
        assert not queue.finish_job(session=s, job_id=job_id, token=first.token, state="succeeded")
        assert queue.finish_job(session=s, job_id=job_id, token=second.token, state="succeeded")
    with db.session() as s:
        row = s.get(JobRow, job_id)
        assert row is not None and row.state == "succeeded" and row.progress == 1.0
        assert queue.queue_depth(session=s) == {"queued": 0, "running": 0}


def test_heartbeat_keeps_lease_and_attempts_are_capped(db: Database) -> None:
    job_id = _job(db)
    claim = queue.claim_next(db=db, lease_seconds=0.5, max_attempts=1)
    assert claim is not None
    queue.heartbeat(db=db, leases={job_id: claim.token}, lease_seconds=60)
    time.sleep(0.6)
    assert queue.claim_next(db=db, lease_seconds=60, max_attempts=1) is None  # renewed
    with db.transaction() as s:
        s.execute(update(JobRow).values(lease_expires_at=utcnow() - dt.timedelta(seconds=1)))
    assert queue.claim_next(db=db, lease_seconds=60, max_attempts=1) is None  # attempts used up
    with db.session() as s:
        assert [j.id for j in queue.exhausted_jobs(session=s, max_attempts=1)] == [job_id]


def test_blobs_are_content_addressed_and_never_user_paths(tmp_path: Path) -> None:
    store = BlobStore(tmp_path)
    store.ensure()
    a = store.write_temp(b"ply\nformat ascii 1.0\n")
    path, created = store.commit(a)
    assert created and path.read_bytes() == b"ply\nformat ascii 1.0\n"
    assert path.relative_to(store.scans).parts == (a.sha256[:2], a.sha256[2:4], a.sha256)
    b = store.write_temp(b"ply\nformat ascii 1.0\n")
    assert store.commit(b) == (path, False) and not b.path.exists()
    assert store.temp_files() == []
    with pytest.raises(ValueError):
        store.path_for("../../etc/passwd")
