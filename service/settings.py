"""Service settings (pydantic-settings, environment prefix ``JAWQC_``).

Every field is documented in docs/operations.md. Settings are never built at
import time: :func:`get_settings` builds them once (cached) and FastAPI receives
them through a dependency so tests can pass their own instance to
``create_app(settings)``.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

__all__ = ["Settings", "get_settings"]

_REPO_ROOT = Path(__file__).resolve().parents[1]
_MiB = 1024 * 1024


class Settings(BaseSettings):
    """Runtime configuration of ``jawqc serve`` (``JAWQC_<FIELD>`` in the environment)."""

    model_config = SettingsConfigDict(env_prefix="JAWQC_", extra="ignore", frozen=True)

    data_dir: Path = Field(Path("./var"), description="Root of the SQLite file, scans, temp files.")
    database_url: str | None = Field(
        None, description="SQLAlchemy URL; unset = SQLite (WAL) file <data_dir>/jawqc.sqlite3."
    )
    database_schema: str | None = Field(
        None, description="PostgreSQL schema to use (search_path); created when missing."
    )
    database_busy_timeout_seconds: float = Field(
        30.0,
        gt=0,
        le=600,
        description="A write waits this long for another writer's lock, then answers 503 "
        "database-locked (SQLite busy_timeout, PostgreSQL lock_timeout).",
    )
    min_free_bytes: int = Field(
        64 * _MiB,
        ge=0,
        description="Free space the data directory keeps: below it (or below it plus the "
        "announced upload size) uploads answer 507 and /readyz is 503.",
    )
    temp_max_age_seconds: float = Field(
        3600.0,
        gt=0,
        description="Temp files of uploads no process writes any more are removed when older "
        "than this (at start, then every min(this/2, 10 min)).",
    )
    verify_classes_seconds: float = Field(
        300.0,
        ge=0,
        description="After start, stored tolerance-class revisions not yet re-checked by the "
        "running mechanics version are re-checked in the background for at most this long "
        "(the rest at the next start or by `jawqc classes verify`); 0 turns it off.",
    )
    host: str = "127.0.0.1"
    port: int = Field(8000, ge=0, le=65535)
    workers: int = Field(1, ge=1, le=64, description="uvicorn worker processes.")
    public_url: str | None = Field(
        None, description="URL printed on start (default from host/port)."
    )

    sync_max_points: int = Field(
        1_000_000,
        ge=0,
        description="Scans with at most this many points are inspected synchronously.",
    )
    synthesis_sync_max_vertices: int = Field(
        6,
        ge=0,
        description="Parts with at most this many vertices are synthesized (J_max, issue 15) in"
        " the request (201); larger ones become jobs (202).",
    )
    max_upload_bytes: int = Field(512 * _MiB, ge=1, description="Upload size cap (413 above).")
    max_points: int = Field(
        25_000_000,
        ge=1,
        description="Most points in one scan (a mesh: vertices), counted from the header or in "
        "one streaming pass before the scan is parsed (413 above).",
    )
    max_json_bytes: int = Field(16 * _MiB, ge=1, description="Cap of JSON request bodies.")
    max_batch_bytes: int = Field(
        4096 * _MiB, ge=1, description="Cap of a whole POST /v1/batches body (413 above)."
    )
    max_batch_items: int = Field(
        500, ge=1, le=100_000, description="Most scans (manifest rows) in one batch (413 above)."
    )
    max_archive_entries: int = Field(
        1001, ge=2, description="Most entries in a batch's zip archive (413 above)."
    )
    max_archive_bytes: int = Field(
        8192 * _MiB,
        ge=1,
        description="Most bytes a batch's zip archive may expand to, all entries together (413).",
    )
    max_archive_ratio: float = Field(
        100.0,
        ge=1.0,
        le=10_000.0,
        description="Highest compression ratio of an archive entry above 1 MiB (413: a zip bomb).",
    )

    job_workers: int = Field(1, ge=0, le=64, description="In-process job threads (0 = none).")
    job_executor: Literal["process", "thread"] = Field(
        "process", description="Run job fits in worker processes (default) or in the job threads."
    )
    job_lease_seconds: float = Field(
        60.0, gt=0, description="A running job's lease; renewed by heartbeats."
    )
    job_poll_seconds: float = Field(1.0, gt=0, description="Idle poll interval of job workers.")
    job_max_attempts: int = Field(3, ge=1, description="Attempts before a job is failed for good.")
    broker_url: str | None = Field(
        None, description="Celery broker (redis://...): also hand queued jobs to Celery workers."
    )
    celery_queue: str = Field(
        "jawqc", min_length=1, max_length=100, description="Celery queue name."
    )

    redis_url: str | None = Field(
        None,
        description="Redis for the shared rate-limit buckets; unset = the broker when it is "
        "redis://, else the database.",
    )
    auth_cache_seconds: float = Field(
        0.5,
        ge=0,
        le=1.0,
        description="Verified keys are cached per process this long: a revoked key stops "
        "working in every process within it.",
    )
    rate_limit_key_per_second: float = Field(
        50.0, ge=0, description="Sustained requests/s per API key (0 = no per-key limit)."
    )
    rate_limit_key_burst: int = Field(1000, ge=1, description="Burst of requests per API key.")
    rate_limit_client_per_second: float = Field(
        100.0, ge=0, description="Sustained requests/s per client address (0 = no limit)."
    )
    rate_limit_client_burst: int = Field(
        2000, ge=1, description="Burst of requests per client address."
    )
    rate_limit_auth_failures_per_second: float = Field(
        1.0, ge=0, description="Sustained failed authentications/s per client (0 = no limit)."
    )
    rate_limit_auth_failures_burst: int = Field(
        60, ge=1, description="Burst of failed authentications per client address."
    )

    seed: bool = Field(True, description="Preload samples/seed/design.json on start (idempotent).")
    seed_path: Path | None = Field(
        None,
        description="Seed design file; default samples/seed/design.json of the checkout or cwd.",
    )
    bootstrap_admin: bool = Field(
        True, description="Create and print an admin key when none exists."
    )

    webhook_allow: str = Field(
        "",
        description="Comma-separated CIDRs and host names that webhook URLs may reach although "
        "they are loopback, link-local or private (a factory MES on 10.x); empty = public only.",
    )
    webhook_workers: int = Field(
        2, ge=0, le=32, description="Webhook sender threads per server process (0 = none)."
    )
    webhook_poll_seconds: float = Field(
        1.0, gt=0, le=60, description="How often an idle webhook sender looks for due deliveries."
    )
    webhook_connect_timeout_seconds: float = Field(
        5.0, gt=0, le=60, description="Connect timeout of one webhook attempt."
    )
    webhook_timeout_seconds: float = Field(
        10.0, gt=0, le=120, description="Whole-attempt deadline of one webhook attempt."
    )
    webhook_max_response_bytes: int = Field(
        64 * 1024, ge=0, le=_MiB, description="Bytes of a receiver's answer read at most."
    )
    webhook_retry_base_seconds: float = Field(
        5.0, gt=0, description="First retry delay; doubled per attempt (with jitter)."
    )
    webhook_retry_max_seconds: float = Field(
        3600.0, gt=0, description="Longest delay between two attempts of a delivery."
    )
    webhook_retry_horizon_seconds: float = Field(
        86400.0, gt=0, description="A delivery is retried for this long, then failed."
    )

    log_level: Literal["DEBUG", "INFO", "WARNING", "ERROR"] = "INFO"
    log_format: Literal["json", "text"] = "json"

    @field_validator("database_url")
    @classmethod
    def _known_backend(cls, v: str | None) -> str | None:
        if v is None or v == "":
            return None
        if not (v.startswith("sqlite") or v.startswith("postgresql")):
            raise ValueError("only sqlite:// and postgresql+psycopg:// URLs are supported")
        return v

    @field_validator("redis_url")
    @classmethod
    def _redis_scheme(cls, v: str | None) -> str | None:
        if v is None or v == "":
            return None
        if not v.startswith(("redis://", "rediss://", "unix://")):
            raise ValueError("a Redis URL starts with redis://, rediss:// or unix://")
        return v

    @field_validator("database_schema")
    @classmethod
    def _safe_schema(cls, v: str | None) -> str | None:
        if v is not None and not (v.replace("_", "").isalnum() and v[0].isalpha()):
            raise ValueError(
                "schema must be letters, digits and underscores, starting with a letter"
            )
        return v

    @field_validator("webhook_allow")
    @classmethod
    def _webhook_allow_parses(cls, v: str) -> str:
        from service.webhooks.ssrf import AllowList

        AllowList.parse(v)  # ValueError naming the entry that is neither a CIDR nor a name
        return v

    @model_validator(mode="after")
    def _upload_cap_sane(self) -> Settings:
        if self.max_json_bytes > self.max_upload_bytes:
            object.__setattr__(self, "max_json_bytes", self.max_upload_bytes)
        return self

    @property
    def effective_database_url(self) -> str:
        """The configured URL, or the embedded SQLite file under ``data_dir``."""
        if self.database_url:
            return self.database_url
        return f"sqlite:///{(self.data_dir / 'jawqc.sqlite3').resolve()}"

    @property
    def effective_redis_url(self) -> str | None:
        """Where the rate-limit buckets live: ``redis_url``, else a redis:// broker, else None
        (the database)."""
        if self.redis_url:
            return self.redis_url
        if self.broker_url and self.broker_url.startswith(("redis://", "rediss://")):
            return self.broker_url
        return None

    @property
    def effective_seed_path(self) -> Path:
        """The seed design: as configured, else the checkout's samples/, else ./samples/."""
        if self.seed_path is not None:
            return self.seed_path
        rel = Path("samples") / "seed" / "design.json"
        repo = _REPO_ROOT / rel
        return repo if repo.is_file() else Path.cwd() / rel

    @property
    def url(self) -> str:
        """Base URL printed on start."""
        if self.public_url:
            return self.public_url.rstrip("/")
        return f"http://{self.host}:{self.port}"


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process settings from the environment, built once."""
    return Settings()
