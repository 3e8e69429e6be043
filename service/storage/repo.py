"""Data access: keyword-only functions taking ``*, session`` (no HTTP, no core maths).

Callers own the transaction (``Database.transaction()`` or the request session);
these functions only add, flush and query. List functions page with an opaque
cursor over ``(created_at, key)`` in descending order, stable under inserts.
"""

from __future__ import annotations

import base64
import datetime as dt
import json
import uuid
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from sqlalchemy import (
    ColumnElement,
    Select,
    and_,
    bindparam,
    delete,
    func,
    or_,
    select,
    update,
)
from sqlalchemy.orm import InstrumentedAttribute, Session, defer

from core.mechanics import MECHANICS_VERSION
from service.auth import generate_key, key_prefix, verify_key
from service.storage.models import (
    ApiKey,
    BatchItemRow,
    BatchRow,
    CharacteristicRow,
    DesignRow,
    DesignSynthesisRow,
    InspectionRow,
    JobRow,
    PartRow,
    ScanRow,
    StationRow,
    ToleranceClassRow,
    WebhookAttemptRow,
    WebhookDeliveryRow,
    WebhookRow,
    utcnow,
)

__all__ = [
    "BatchItemState",
    "InvalidCursor",
    "Page",
    "ReportRows",
    "SpcFilter",
    "add_characteristics",
    "add_inspection",
    "add_scan",
    "add_webhook_delivery",
    "authenticate",
    "batch_item_states",
    "batch_items",
    "batch_of_inspection",
    "characteristics_for",
    "claim_webhook_delivery",
    "class_revisions_of_design",
    "count_api_keys",
    "create_api_key",
    "create_batch",
    "create_design",
    "create_part",
    "create_station",
    "create_webhook",
    "delete_webhook",
    "disable_webhook",
    "due_webhook_deliveries",
    "find_batch_by_key",
    "find_class_by_params",
    "find_design_by_digest",
    "find_inspection_by_key",
    "get_batch",
    "get_class",
    "get_design",
    "get_inspection",
    "get_job",
    "get_part",
    "get_part_by_name",
    "get_scan",
    "get_station",
    "get_station_by_name",
    "get_webhook",
    "get_webhook_delivery",
    "inspections_by_id",
    "job_for_inspection",
    "jobs_for_inspections",
    "list_api_keys",
    "list_batches",
    "list_classes",
    "list_designs",
    "list_inspections",
    "list_jobs",
    "list_parts",
    "list_stations",
    "list_webhook_deliveries",
    "list_webhooks",
    "lock_batch",
    "mark_batch_accepted",
    "new_id",
    "record_webhook_attempt",
    "report_rows",
    "reschedule_webhook_delivery",
    "revoke_api_key",
    "scans_by_digest",
    "settle_batch_item",
    "spc_inspections",
    "spc_values",
    "station_of_key",
    "store_class",
    "synthesis_for_job",
    "update_station",
    "webhook_attempts",
    "webhooks_for_event",
]

T = TypeVar("T")


def new_id() -> str:
    return str(uuid.uuid4())


class InvalidCursor(ValueError):
    """The cursor string was not produced by this service."""


@dataclass(slots=True)
class Page(Generic[T]):
    items: list[T]
    count: int
    next_cursor: str | None


def _encode_cursor(t: dt.datetime, key: str) -> str:
    raw = json.dumps({"t": t.isoformat(), "k": key}, separators=(",", ":")).encode()
    return base64.urlsafe_b64encode(raw).decode().rstrip("=")


def _decode_cursor(cursor: str) -> tuple[dt.datetime, str]:
    try:
        raw = base64.urlsafe_b64decode(cursor + "=" * (-len(cursor) % 4))
        doc = json.loads(raw)
        t = dt.datetime.fromisoformat(doc["t"])
        key = str(doc["k"])
    except (ValueError, KeyError, TypeError) as exc:
        raise InvalidCursor("cursor is not valid") from exc
    if t.tzinfo is None:
        raise InvalidCursor("cursor is not valid")
    return t, key


def _paginate(
    session: Session,
    stmt: Select[Any],
    created: InstrumentedAttribute[dt.datetime],
    key: InstrumentedAttribute[str],
    cursor: str | None,
    limit: int,
) -> Page[Any]:
    count = session.scalar(select(func.count()).select_from(stmt.order_by(None).subquery())) or 0
    if cursor:
        t, k = _decode_cursor(cursor)
        stmt = stmt.where(or_(created < t, and_(created == t, key < k)))
    rows = list(session.scalars(stmt.order_by(created.desc(), key.desc()).limit(limit + 1)))
    nxt = None
    if len(rows) > limit:
        rows = rows[:limit]
        last = rows[-1]
        nxt = _encode_cursor(getattr(last, created.key), getattr(last, key.key))
    return Page(rows, int(count), nxt)


# --- API keys -----------------------------------------------------------------------------


