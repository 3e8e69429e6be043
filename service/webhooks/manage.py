"""Webhook use cases (admin): register, change and remove endpoints, redeliver, read back.

Writes open their own transactions (``db.transaction()``); reads take the caller's session.
A URL is checked before it is stored (:func:`service.webhooks.ssrf.check_url`): a refused
URL is a 422 ``webhook-url-refused`` naming the reason, and nothing is kept. The secret is
made here and returned once by the router; the database keeps it, because every attempt is
signed anew.
"""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from service.problems import ProblemError, not_found
from service.schemas.webhooks import WebhookDeliveryPublic, WebhookUpdate
from service.storage import repo
from service.storage.db import Database
from service.storage.models import WebhookDeliveryRow, WebhookRow, utcnow
from service.webhooks.signing import generate_secret
from service.webhooks.ssrf import AddressRefused, AllowList, Resolver, check_url, resolve

__all__ = [
    "create_webhook",
    "delete_webhook",
    "find_delivery",
    "public_deliveries",
    "redeliver",
    "update_webhook",
]


def _checked_url(url: str, allow: AllowList, resolver: Resolver) -> str:
    try:
        check_url(url, allow, resolver)
    except AddressRefused as exc:
        raise ProblemError(
            422,
            "webhook-url-refused",
            "Webhook URL refused",
            f"url: {exc.reason}",
            errors=[{"field": "url", "pointer": "/url", "message": exc.reason}],
        ) from None
    return url.strip()


def create_webhook(
    *,
    db: Database,
    url: str,
    events: Sequence[str],
    description: str,
    allow: AllowList,
    resolver: Resolver = resolve,
) -> WebhookRow:
    """Register an endpoint (enabled) with a new secret; 422 when the URL is refused."""
    url = _checked_url(url, allow, resolver)
    with db.transaction() as s:
        return repo.create_webhook(
            session=s,
            url=url,
            events=[str(e) for e in events],
            description=description,
            secret=generate_secret(),
        )


def update_webhook(
    *,
    db: Database,
    webhook_id: str,
    changes: WebhookUpdate,
    allow: AllowList,
    resolver: Resolver = resolve,
) -> WebhookRow:
    """Change an endpoint (404 when unknown; a new URL is checked as on creation).
    Re-enabling clears the reason it was disabled for; disabling fails its pending deliveries."""
    url = None if changes.url is None else _checked_url(changes.url, allow, resolver)
    with db.transaction() as s:
        row = repo.get_webhook(session=s, webhook_id=webhook_id)
        if row is None:
            raise not_found("webhook", webhook_id)
        if url is not None:
            row.url = url
        if changes.events is not None:
            row.events = [str(e) for e in changes.events]
        if changes.description is not None:
            row.description = changes.description
        if changes.enabled is True and not row.enabled:
            row.enabled, row.disabled_reason, row.disabled_at = True, None, None
        row.updated_at = utcnow()
        s.flush()
        if changes.enabled is False and row.enabled:
            repo.disable_webhook(session=s, webhook_id=row.id, reason="disabled by an admin")
            s.refresh(row)
        return row


def delete_webhook(*, db: Database, webhook_id: str) -> None:
    """Remove an endpoint with its delivery log (404 when unknown)."""
    with db.transaction() as s:
        if not repo.delete_webhook(session=s, webhook_id=webhook_id):
            raise not_found("webhook", webhook_id)


def redeliver(*, db: Database, webhook_id: str, delivery_id: str) -> WebhookDeliveryPublic:
    """Send a delivery again, now, as a new series of attempts with the same ``webhook-id``
    (receivers that already have it drop it). 404 when unknown, 409 when the endpoint is
    disabled (enable it first)."""
    with db.transaction() as s:
        hook = repo.get_webhook(session=s, webhook_id=webhook_id)
        row = repo.get_webhook_delivery(session=s, webhook_id=webhook_id, delivery_id=delivery_id)
        if hook is None or row is None:
            raise not_found("webhook delivery", delivery_id)
        if not hook.enabled:
            raise ProblemError(
                409,
                "webhook-disabled",
                "Webhook disabled",
                f"the webhook is disabled ({hook.disabled_reason}); enable it with PATCH first",
            )
        row = repo.reschedule_webhook_delivery(session=s, delivery_id=delivery_id)
        assert row is not None
        return public_deliveries(session=s, rows=[row])[0]


# --- reads (the caller's session) ----------------------------------------------------------


def public_deliveries(
    *, session: Session, rows: Sequence[WebhookDeliveryRow]
) -> list[WebhookDeliveryPublic]:
    """The public representations of deliveries with their attempts (one query for all)."""
    attempts = repo.webhook_attempts(session=session, delivery_ids=[r.id for r in rows])
    return [WebhookDeliveryPublic.from_rows(r, attempts[r.id]) for r in rows]


def find_delivery(
    *, session: Session, webhook_id: str, delivery_id: str
) -> WebhookDeliveryPublic | None:
    row = repo.get_webhook_delivery(session=session, webhook_id=webhook_id, delivery_id=delivery_id)
    return None if row is None else public_deliveries(session=session, rows=[row])[0]
