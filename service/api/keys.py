"""API keys (admin only). The secret is returned once on create and stored as a hash."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response, status

from service import keys
from service.api.common import ADMIN, list_page, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.keys import ApiKeyCreate, ApiKeyCreated, ApiKeyPublic, ApiKeysPublic
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/api-keys", tags=["api-keys"], dependencies=ADMIN)


@router.post(
    "",
    response_model=ApiKeyCreated,
    status_code=status.HTTP_201_CREATED,
    responses=problems(400, 415),
)
def create_api_key(body: ApiKeyCreate, rt: RuntimeDep, response: Response) -> ApiKeyCreated:
    """Issue a key; with ``station`` (a registered station's name) the key's uploads are
    attributed to that station, and an upload naming another station is a 422."""
    row, key = keys.issue_key(db=rt.db, name=body.name, role=body.role, station=body.station)
    response.headers["Location"] = f"/v1/api-keys/{row.id}"
    return ApiKeyCreated(**ApiKeyPublic.from_row(row).model_dump(), key=key)


@router.get("", response_model=ApiKeysPublic, responses=problems())
def list_api_keys(
    session: SessionDep,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> ApiKeysPublic:
    return list_page(
        ApiKeysPublic,
        ApiKeyPublic.from_row,
        lambda: repo.list_api_keys(session=session, cursor=cursor, limit=limit),
    )


@router.delete("/{key_id}", response_model=ApiKeyPublic, responses=problems(404))
def revoke_api_key(key_id: str, rt: RuntimeDep) -> ApiKeyPublic:
    """Revoke a key (it stays listed with ``revoked_at``). Other server processes stop
    accepting it within their key cache time (``JAWQC_AUTH_CACHE_SECONDS``, at most 1 s)."""
    row = keys.revoke_key(db=rt.db, auth_cache=rt.auth_cache, key_id=key_id)
    if row is None:
        raise not_found("API key", key_id)
    return ApiKeyPublic.from_row(row)