def create_api_key(
    *, session: Session, name: str, role: str, station_id: str | None = None
) -> tuple[ApiKey, str]:
    """A new key row (bound to ``station_id`` when given); returns (row, plaintext key). The
    plaintext is never stored."""
    key, prefix, digest = generate_key()
    row = ApiKey(
        id=new_id(),
        name=name,
        prefix=prefix,
        key_hash=digest,
        role=role,
        created_at=utcnow(),
        station_id=station_id,
    )
    session.add(row)
    session.flush()
    return row, key


def authenticate(*, session: Session, key: str) -> ApiKey | None:
    """The live key row matching a presented key, else None."""
    prefix = key_prefix(key)
    if prefix is None:
        return None
    row = session.scalar(select(ApiKey).where(ApiKey.prefix == prefix))
    if row is None or row.revoked_at is not None or not verify_key(key, row.key_hash):
        return None
    return row


def count_api_keys(*, session: Session) -> int:
    return int(session.scalar(select(func.count()).select_from(ApiKey)) or 0)


def list_api_keys(*, session: Session, cursor: str | None = None, limit: int = 50) -> Page[ApiKey]:
    return _paginate(session, select(ApiKey), ApiKey.created_at, ApiKey.id, cursor, limit)


def revoke_api_key(*, session: Session, key_id: str) -> ApiKey | None:
    row = session.get(ApiKey, key_id)
    if row is not None and row.revoked_at is None:
        row.revoked_at = utcnow()
        session.flush()
    return row


# --- parts ----------------------------------------------------------------------------------


def create_part(*, session: Session, name: str, description: str = "") -> PartRow:
    row = PartRow(id=new_id(), name=name, description=description, created_at=utcnow())
    session.add(row)
    session.flush()
    return row


def get_part(*, session: Session, part_id: str) -> PartRow | None:
    return session.get(PartRow, part_id)


def get_part_by_name(*, session: Session, name: str) -> PartRow | None:
    return session.scalar(select(PartRow).where(PartRow.name == name))


def list_parts(*, session: Session, cursor: str | None = None, limit: int = 50) -> Page[PartRow]:
    return _paginate(session, select(PartRow), PartRow.created_at, PartRow.id, cursor, limit)


# --- designs --------------------------------------------------------------------------------


def create_design(
    *,
    session: Session,
    part_id: str,
    name: str,
    digest: str,
    document: dict[str, Any],
    admissible: bool,
    failures: Sequence[str],
) -> DesignRow:
    row = DesignRow(
        id=new_id(),
        part_id=part_id,
        name=name,
        digest=digest,
        document=document,
        admissible=admissible,
        failures=list(failures),
        created_at=utcnow(),
    )
    session.add(row)
    session.flush()
    return row


def get_design(*, session: Session, design_id: str) -> DesignRow | None:
    return session.get(DesignRow, design_id)


def find_design_by_digest(*, session: Session, part_id: str, digest: str) -> DesignRow | None:
    return session.scalar(
        select(DesignRow).where(DesignRow.part_id == part_id, DesignRow.digest == digest)
    )


def list_designs(
    *, session: Session, part_id: str | None = None, cursor: str | None = None, limit: int = 50
) -> Page[DesignRow]:
    stmt = select(DesignRow)
    if part_id is not None:
        stmt = stmt.where(DesignRow.part_id == part_id)
    return _paginate(session, stmt, DesignRow.created_at, DesignRow.id, cursor, limit)


# --- tolerance classes -----------------------------------------------------------------------


def store_class(
    *,
    session: Session,
    design_id: str,
    revision: str,
    t_vertex: float,
    t_profile: float,
    scanner_sigma: float,
    lambda_max: float | None,
    binding: str | None,
    document: dict[str, Any],
) -> ToleranceClassRow:
    row = ToleranceClassRow(
        revision=revision,
        design_id=design_id,
        t_vertex=t_vertex,
        t_profile=t_profile,
        scanner_sigma=scanner_sigma,
        lambda_max=lambda_max,
        binding=binding,
        document=document,
        created_at=utcnow(),
        verified_mechanics=MECHANICS_VERSION,  # computed by the running mechanics
        verified_at=utcnow(),
    )
    session.add(row)
    session.flush()
    return row


def get_class(*, session: Session, revision: str) -> ToleranceClassRow | None:
    return session.get(ToleranceClassRow, revision)


def find_class_by_params(
    *, session: Session, design_id: str, t_vertex: float, t_profile: float, scanner_sigma: float
) -> ToleranceClassRow | None:
    return session.scalar(
        select(ToleranceClassRow).where(
            ToleranceClassRow.design_id == design_id,
            ToleranceClassRow.t_vertex == t_vertex,
            ToleranceClassRow.t_profile == t_profile,
            ToleranceClassRow.scanner_sigma == scanner_sigma,
            ToleranceClassRow.superseded_by.is_(None),  # the current revision only
        )
    )


