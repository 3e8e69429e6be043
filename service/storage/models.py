"""ORM rows (SQLAlchemy 2 ``Mapped``). Kept apart from the pydantic schemas in service/schemas.

Tables: api_keys, parts, designs, tolerance_classes, scans, inspections, jobs,
rate_limit_buckets, webhooks, webhook_deliveries, webhook_attempts, stations,
design_syntheses.
Tolerance classes and scans are immutable; an inspection changes state only
together with its job row, in one transaction (service/jobs/queue.py).
"""

from __future__ import annotations

import datetime as dt
from typing import Any

from sqlalchemy import (
    JSON,
    BigInteger,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    TypeDecorator,
    UniqueConstraint,
    text,
)
from sqlalchemy.engine import Dialect
from sqlalchemy.orm import Mapped, mapped_column, relationship

from service.storage.db import Base

__all__ = [
    "ApiKey",
    "BatchItemRow",
    "BatchRow",
    "CharacteristicRow",
    "DesignRow",
    "DesignSynthesisRow",
    "InspectionRow",
    "JobRow",
    "PartRow",
    "RateBucketRow",
    "ScanRow",
    "StationRow",
    "ToleranceClassRow",
    "UTCDateTime",
    "WebhookAttemptRow",
    "WebhookDeliveryRow",
    "WebhookRow",
    "utcnow",
]


def utcnow() -> dt.datetime:
    """Aware UTC now (microsecond resolution)."""
    return dt.datetime.now(dt.UTC)


