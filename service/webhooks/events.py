"""Webhook events: the registry of event types, the thin payloads, and enqueueing them.

:func:`enqueue_event` is the one call an event source makes, inside the transaction that
makes the event true (an inspection's final state change, a batch's end): it writes one
delivery row per enabled endpoint subscribed to the type, so the event and its deliveries
commit or roll back together, and a delivery exists for every committed event however the
process ends afterwards (at-least-once). The sender (:mod:`service.webhooks.delivery`)
sends the rows later.

A payload is the Standard Webhooks envelope ``{"type", "timestamp", "data"}``, kept thin:
ids, the verdict, serial, station and links; the consumer fetches the details with its
API key. Links are paths under the API's base URL, as in every other answer of the API.
"""

from __future__ import annotations

import datetime as dt
import json
import uuid
from collections.abc import Mapping
from enum import StrEnum
from typing import Any

from sqlalchemy.orm import Session

from service.storage import repo
from service.storage.models import InspectionRow, WebhookDeliveryRow, utcnow

__all__ = [
    "EVENT_TYPES",
    "EventType",
    "enqueue_event",
    "event_body",
    "inspection_event",
    "inspection_finished",
    "new_message_id",
]


class EventType(StrEnum):
    """The events an endpoint can subscribe to (the registry; the API's enum derives from it)."""

    INSPECTION_COMPLETED = "inspection.completed"
    """An inspection finished with a verdict (``pass``, ``fail`` or ``inconclusive``)."""
    INSPECTION_REJECTED = "inspection.rejected"
    """An accepted scan could not be inspected; the inspection holds the problem document."""
    BATCH_COMPLETED = "batch.completed"
    """Every scan of a batch has finished."""


EVENT_TYPES: tuple[str, ...] = tuple(e.value for e in EventType)


def new_message_id() -> str:
    """A delivery id, sent as ``webhook-id``: ``msg_`` and 32 hex digits."""
    return "msg_" + uuid.uuid4().hex


def _iso(t: dt.datetime) -> str:
    return t.astimezone(dt.UTC).isoformat(timespec="microseconds").replace("+00:00", "Z")


def event_body(event_type: str, data: Mapping[str, Any], at: dt.datetime) -> str:
    """The JSON body of an event, exactly as it is signed and sent (compact, UTF-8)."""
    doc = {"type": event_type, "timestamp": _iso(at), "data": dict(data)}
    return json.dumps(doc, separators=(",", ":"), ensure_ascii=False)


def enqueue_event(
    *,
    session: Session,
    type: str,
    data: Mapping[str, Any],
    at: dt.datetime | None = None,
) -> list[WebhookDeliveryRow]:
    """Write a pending delivery of this event for every enabled endpoint subscribed to
    ``type``, in the caller's transaction; returns the rows (none when nobody subscribed).

    ``type`` must be one of :data:`EVENT_TYPES` (ValueError otherwise); ``data`` is the
    event's thin ``data`` member; ``at`` the event time (default now).
    """
    if type not in EVENT_TYPES:
        raise ValueError(f"unknown webhook event type {type!r}; known: {list(EVENT_TYPES)}")
    at = at or utcnow()
    hooks = repo.webhooks_for_event(session=session, event_type=type)
    if not hooks:
        return []
    body = event_body(type, data, at)
    return [
        repo.add_webhook_delivery(
            session=session,
            delivery_id=new_message_id(),
            webhook_id=h.id,
            event_type=type,
            payload=body,
            now=at,
        )
        for h in hooks
    ]


def inspection_event(row: InspectionRow) -> tuple[EventType, dict[str, Any]] | None:
    """The event of an inspection in its final state (None while it is not final)."""
    from service.reports.context import REPORT_FORMATS

    base = f"/v1/inspections/{row.id}"
    links = {"inspection": base, "tolerance_class": f"/v1/tolerance-classes/{row.class_revision}"}
    data: dict[str, Any] = {
        "inspection_id": row.id,
        "class_revision": row.class_revision,
        "state": row.state,
        "verdict": row.verdict,
        "side": row.side,
        "serial": row.serial,
        "station": row.station,
    }
    if row.state == "completed":
        kind = EventType.INSPECTION_COMPLETED
        links["overlay"] = f"{base}/overlay.svg"
        links |= {f"report_{f.name}": f"{base}/report.{f.extension}" for f in REPORT_FORMATS}
    elif row.state == "rejected":
        kind = EventType.INSPECTION_REJECTED
        data["problem_type"] = (row.problem or {}).get("type")
    else:
        return None
    data["links"] = links
    return kind, data


def inspection_finished(*, session: Session, inspection: InspectionRow) -> list[WebhookDeliveryRow]:
    """Enqueue ``inspection.completed`` or ``inspection.rejected`` for an inspection that has
    just reached its final state, in the caller's transaction (the one that wrote the state)."""
    event = inspection_event(inspection)
    if event is None:
        return []
    kind, data = event
    return enqueue_event(session=session, type=kind, data=data, at=inspection.completed_at)