def classes_to_verify(*, session: Session, version: str) -> list[str]:
    """Current revisions not yet re-checked by mechanics ``version`` (oldest first)."""
    return list(
        session.scalars(
            select(ToleranceClassRow.revision)
            .where(
                ToleranceClassRow.superseded_by.is_(None),
                or_(
                    ToleranceClassRow.verified_mechanics.is_(None),
                    ToleranceClassRow.verified_mechanics != version,
                ),
            )
            .order_by(ToleranceClassRow.created_at, ToleranceClassRow.revision)
        )
    )


def forget_class_verification(*, session: Session) -> int:
    """Mark every current revision unverified (``jawqc classes verify --all``); returns count."""
    res = session.execute(
        update(ToleranceClassRow)
        .where(ToleranceClassRow.superseded_by.is_(None))
        .values(verified_mechanics=None, verified_at=None)
    )
    return int(res.rowcount or 0)  # type: ignore[attr-defined]


def lock_class(*, session: Session, revision: str) -> ToleranceClassRow | None:
    """The class row, locked for update (PostgreSQL; SQLite serialises writers anyway)."""
    return session.scalar(
        select(ToleranceClassRow).where(ToleranceClassRow.revision == revision).with_for_update()
    )


def inspections_judged_against(
    *, session: Session, revision: str
) -> list[tuple[str, str | None, str, str | None, dt.datetime]]:
    """(id, serial, side, verdict, created_at) of every inspection of a class revision."""
    rows = session.execute(
        select(
            InspectionRow.id,
            InspectionRow.serial,
            InspectionRow.side,
            InspectionRow.verdict,
            InspectionRow.created_at,
        )
        .where(InspectionRow.class_revision == revision)
        .order_by(InspectionRow.created_at, InspectionRow.id)
    )
    return [(r[0], r[1], r[2], r[3], r[4]) for r in rows]


def list_classes(
    *,
    session: Session,
    design_id: str | None = None,
    part_id: str | None = None,
    cursor: str | None = None,
    limit: int = 50,
) -> Page[ToleranceClassRow]:
    stmt = select(ToleranceClassRow)
    if design_id is not None:
        stmt = stmt.where(ToleranceClassRow.design_id == design_id)
    if part_id is not None:
        stmt = stmt.join(DesignRow, DesignRow.id == ToleranceClassRow.design_id).where(
            DesignRow.part_id == part_id
        )
    return _paginate(
        session, stmt, ToleranceClassRow.created_at, ToleranceClassRow.revision, cursor, limit
    )


# --- scans and inspections ------------------------------------------------------------------


def get_scan(*, session: Session, sha256: str) -> ScanRow | None:
    return session.get(ScanRow, sha256)


def add_scan(*, session: Session, sha256: str, size: int, fmt: str, n_points: int) -> ScanRow:
    """The scan row for a digest (created when new; identical content shares one row)."""
    row = session.get(ScanRow, sha256)
    if row is None:
        row = ScanRow(sha256=sha256, size=size, format=fmt, n_points=n_points, created_at=utcnow())
        session.add(row)
        session.flush()
    return row


def scans_by_digest(*, session: Session, sha256s: Collection[str]) -> dict[str, ScanRow]:
    """The scan rows of these digests, by digest (unknown digests are absent)."""
    if not sha256s:
        return {}
    rows = session.scalars(select(ScanRow).where(ScanRow.sha256.in_(set(sha256s))))
    return {r.sha256: r for r in rows}


def add_inspection(
    *,
    session: Session,
    inspection_id: str,
    class_revision: str,
    side: str,
    serial: str | None,
    station: str | None,
    operator: str | None,
    scan_sha256: str,
    filename: str | None,
    state: str,
    idempotency_key: str | None,
    fingerprint: str,
    synchronous: bool,
    api_key_id: str | None,
    lot: str | None = None,
    scan_index: int | None = None,
    alignment: str | None = None,
) -> InspectionRow:
    """A new inspection row (its scan row must exist; its job row is the caller's next step)."""
    now = utcnow()
    row = InspectionRow(
        id=inspection_id,
        class_revision=class_revision,
        side=side,
        serial=serial,
        station=station,
        operator=operator,
        lot=lot,
        scan_sha256=scan_sha256,
        filename=filename,
        scan_index=scan_index,
        alignment=alignment,
        state=state,
        idempotency_key=idempotency_key,
        fingerprint=fingerprint,
        synchronous=synchronous,
        api_key_id=api_key_id,
        created_at=now,
        updated_at=now,
    )
    session.add(row)
    session.flush()
    return row


def get_inspection(*, session: Session, inspection_id: str) -> InspectionRow | None:
    return session.get(InspectionRow, inspection_id)