class UTCDateTime(TypeDecorator[dt.datetime]):
    """Timestamps stored as UTC and always returned timezone-aware."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_bind_param(self, value: dt.datetime | None, dialect: Dialect) -> dt.datetime | None:
        if value is None:
            return None
        if value.tzinfo is None:
            raise ValueError("naive datetime")
        value = value.astimezone(dt.UTC)
        return value.replace(tzinfo=None) if dialect.name == "sqlite" else value

    def process_result_value(
        self, value: dt.datetime | None, dialect: Dialect
    ) -> dt.datetime | None:
        if value is None:
            return None
        return value.replace(tzinfo=dt.UTC) if value.tzinfo is None else value.astimezone(dt.UTC)


class ApiKey(Base):
    __tablename__ = "api_keys"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    prefix: Mapped[str] = mapped_column(String(16), unique=True)
    key_hash: Mapped[str] = mapped_column(String(64))
    role: Mapped[str] = mapped_column(String(16))
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    revoked_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    #: the station an operator key is bound to (its uploads are that station's); None: free
    station_id: Mapped[str | None] = mapped_column(
        ForeignKey("stations.id"), nullable=True, default=None
    )
    station: Mapped[StationRow | None] = relationship(lazy="joined")


class StationRow(Base):
    """A scanning station: what an upload's ``station`` names, and its scanner's properties."""

    __tablename__ = "stations"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    #: the scanner's stated accuracy (1 sigma), mm; overrides the class's for this station
    sigma: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: multi-view registration error (1 sigma), mm
    registration_error: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: the calibrated fixture frame {scan_from_jaw, u_translation_mm, u_rotation_deg} or None
    fixture: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class PartRow(Base):
    __tablename__ = "parts"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)


class DesignRow(Base):
    __tablename__ = "designs"
    __table_args__ = (UniqueConstraint("part_id", "digest", name="uq_designs_part_digest"),)
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    part_id: Mapped[str] = mapped_column(ForeignKey("parts.id"), index=True)
    name: Mapped[str] = mapped_column(String(200))
    digest: Mapped[str] = mapped_column(String(64))
    document: Mapped[dict[str, Any]] = mapped_column(JSON)
    admissible: Mapped[bool] = mapped_column(Boolean)
    failures: Mapped[list[str]] = mapped_column(JSON)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)


class ToleranceClassRow(Base):
    __tablename__ = "tolerance_classes"
    __table_args__ = (
        # one current (not superseded) revision per design and parameter set (migration
        # 20261221_class_supersession); superseded revisions are kept, immutable
        Index(
            "uq_tolerance_classes_current_params",
            "design_id",
            "t_vertex",
            "t_profile",
            "scanner_sigma",
            unique=True,
            sqlite_where=text("superseded_by IS NULL"),
            postgresql_where=text("superseded_by IS NULL"),
        ),
    )
    revision: Mapped[str] = mapped_column(String(64), primary_key=True)
    design_id: Mapped[str] = mapped_column(ForeignKey("designs.id"), index=True)
    t_vertex: Mapped[float] = mapped_column(Float)
    t_profile: Mapped[float] = mapped_column(Float)
    scanner_sigma: Mapped[float] = mapped_column(Float)
    lambda_max: Mapped[float | None] = mapped_column(Float, nullable=True)
    binding: Mapped[str | None] = mapped_column(String(64), nullable=True)
    document: Mapped[dict[str, Any]] = mapped_column(JSON)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)
    #: the revision that replaces this one (a later mechanics version computed another class
    #: for the same design and parameters; service.class_verify), and when
    superseded_by: Mapped[str | None] = mapped_column(String(64), nullable=True, index=True)
    superseded_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    #: core.mechanics.MECHANICS_VERSION that last re-checked this revision, and when
    verified_mechanics: Mapped[str | None] = mapped_column(String(64), nullable=True)
    verified_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class ScanRow(Base):
    __tablename__ = "scans"
    sha256: Mapped[str] = mapped_column(String(64), primary_key=True)
    size: Mapped[int] = mapped_column(BigInteger)
    format: Mapped[str] = mapped_column(String(8))
    n_points: Mapped[int] = mapped_column(BigInteger)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class InspectionRow(Base):
    __tablename__ = "inspections"
    __table_args__ = (
        Index("ix_inspections_created", "created_at", "id"),
        Index("ix_inspections_serial", "serial"),
        Index("ix_inspections_station", "station"),
        Index("ix_inspections_lot", "lot"),
        Index("ix_inspections_class_created", "class_revision", "created_at"),
    )
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    class_revision: Mapped[str] = mapped_column(
        ForeignKey("tolerance_classes.revision"), index=True
    )
    side: Mapped[str] = mapped_column(String(8))
    serial: Mapped[str | None] = mapped_column(String(200), nullable=True)
    station: Mapped[str | None] = mapped_column(String(200), nullable=True)
    operator: Mapped[str | None] = mapped_column(String(200), nullable=True)
    lot: Mapped[str | None] = mapped_column(String(200), nullable=True)
    scan_sha256: Mapped[str] = mapped_column(ForeignKey("scans.sha256"), index=True)
    filename: Mapped[str | None] = mapped_column(String(255), nullable=True)
    #: one scan of a multi-scan file (E57), None: all merged (migration 20261221_scan_index)
    scan_index: Mapped[int | None] = mapped_column(Integer, nullable=True)
    #: datum | best-fit | fixture as requested, None: datum (migration 20261221_alignment)
    alignment: Mapped[str | None] = mapped_column(String(16), nullable=True)
    state: Mapped[str] = mapped_column(String(16), index=True)
    verdict: Mapped[str | None] = mapped_column(String(16), nullable=True, index=True)
    result: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    overlay: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True, deferred=True)
    problem: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    idempotency_key: Mapped[str | None] = mapped_column(String(255), unique=True, nullable=True)
    fingerprint: Mapped[str] = mapped_column(String(64))
    synchronous: Mapped[bool] = mapped_column(Boolean)
    api_key_id: Mapped[str | None] = mapped_column(ForeignKey("api_keys.id"), nullable=True)
    fit_seconds: Mapped[float | None] = mapped_column(Float, nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    completed_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class JobRow(Base):
    __tablename__ = "jobs"
    __table_args__ = (Index("ix_jobs_state_created", "state", "created_at"),)
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    inspection_id: Mapped[str | None] = mapped_column(
        ForeignKey("inspections.id"), nullable=True, unique=True
    )
    state: Mapped[str] = mapped_column(String(16))
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    stage: Mapped[str] = mapped_column(String(64), default="queued")
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    lease_token: Mapped[str | None] = mapped_column(String(36), nullable=True)
    lease_expires_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    started_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    finished_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class CharacteristicRow(Base):
    """One judged characteristic of a completed inspection (the result's ``characteristics``,
    docs/formats.md), written in the transaction that records the result; SPC reads these.

    ``method`` names the definition the value was measured by (``lambda/fit-1``, …;
    :data:`service.reports.context.DEFAULT_METHODS`): series never mix methods.
    """

    __tablename__ = "characteristics"
    __table_args__ = (Index("ix_characteristics_name_method", "name", "method"),)
    inspection_id: Mapped[str] = mapped_column(ForeignKey("inspections.id"), primary_key=True)
    position: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(100))
    kind: Mapped[str] = mapped_column(String(32))
    feature: Mapped[str] = mapped_column(String(100))
    method: Mapped[str] = mapped_column(String(64))
    value: Mapped[float | None] = mapped_column(Float, nullable=True)
    lower: Mapped[float | None] = mapped_column(Float, nullable=True)
    upper: Mapped[float | None] = mapped_column(Float, nullable=True)
    u: Mapped[float | None] = mapped_column(Float, nullable=True)  # expanded U, k = 2
    decision: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str] = mapped_column(Text, default="")


class BatchRow(Base):
    """A batch of scans sent in one request (``POST /v1/batches``); its items are ordinary
    inspections. ``state``: ``accepting`` while its items are being created, then
    ``accepted``; whether it is running or completed is read from its items' inspections."""

    __tablename__ = "batches"
    __table_args__ = (Index("ix_batches_created", "created_at", "id"),)
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    class_revision: Mapped[str] = mapped_column(
        ForeignKey("tolerance_classes.revision"), index=True
    )
    state: Mapped[str] = mapped_column(String(16))
    n_items: Mapped[int] = mapped_column(Integer)
    source: Mapped[str] = mapped_column(String(16))  # "multipart" or "archive"
    idempotency_key: Mapped[str | None] = mapped_column(String(255), unique=True, nullable=True)
    fingerprint: Mapped[str] = mapped_column(String(64))
    api_key_id: Mapped[str | None] = mapped_column(ForeignKey("api_keys.id"), nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    accepted_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    #: when its last item finished and ``batch.completed`` was enqueued (service/batch_events.py)
    completed_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class BatchItemRow(Base):
    """One manifest row of a batch: the scan's name and metadata, then its inspection, or the
    problem that kept the scan from being accepted (an unreadable file)."""

    __tablename__ = "batch_items"
    batch_id: Mapped[str] = mapped_column(ForeignKey("batches.id"), primary_key=True)
    position: Mapped[int] = mapped_column(Integer, primary_key=True)
    file: Mapped[str] = mapped_column(String(255))
    side: Mapped[str] = mapped_column(String(8))
    serial: Mapped[str] = mapped_column(String(200))
    station: Mapped[str | None] = mapped_column(String(200), nullable=True)
    operator: Mapped[str | None] = mapped_column(String(200), nullable=True)
    lot: Mapped[str | None] = mapped_column(String(200), nullable=True)
    inspection_id: Mapped[str | None] = mapped_column(
        ForeignKey("inspections.id"), nullable=True, index=True
    )
    problem: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)


