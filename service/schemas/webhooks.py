"""Webhook endpoints and their deliveries (admin); the event types come from the registry
:class:`service.webhooks.events.EventType`."""

from __future__ import annotations

import datetime as dt
import json
from typing import Any, Literal

from pydantic import BaseModel, Field, field_validator

from service.schemas.common import Links, Strict
from service.storage.models import WebhookAttemptRow, WebhookDeliveryRow, WebhookRow
from service.webhooks.events import EventType
from service.webhooks.signing import public_secret

__all__ = [
    "WebhookAttemptPublic",
    "WebhookCreate",
    "WebhookCreated",
    "WebhookDeliveriesPublic",
    "WebhookDeliveryPublic",
    "WebhookPublic",
    "WebhookUpdate",
    "WebhooksPublic",
]

DeliveryState = Literal["pending", "delivered", "failed"]


def _unique(events: list[EventType] | None) -> list[EventType] | None:
    return None if events is None else list(dict.fromkeys(events))


class WebhookCreate(Strict):
    url: str = Field(
        min_length=1,
        max_length=2000,
        description="http(s) URL the events are POSTed to. Loopback, link-local and private "
        "addresses are refused unless JAWQC_WEBHOOK_ALLOW lists them (422 webhook-url-refused).",
    )
    events: list[EventType] = Field(min_length=1, description="Event types to receive.")
    description: str = Field("", max_length=2000)

    _dedupe = field_validator("events")(_unique)


class WebhookUpdate(Strict):
    """Fields to change (absent = unchanged). ``enabled: true`` re-enables a disabled endpoint."""

    url: str | None = Field(None, min_length=1, max_length=2000)
    events: list[EventType] | None = Field(None, min_length=1)
    description: str | None = Field(None, max_length=2000)
    enabled: bool | None = None

    _dedupe = field_validator("events")(_unique)


class WebhookPublic(BaseModel):
    id: str
    url: str
    events: list[EventType]
    description: str
    enabled: bool
    disabled_reason: str | None = Field(description="Why it was disabled (e.g. a 410 answer).")
    disabled_at: dt.datetime | None
    created_at: dt.datetime
    updated_at: dt.datetime
    links: Links

    @classmethod
    def from_row(cls, row: WebhookRow) -> WebhookPublic:
        base = f"/v1/webhooks/{row.id}"
        return cls(
            id=row.id,
            url=row.url,
            events=[EventType(e) for e in row.events],
            description=row.description,
            enabled=row.enabled,
            disabled_reason=row.disabled_reason,
            disabled_at=row.disabled_at,
            created_at=row.created_at,
            updated_at=row.updated_at,
            links=Links(self=base, deliveries=f"{base}/deliveries"),
        )


class WebhookCreated(WebhookPublic):
    secret: str = Field(
        description="The signing secret `whsec_<base64>` (Standard Webhooks); shown once."
    )

    @classmethod
    def from_new(cls, row: WebhookRow) -> WebhookCreated:
        return cls(**WebhookPublic.from_row(row).model_dump(), secret=public_secret(row.secret))


class WebhooksPublic(BaseModel):
    data: list[WebhookPublic]
    count: int
    next_cursor: str | None = None


class WebhookAttemptPublic(BaseModel):
    number: int = Field(description="1 for the first attempt.")
    started_at: dt.datetime
    latency_ms: float = Field(description="From resolving the host to the end of the answer.")
    address: str | None = Field(description="The checked address connected to (ip:port).")
    status_code: int | None = Field(description="The receiver's HTTP status, if it answered.")
    error: str | None = Field(description="Why the attempt did not deliver.")
    response_excerpt: str | None = Field(description="The start of the receiver's answer.")

    @classmethod
    def from_row(cls, row: WebhookAttemptRow) -> WebhookAttemptPublic:
        return cls(
            number=row.number,
            started_at=row.started_at,
            latency_ms=row.duration_ms,
            address=row.address,
            status_code=row.status_code,
            error=row.error,
            response_excerpt=row.response_excerpt,
        )


class WebhookDeliveryPublic(BaseModel):
    id: str = Field(description="The `webhook-id` header of every attempt (stable: de-duplicate).")
    webhook_id: str
    event_type: EventType
    state: DeliveryState
    attempt_count: int
    next_attempt_at: dt.datetime | None = Field(description="The next retry while pending.")
    last_status_code: int | None
    last_error: str | None
    created_at: dt.datetime
    delivered_at: dt.datetime | None
    payload: dict[str, Any] = Field(description="The body sent: {type, timestamp, data}.")
    attempts: list[WebhookAttemptPublic]
    links: Links

    @classmethod
    def from_rows(
        cls, row: WebhookDeliveryRow, attempts: list[WebhookAttemptRow]
    ) -> WebhookDeliveryPublic:
        base = f"/v1/webhooks/{row.webhook_id}/deliveries/{row.id}"
        return cls(
            id=row.id,
            webhook_id=row.webhook_id,
            event_type=EventType(row.event_type),
            state=row.state,  # type: ignore[arg-type]
            attempt_count=row.attempts,
            next_attempt_at=row.next_attempt_at if row.state == "pending" else None,
            last_status_code=row.last_status_code,
            last_error=row.last_error,
            created_at=row.created_at,
            delivered_at=row.delivered_at,
            payload=json.loads(row.payload),
            attempts=[WebhookAttemptPublic.from_row(a) for a in attempts],
            links=Links(self=base, redeliver=f"{base}/redeliver"),
        )


class WebhookDeliveriesPublic(BaseModel):
    data: list[WebhookDeliveryPublic]
    count: int
    next_cursor: str | None = None