#: the statement of :func:`inspection_view`, built once: building it per call (the loader
#: option, the join, its cache key) cost ~2 ms CPU of a ~0.7 ms query (docs/benchmarks.md,
#: "reading one inspection, the CPU budget")
_INSPECTION_VIEW = (
    select(InspectionRow, ScanRow, JobRow)
    .join(ScanRow, ScanRow.sha256 == InspectionRow.scan_sha256)
    .outerjoin(JobRow, JobRow.inspection_id == InspectionRow.id)
    .where(InspectionRow.id == bindparam("inspection_id"))
    .options(defer(InspectionRow.overlay))
    .limit(1)
)


def inspection_view(
    *, session: Session, inspection_id: str
) -> tuple[InspectionRow, ScanRow, JobRow | None] | None:
    """One inspection with its scan row and job row (None when it has none) in one query;
    the overlay column (the largest JSON, unused by the representation) is not loaded."""
    found = session.execute(_INSPECTION_VIEW, {"inspection_id": inspection_id}).first()
    return None if found is None else (found[0], found[1], found[2])


def find_inspection_by_key(*, session: Session, idempotency_key: str) -> InspectionRow | None:
    return session.scalar(
        select(InspectionRow).where(InspectionRow.idempotency_key == idempotency_key)
    )


def list_inspections(
    *,
    session: Session,
    class_revision: str | None = None,
    serial: str | None = None,
    station: str | None = None,
    verdict: str | None = None,
    state: str | None = None,
    created_after: dt.datetime | None = None,
    created_before: dt.datetime | None = None,
    cursor: str | None = None,
    limit: int = 50,
    lot: str | None = None,
) -> Page[InspectionRow]:
    conds: list[ColumnElement[bool]] = []
    if lot is not None:
        conds.append(InspectionRow.lot == lot)
    if class_revision is not None:
        conds.append(InspectionRow.class_revision == class_revision)
    if serial is not None:
        conds.append(InspectionRow.serial == serial)
    if station is not None:
        conds.append(InspectionRow.station == station)
    if verdict is not None:
        conds.append(InspectionRow.verdict == verdict)
    if state is not None:
        conds.append(InspectionRow.state == state)
    if created_after is not None:
        conds.append(InspectionRow.created_at >= created_after)
    if created_before is not None:
        conds.append(InspectionRow.created_at < created_before)
    stmt = select(InspectionRow).where(*conds)
    return _paginate(session, stmt, InspectionRow.created_at, InspectionRow.id, cursor, limit)


def job_for_inspection(*, session: Session, inspection_id: str) -> JobRow | None:
    return session.scalar(select(JobRow).where(JobRow.inspection_id == inspection_id))


def jobs_for_inspections(*, session: Session, inspection_ids: Collection[str]) -> dict[str, JobRow]:
    """The job row of each of these inspections, by inspection id (absent when it has none)."""
    if not inspection_ids:
        return {}
    rows = session.scalars(select(JobRow).where(JobRow.inspection_id.in_(list(inspection_ids))))
    return {r.inspection_id: r for r in rows if r.inspection_id is not None}


# --- jobs -----------------------------------------------------------------------------------


def get_job(*, session: Session, job_id: str) -> JobRow | None:
    return session.get(JobRow, job_id)


def list_jobs(*, session: Session, state: str | None = None, limit: int = 50) -> list[JobRow]:
    """The most recent jobs (newest first), optionally in one state."""
    stmt = select(JobRow).order_by(JobRow.created_at.desc()).limit(limit)
    if state is not None:
        stmt = stmt.where(JobRow.state == state)
    return list(session.scalars(stmt))


# --- per-inspection reports -----------------------------------------------------------------


@dataclass(slots=True)
class ReportRows:
    """An inspection with the class it was judged against and that class's design and part
    (the part and design names a report prints come from these records)."""

    inspection: InspectionRow
    tolerance_class: ToleranceClassRow
    design: DesignRow | None
    part: PartRow | None


def report_rows(*, session: Session, inspection_id: str) -> ReportRows | None:
    """The rows a per-inspection report needs (None when there is no such inspection)."""
    row = session.get(InspectionRow, inspection_id)
    if row is None:
        return None
    tclass = session.get(ToleranceClassRow, row.class_revision)
    if tclass is None:  # the foreign key makes this impossible; say so rather than guess
        raise LookupError(f"inspection {inspection_id} references a missing class")
    design = session.get(DesignRow, tclass.design_id)
    part = None if design is None else session.get(PartRow, design.part_id)
    return ReportRows(row, tclass, design, part)


# --- webhooks (service/webhooks) --------------------------------------------------------------


def create_webhook(
    *, session: Session, url: str, events: Sequence[str], description: str, secret: str
) -> WebhookRow:
    now = utcnow()
    row = WebhookRow(
        id=new_id(),
        url=url,
        events=list(events),
        description=description,
        secret=secret,
        enabled=True,
        created_at=now,
        updated_at=now,
    )
    session.add(row)
    session.flush()
    return row


def get_webhook(*, session: Session, webhook_id: str) -> WebhookRow | None:
    return session.get(WebhookRow, webhook_id)