class RateBucketRow(Base):
    """A shared token bucket of the rate limiter (service/ratelimit.py); no row = a full bucket.

    Times are Unix seconds of the server clocks; ``full_at`` is when the bucket will be full
    again, so rows past it can be deleted without changing any answer.
    """

    __tablename__ = "rate_limit_buckets"
    bucket: Mapped[str] = mapped_column(String(200), primary_key=True)
    tokens: Mapped[float] = mapped_column(Float)
    taken: Mapped[float] = mapped_column(Float)  # by the last take (returned by it)
    updated_at: Mapped[float] = mapped_column(Float)
    full_at: Mapped[float] = mapped_column(Float, index=True)


# --- webhooks (service/webhooks) ---------------------------------------------------------------


class WebhookRow(Base):
    """A registered MES endpoint: where events of the listed types are pushed, signed with
    ``secret`` (the raw key bytes, base64; the API shows it once as ``whsec_<base64>``)."""

    __tablename__ = "webhooks"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    url: Mapped[str] = mapped_column(String(2000))
    events: Mapped[list[str]] = mapped_column(JSON)
    description: Mapped[str] = mapped_column(Text, default="")
    secret: Mapped[str] = mapped_column(String(128))
    enabled: Mapped[bool] = mapped_column(Boolean, default=True)
    disabled_reason: Mapped[str | None] = mapped_column(Text, nullable=True)
    disabled_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)


