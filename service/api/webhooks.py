"""Webhook endpoints and their delivery log (admin). The secret is returned once on create.

HTTP only: the writes are :mod:`service.webhooks.manage` use cases, the reads repo queries
on the request's session; events are enqueued where they happen (service/webhooks/events.py).
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query, Response, status

from service.api.common import ADMIN, fetch_page, list_page, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.webhooks import (
    WebhookCreate,
    WebhookCreated,
    WebhookDeliveriesPublic,
    WebhookDeliveryPublic,
    WebhookPublic,
    WebhooksPublic,
    WebhookUpdate,
)
from service.storage import repo
from service.webhooks import manage

__all__ = ["router"]

router = APIRouter(prefix="/webhooks", tags=["webhooks"], dependencies=ADMIN)


@router.post(
    "",
    response_model=WebhookCreated,
    status_code=status.HTTP_201_CREATED,
    responses=problems(400, 415),
)
def create_webhook(body: WebhookCreate, rt: RuntimeDep, response: Response) -> WebhookCreated:
    """Register an MES endpoint. The answer carries the signing `secret` (`whsec_…`) once."""
    row = manage.create_webhook(
        db=rt.db,
        url=body.url,
        events=body.events,
        description=body.description,
        allow=rt.webhooks.config.allow,
        resolver=rt.webhooks.resolver,
    )
    response.headers["Location"] = f"/v1/webhooks/{row.id}"
    return WebhookCreated.from_new(row)


@router.get("", response_model=WebhooksPublic, responses=problems())
def list_webhooks(
    session: SessionDep,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> WebhooksPublic:
    return list_page(
        WebhooksPublic,
        WebhookPublic.from_row,
        lambda: repo.list_webhooks(session=session, cursor=cursor, limit=limit),
    )


@router.get("/{webhook_id}", response_model=WebhookPublic, responses=problems(404))
def get_webhook(webhook_id: str, session: SessionDep) -> WebhookPublic:
    row = repo.get_webhook(session=session, webhook_id=webhook_id)
    if row is None:
        raise not_found("webhook", webhook_id)
    return WebhookPublic.from_row(row)


@router.patch("/{webhook_id}", response_model=WebhookPublic, responses=problems(400, 404, 415))
def update_webhook(webhook_id: str, body: WebhookUpdate, rt: RuntimeDep) -> WebhookPublic:
    """Change the URL, events, description, or `enabled` (disabling fails pending deliveries)."""
    row = manage.update_webhook(
        db=rt.db,
        webhook_id=webhook_id,
        changes=body,
        allow=rt.webhooks.config.allow,
        resolver=rt.webhooks.resolver,
    )
    return WebhookPublic.from_row(row)


@router.delete("/{webhook_id}", status_code=status.HTTP_204_NO_CONTENT, responses=problems(404))
def delete_webhook(webhook_id: str, rt: RuntimeDep) -> Response:
    """Remove the endpoint and its delivery log; nothing more is sent to it."""
    manage.delete_webhook(db=rt.db, webhook_id=webhook_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.get(
    "/{webhook_id}/deliveries", response_model=WebhookDeliveriesPublic, responses=problems(404)
)
def list_deliveries(
    webhook_id: str,
    session: SessionDep,
    state: Literal["pending", "delivered", "failed"] | None = None,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> WebhookDeliveriesPublic:
    """Deliveries newest first, each with its attempts (status code, latency, error) and,
    while pending, the next retry."""
    if repo.get_webhook(session=session, webhook_id=webhook_id) is None:
        raise not_found("webhook", webhook_id)
    page = fetch_page(
        lambda: repo.list_webhook_deliveries(
            session=session, webhook_id=webhook_id, state=state, cursor=cursor, limit=limit
        )
    )
    return WebhookDeliveriesPublic(
        data=manage.public_deliveries(session=session, rows=page.items),
        count=page.count,
        next_cursor=page.next_cursor,
    )


@router.get(
    "/{webhook_id}/deliveries/{delivery_id}",
    response_model=WebhookDeliveryPublic,
    responses=problems(404),
)
def get_delivery(webhook_id: str, delivery_id: str, session: SessionDep) -> WebhookDeliveryPublic:
    body = manage.find_delivery(session=session, webhook_id=webhook_id, delivery_id=delivery_id)
    if body is None:
        raise not_found("webhook delivery", delivery_id)
    return body


@router.post(
    "/{webhook_id}/deliveries/{delivery_id}/redeliver",
    response_model=WebhookDeliveryPublic,
    status_code=status.HTTP_202_ACCEPTED,
    responses=problems(404, 409),
)
def redeliver(webhook_id: str, delivery_id: str, rt: RuntimeDep) -> WebhookDeliveryPublic:
    """Send the delivery again now (same `webhook-id`, a fresh retry horizon); 409 while the
    endpoint is disabled."""
    return manage.redeliver(db=rt.db, webhook_id=webhook_id, delivery_id=delivery_id)