def list_webhooks(
    *, session: Session, cursor: str | None = None, limit: int = 50
) -> Page[WebhookRow]:
    return _paginate(
        session, select(WebhookRow), WebhookRow.created_at, WebhookRow.id, cursor, limit
    )


def webhooks_for_event(*, session: Session, event_type: str) -> list[WebhookRow]:
    """The enabled endpoints subscribed to ``event_type`` (oldest first)."""
    rows = session.scalars(
        select(WebhookRow).where(WebhookRow.enabled.is_(True)).order_by(WebhookRow.created_at)
    )
    return [r for r in rows if event_type in r.events]


def delete_webhook(*, session: Session, webhook_id: str) -> bool:
    """Remove an endpoint with its deliveries and their attempts; False when there is none."""
    row = session.get(WebhookRow, webhook_id)
    if row is None:
        return False
    ids = select(WebhookDeliveryRow.id).where(WebhookDeliveryRow.webhook_id == webhook_id)
    session.execute(delete(WebhookAttemptRow).where(WebhookAttemptRow.delivery_id.in_(ids)))
    session.execute(delete(WebhookDeliveryRow).where(WebhookDeliveryRow.webhook_id == webhook_id))
    session.delete(row)
    session.flush()
    return True


def disable_webhook(*, session: Session, webhook_id: str, reason: str) -> int:
    """Disable an endpoint and fail its pending deliveries (they name the reason); returns
    how many deliveries were failed."""
    now = utcnow()
    session.execute(
        update(WebhookRow)
        .where(WebhookRow.id == webhook_id)
        .values(enabled=False, disabled_reason=reason, disabled_at=now, updated_at=now)
    )
    res = session.execute(
        update(WebhookDeliveryRow)
        .where(WebhookDeliveryRow.webhook_id == webhook_id, WebhookDeliveryRow.state == "pending")
        .values(
            state="failed",
            next_attempt_at=None,
            last_error=f"endpoint disabled: {reason}",
            updated_at=now,
        )
    )
    return int(res.rowcount)  # type: ignore[attr-defined]


def add_webhook_delivery(
    *,
    session: Session,
    delivery_id: str,
    webhook_id: str,
    event_type: str,
    payload: str,
    now: dt.datetime,
) -> WebhookDeliveryRow:
    """A pending delivery, due at once (the caller's transaction is the event's)."""
    row = WebhookDeliveryRow(
        id=delivery_id,
        webhook_id=webhook_id,
        event_type=event_type,
        payload=payload,
        state="pending",
        attempts=0,
        next_attempt_at=now,
        scheduled_at=now,
        created_at=now,
        updated_at=now,
    )
    session.add(row)
    session.flush()
    return row


def get_webhook_delivery(
    *, session: Session, webhook_id: str, delivery_id: str
) -> WebhookDeliveryRow | None:
    row = session.get(WebhookDeliveryRow, delivery_id)
    return row if row is not None and row.webhook_id == webhook_id else None


def list_webhook_deliveries(
    *,
    session: Session,
    webhook_id: str,
    state: str | None = None,
    cursor: str | None = None,
    limit: int = 50,
) -> Page[WebhookDeliveryRow]:
    stmt = select(WebhookDeliveryRow).where(WebhookDeliveryRow.webhook_id == webhook_id)
    if state is not None:
        stmt = stmt.where(WebhookDeliveryRow.state == state)
    return _paginate(
        session, stmt, WebhookDeliveryRow.created_at, WebhookDeliveryRow.id, cursor, limit
    )


def webhook_attempts(
    *, session: Session, delivery_ids: Collection[str]
) -> dict[str, list[WebhookAttemptRow]]:
    """The attempts of these deliveries, oldest first, by delivery id."""
    out: dict[str, list[WebhookAttemptRow]] = {d: [] for d in delivery_ids}
    if not out:
        return out
    rows = session.scalars(
        select(WebhookAttemptRow)
        .where(WebhookAttemptRow.delivery_id.in_(list(out)))
        .order_by(WebhookAttemptRow.number)
    )
    for r in rows:
        out[r.delivery_id].append(r)
    return out


def _delivery_claimable(now: dt.datetime) -> ColumnElement[bool]:
    return and_(
        WebhookDeliveryRow.state == "pending",
        WebhookDeliveryRow.next_attempt_at <= now,
        or_(
            WebhookDeliveryRow.lease_expires_at.is_(None), WebhookDeliveryRow.lease_expires_at < now
        ),
    )


def due_webhook_deliveries(*, session: Session, now: dt.datetime, limit: int) -> list[str]:
    """Ids of pending deliveries due by ``now`` whose lease (if any) expired, earliest first."""
    return list(
        session.scalars(
            select(WebhookDeliveryRow.id)
            .where(_delivery_claimable(now))
            .order_by(WebhookDeliveryRow.next_attempt_at)
            .limit(limit)
        )
    )