class WebhookDeliveryRow(Base):
    """One event for one endpoint, written in the transaction of the event itself.

    ``id`` is the ``webhook-id`` header (``msg_<32 hex>``), the same on every attempt, so a
    receiver de-duplicates by it. ``payload`` holds the exact body bytes that are signed.
    ``state``: ``pending -> delivered | failed``; a sender claims a due pending row with a
    lease (``lease_token``, ``lease_expires_at``) as job rows are claimed. ``scheduled_at`` is
    when the current series of attempts began (the event, or a redelivery): retries stop
    once the next one would fall after ``scheduled_at`` plus the retry horizon.
    """

    __tablename__ = "webhook_deliveries"
    __table_args__ = (
        Index("ix_webhook_deliveries_due", "state", "next_attempt_at"),
        Index("ix_webhook_deliveries_webhook_created", "webhook_id", "created_at", "id"),
    )
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    webhook_id: Mapped[str] = mapped_column(ForeignKey("webhooks.id"))
    event_type: Mapped[str] = mapped_column(String(64))
    payload: Mapped[str] = mapped_column(Text)
    state: Mapped[str] = mapped_column(String(16))
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    next_attempt_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    lease_token: Mapped[str | None] = mapped_column(String(36), nullable=True)
    lease_expires_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
    last_status_code: Mapped[int | None] = mapped_column(Integer, nullable=True)
    last_error: Mapped[str | None] = mapped_column(Text, nullable=True)
    scheduled_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    updated_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow)
    delivered_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)


class WebhookAttemptRow(Base):
    """One HTTP attempt of a delivery: when, to which checked address, what came back."""

    __tablename__ = "webhook_attempts"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    delivery_id: Mapped[str] = mapped_column(ForeignKey("webhook_deliveries.id"), index=True)
    number: Mapped[int] = mapped_column(Integer)
    started_at: Mapped[dt.datetime] = mapped_column(UTCDateTime())
    duration_ms: Mapped[float] = mapped_column(Float)
    address: Mapped[str | None] = mapped_column(String(64), nullable=True)
    status_code: Mapped[int | None] = mapped_column(Integer, nullable=True)
    error: Mapped[str | None] = mapped_column(Text, nullable=True)
    response_excerpt: Mapped[str | None] = mapped_column(Text, nullable=True)


class DesignSynthesisRow(Base):
    """A J_max synthesis request (issue 15): the part document, and, once it ran, the synthesis
    document (``SynthesisResult.to_dict()``) or the problem. Large parts run as a job
    (``job_id``, kind ``design-synthesis``); ``design_id`` is the stored design when ``store``."""

    __tablename__ = "design_syntheses"
    id: Mapped[str] = mapped_column(String(36), primary_key=True)
    part_id: Mapped[str] = mapped_column(ForeignKey("parts.id"), index=True)
    name: Mapped[str] = mapped_column(String(200))
    part_document: Mapped[dict[str, Any]] = mapped_column(JSON)
    store: Mapped[bool] = mapped_column(Boolean)
    state: Mapped[str] = mapped_column(String(16))
    job_id: Mapped[str | None] = mapped_column(ForeignKey("jobs.id"), nullable=True, unique=True)
    result: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    problem: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    design_id: Mapped[str | None] = mapped_column(ForeignKey("designs.id"), nullable=True)
    created_at: Mapped[dt.datetime] = mapped_column(UTCDateTime(), default=utcnow, index=True)
    completed_at: Mapped[dt.datetime | None] = mapped_column(UTCDateTime(), nullable=True)