def claim_webhook_delivery(
    *, session: Session, delivery_id: str, token: str, now: dt.datetime, lease_until: dt.datetime
) -> bool:
    """Take the lease of a due delivery (a conditional UPDATE, as job rows are claimed in
    service/jobs/queue.py): True for exactly one of several concurrent claimers."""
    res = session.execute(
        update(WebhookDeliveryRow)
        .where(WebhookDeliveryRow.id == delivery_id, _delivery_claimable(now))
        .values(lease_token=token, lease_expires_at=lease_until)
    )
    return bool(res.rowcount == 1)  # type: ignore[attr-defined]


def record_webhook_attempt(
    *,
    session: Session,
    delivery_id: str,
    token: str,
    number: int,
    started_at: dt.datetime,
    duration_ms: float,
    address: str | None,
    status_code: int | None,
    error: str | None,
    response_excerpt: str | None,
    state: str,
    next_attempt_at: dt.datetime | None,
) -> bool:
    """Write one attempt and the delivery's new state, if this caller still holds the lease
    (``token``); releases the lease. False (and nothing written) when it does not."""
    now = utcnow()
    res = session.execute(
        update(WebhookDeliveryRow)
        .where(WebhookDeliveryRow.id == delivery_id, WebhookDeliveryRow.lease_token == token)
        .values(
            state=state,
            attempts=number,
            next_attempt_at=next_attempt_at,
            lease_token=None,
            lease_expires_at=None,
            last_status_code=status_code,
            last_error=error,
            updated_at=now,
            delivered_at=now if state == "delivered" else None,
        )
    )
    if res.rowcount != 1:  # type: ignore[attr-defined]
        return False
    session.add(
        WebhookAttemptRow(
            id=new_id(),
            delivery_id=delivery_id,
            number=number,
            started_at=started_at,
            duration_ms=duration_ms,
            address=address,
            status_code=status_code,
            error=error,
            response_excerpt=response_excerpt,
        )
    )
    session.flush()
    return True


def reschedule_webhook_delivery(*, session: Session, delivery_id: str) -> WebhookDeliveryRow | None:
    """Make a delivery pending and due now, as a new series of attempts (a redelivery): the
    retry horizon counts from now; its id (``webhook-id``) and attempt log stay."""
    row = session.get(WebhookDeliveryRow, delivery_id)
    if row is None:
        return None
    now = utcnow()
    row.state, row.next_attempt_at, row.scheduled_at, row.updated_at = "pending", now, now, now
    row.delivered_at = None
    session.flush()
    return row


# --- characteristics, batches and SPC (issue 13) --------------------------------------------


def add_characteristics(
    *, session: Session, inspection_id: str, rows: Sequence[Mapping[str, Any]]
) -> int:
    """The characteristic rows of an inspection's result (replacing any earlier ones); each
    row has the keys ``name, kind, feature, method, value, lower, upper, U, decision,
    reason`` (service.reports.context.characteristic_records). Returns the count."""
    session.execute(
        delete(CharacteristicRow).where(CharacteristicRow.inspection_id == inspection_id)
    )
    session.add_all(
        CharacteristicRow(
            inspection_id=inspection_id,
            position=i,
            name=r["name"],
            kind=r["kind"],
            feature=r["feature"],
            method=r["method"],
            value=r["value"],
            lower=r["lower"],
            upper=r["upper"],
            u=r["U"],
            decision=r["decision"],
            reason=r["reason"],
        )
        for i, r in enumerate(rows)
    )
    session.flush()
    return len(rows)


def characteristics_for(
    *, session: Session, inspection_ids: Collection[str]
) -> dict[str, list[CharacteristicRow]]:
    """The characteristic rows of these inspections, by inspection id, in result order."""
    out: dict[str, list[CharacteristicRow]] = {i: [] for i in inspection_ids}
    if not out:
        return out
    stmt = (
        select(CharacteristicRow)
        .where(CharacteristicRow.inspection_id.in_(list(out)))
        .order_by(CharacteristicRow.inspection_id, CharacteristicRow.position)
    )
    for row in session.scalars(stmt):
        out[row.inspection_id].append(row)
    return out


def create_batch(
    *,
    session: Session,
    batch_id: str,
    class_revision: str,
    source: str,
    idempotency_key: str | None,
    fingerprint: str,
    api_key_id: str | None,
    items: Sequence[Mapping[str, Any]],
) -> BatchRow:
    """A new batch (state ``accepting``) with one item row per manifest row (``file, side,
    serial, station, operator, lot``), none linked to an inspection yet."""
    now = utcnow()
    row = BatchRow(
        id=batch_id,
        class_revision=class_revision,
        state="accepting",
        n_items=len(items),
        source=source,
        idempotency_key=idempotency_key,
        fingerprint=fingerprint,
        api_key_id=api_key_id,
        created_at=now,
    )
    session.add(row)
    session.flush()
    session.add_all(
        BatchItemRow(
            batch_id=batch_id,
            position=i,
            file=it["file"],
            side=it["side"],
            serial=it["serial"],
            station=it.get("station"),
            operator=it.get("operator"),
            lot=it.get("lot"),
        )
        for i, it in enumerate(items)
    )
    session.flush()
    return row


def get_batch(*, session: Session, batch_id: str) -> BatchRow | None:
    return session.get(BatchRow, batch_id)


def find_batch_by_key(*, session: Session, idempotency_key: str) -> BatchRow | None:
    return session.scalar(select(BatchRow).where(BatchRow.idempotency_key == idempotency_key))


def batch_items(*, session: Session, batch_id: str) -> list[BatchItemRow]:
    """The items of a batch in manifest order."""
    return list(
        session.scalars(
            select(BatchItemRow)
            .where(BatchItemRow.batch_id == batch_id)
            .order_by(BatchItemRow.position)
        )
    )


def settle_batch_item(
    *,
    session: Session,
    batch_id: str,
    position: int,
    inspection_id: str | None,
    problem: dict[str, Any] | None,
) -> None:
    """Link an item to the inspection made of its scan, or record why there is none."""
    session.execute(
        update(BatchItemRow)
        .where(BatchItemRow.batch_id == batch_id, BatchItemRow.position == position)
        .values(inspection_id=inspection_id, problem=problem)
    )


def mark_batch_accepted(*, session: Session, batch_id: str) -> None:
    """Every item of the batch is settled: state ``accepted``."""
    session.execute(
        update(BatchRow)
        .where(BatchRow.id == batch_id, BatchRow.state == "accepting")
        .values(state="accepted", accepted_at=utcnow())
    )


def list_batches(
    *,
    session: Session,
    class_revision: str | None = None,
    created_after: dt.datetime | None = None,
    created_before: dt.datetime | None = None,
    cursor: str | None = None,
    limit: int = 50,
) -> Page[BatchRow]:
    conds: list[ColumnElement[bool]] = []
    if class_revision is not None:
        conds.append(BatchRow.class_revision == class_revision)
    if created_after is not None:
        conds.append(BatchRow.created_at >= created_after)
    if created_before is not None:
        conds.append(BatchRow.created_at < created_before)
    stmt = select(BatchRow).where(*conds)
    return _paginate(session, stmt, BatchRow.created_at, BatchRow.id, cursor, limit)


@dataclass(frozen=True, slots=True)
class BatchItemState:
    """One item of a batch as its summary needs it (no result documents)."""

    position: int
    inspection_id: str | None
    has_problem: bool
    state: str | None
    verdict: str | None
    progress: float | None


def batch_item_states(
    *, session: Session, batch_ids: Collection[str]
) -> dict[str, list[BatchItemState]]:
    """Per batch, each item's inspection state, verdict and job progress (one query)."""
    out: dict[str, list[BatchItemState]] = {b: [] for b in batch_ids}
    if not out:
        return out
    stmt = (
        select(
            BatchItemRow.batch_id,
            BatchItemRow.position,
            BatchItemRow.inspection_id,
            BatchItemRow.problem.is_not(None),
            InspectionRow.state,
            InspectionRow.verdict,
            JobRow.progress,
        )
        .outerjoin(InspectionRow, InspectionRow.id == BatchItemRow.inspection_id)
        .outerjoin(JobRow, JobRow.inspection_id == BatchItemRow.inspection_id)
        .where(BatchItemRow.batch_id.in_(list(out)))
        .order_by(BatchItemRow.batch_id, BatchItemRow.position)
    )
    for b, pos, insp, bad, state, verdict, progress in session.execute(stmt):
        out[b].append(BatchItemState(pos, insp, bool(bad), state, verdict, progress))
    return out


def inspections_by_id(
    *, session: Session, inspection_ids: Collection[str]
) -> dict[str, InspectionRow]:
    """The inspection rows of these ids, by id (unknown ids are absent)."""
    if not inspection_ids:
        return {}
    rows = session.scalars(select(InspectionRow).where(InspectionRow.id.in_(list(inspection_ids))))
    return {r.id: r for r in rows}


@dataclass(frozen=True, slots=True)
class SpcFilter:
    """The SPC filters (the list filters' names): times UTC, ``created_before`` exclusive."""

    created_after: dt.datetime | None = None
    created_before: dt.datetime | None = None
    station: str | None = None
    lot: str | None = None

    def conditions(self) -> list[ColumnElement[bool]]:
        conds: list[ColumnElement[bool]] = []
        if self.created_after is not None:
            conds.append(InspectionRow.created_at >= self.created_after)
        if self.created_before is not None:
            conds.append(InspectionRow.created_at < self.created_before)
        if self.station is not None:
            conds.append(InspectionRow.station == self.station)
        if self.lot is not None:
            conds.append(InspectionRow.lot == self.lot)
        return conds


def spc_inspections(
    *, session: Session, revisions: Collection[str], where: SpcFilter
) -> list[tuple[str, dt.datetime, str | None, str, str, str | None]]:
    """(id, created_at, station, class_revision, state, verdict) of the finished inspections
    of these class revisions (completed or rejected), oldest first: the yield's records."""
    stmt = (
        select(
            InspectionRow.id,
            InspectionRow.created_at,
            InspectionRow.station,
            InspectionRow.class_revision,
            InspectionRow.state,
            InspectionRow.verdict,
        )
        .where(
            InspectionRow.class_revision.in_(list(revisions)),
            InspectionRow.state.in_(("completed", "rejected")),
            *where.conditions(),
        )
        .order_by(InspectionRow.created_at, InspectionRow.id)
    )
    return [tuple(r) for r in session.connection().execute(stmt)]  # type: ignore[misc]


def spc_values(
    *, session: Session, revisions: Collection[str], where: SpcFilter
) -> Sequence[Sequence[Any]]:
    """The characteristic values of the completed inspections of these class revisions:
    ``(inspection_id, class_revision, name, kind, feature, method, value, lower, upper,
    decision)`` per row, in no particular order (the times, and so the order, come with
    :func:`spc_inspections`). Read on the Core connection without ORM row processing and
    without a sort: 100 000 rows are one indexed join and a fetch."""
    C, Insp = CharacteristicRow.__table__.c, InspectionRow.__table__.c
    stmt = (
        select(
            Insp.id,
            Insp.class_revision,
            C.name,
            C.kind,
            C.feature,
            C.method,
            C.value,
            C.lower,
            C.upper,
            C.decision,
        )
        .select_from(
            InspectionRow.__table__.join(CharacteristicRow.__table__, C.inspection_id == Insp.id)
        )
        .where(
            Insp.class_revision.in_(list(revisions)), Insp.state == "completed", *where.conditions()
        )
    )
    return session.connection().execute(stmt).all()


def class_revisions_of_design(*, session: Session, design_id: str) -> list[ToleranceClassRow]:
    """Every tolerance-class revision of a design, oldest first."""
    return list(
        session.scalars(
            select(ToleranceClassRow)
            .where(ToleranceClassRow.design_id == design_id)
            .order_by(ToleranceClassRow.created_at, ToleranceClassRow.revision)
        )
    )


# --- stations -------------------------------------------------------------------------------


def create_station(
    *,
    session: Session,
    name: str,
    description: str,
    sigma: float | None,
    registration_error: float | None,
    fixture: dict[str, Any] | None,
) -> StationRow:
    now = utcnow()
    row = StationRow(
        id=new_id(),
        name=name,
        description=description,
        sigma=sigma,
        registration_error=registration_error,
        fixture=fixture,
        created_at=now,
        updated_at=now,
    )
    session.add(row)
    session.flush()
    return row


def get_station(*, session: Session, station_id: str) -> StationRow | None:
    return session.get(StationRow, station_id)


def get_station_by_name(*, session: Session, name: str) -> StationRow | None:
    return session.scalar(select(StationRow).where(StationRow.name == name))


def list_stations(
    *, session: Session, cursor: str | None = None, limit: int = 50
) -> Page[StationRow]:
    stmt = select(StationRow)
    return _paginate(session, stmt, StationRow.created_at, StationRow.id, cursor, limit)


def update_station(
    *, session: Session, station_id: str, changes: dict[str, Any]
) -> StationRow | None:
    """Apply ``changes`` (column name -> value) to a station; None when there is none."""
    row = session.get(StationRow, station_id)
    if row is None:
        return None
    for name, value in changes.items():
        setattr(row, name, value)
    row.updated_at = utcnow()
    session.flush()
    return row


def station_of_key(*, session: Session, key_id: str) -> StationRow | None:
    """The station an API key is bound to, or None (unbound, or no such key)."""
    key = session.get(ApiKey, key_id)
    if key is None or key.station_id is None:
        return None
    return session.get(StationRow, key.station_id)


def lock_batch(*, session: Session, batch_id: str) -> BatchRow | None:
    """The batch row, locked for this transaction (``FOR UPDATE`` on PostgreSQL; an SQLite
    write transaction holds the database): whoever finishes a batch's last item serialises
    on it."""
    return session.scalar(select(BatchRow).where(BatchRow.id == batch_id).with_for_update())


def batch_of_inspection(*, session: Session, inspection_id: str) -> str | None:
    """The batch an inspection is an item of, or None."""
    return session.scalar(
        select(BatchItemRow.batch_id).where(BatchItemRow.inspection_id == inspection_id)
    )


def synthesis_for_job(*, session: Session, job_id: str) -> DesignSynthesisRow | None:
    """The design synthesis a ``design-synthesis`` job runs (issue 15), or None."""
    return session.scalar(select(DesignSynthesisRow).where(DesignSynthesisRow.job_id == job_id))
