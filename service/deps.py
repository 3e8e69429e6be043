"""FastAPI dependencies as ``Annotated`` aliases: settings, session, blobs, current key, roles."""

from __future__ import annotations

from collections.abc import Awaitable, Callable, Iterator
from typing import Annotated

from fastapi import Depends, Request, Security
from fastapi.concurrency import run_in_threadpool
from fastapi.security import APIKeyHeader, HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session

from service.auth import Principal, Role, role_at_least
from service.problems import ProblemError
from service.runtime import Runtime
from service.settings import Settings
from service.storage import repo
from service.storage.blobs import BlobStore

__all__ = [
    "BlobStoreDep",
    "CurrentKey",
    "RuntimeDep",
    "SessionDep",
    "SettingsDep",
    "get_runtime",
    "require_role",
]


async def get_runtime(request: Request) -> Runtime:
    rt: Runtime = request.app.state.runtime
    return rt


RuntimeDep = Annotated[Runtime, Depends(get_runtime)]


async def get_settings_dep(rt: RuntimeDep) -> Settings:
    return rt.settings


async def get_blobs(rt: RuntimeDep) -> BlobStore:
    return rt.blobs


def get_session(rt: RuntimeDep, request: Request) -> Iterator[Session]:
    """One session per request; write methods begin IMMEDIATE on SQLite (see storage/db.py)."""
    write = request.method not in ("GET", "HEAD", "OPTIONS")
    with rt.db.session(write=write) as session:
        yield session


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]
BlobStoreDep = Annotated[BlobStore, Depends(get_blobs)]
SessionDep = Annotated[Session, Depends(get_session)]

_api_key_header = APIKeyHeader(name="X-API-Key", auto_error=False, description="jawqc API key")
_bearer = HTTPBearer(auto_error=False, description="jawqc API key as a bearer token")


async def get_current_key(
    rt: RuntimeDep,
    request: Request,
    x_api_key: Annotated[str | None, Security(_api_key_header)],
    bearer: Annotated[HTTPAuthorizationCredentials | None, Security(_bearer)],
) -> Principal:
    """The authenticated key (401 problem when missing or unknown).

    Verified keys are cached in the process for ``AuthCache.ttl`` seconds (a revocation
    is effective at once in the revoking process, within the TTL in the others); a miss
    looks the key up in a worker thread, never on the event loop.
    """
    presented = x_api_key or (bearer.credentials if bearer is not None else None)
    if not presented:
        raise ProblemError(
            401,
            "unauthenticated",
            "Authentication required",
            "send an API key as 'X-API-Key: <key>' or 'Authorization: Bearer <key>'",
            headers={"WWW-Authenticate": 'Bearer realm="jawqc"'},
        )
    principal = rt.auth_cache.get(presented)
    if principal is None:
        principal = await run_in_threadpool(_lookup, rt, presented)
    if principal is None:
        raise ProblemError(
            401,
            "unauthenticated",
            "Authentication required",
            "unknown or revoked API key",
            headers={"WWW-Authenticate": 'Bearer realm="jawqc", error="invalid_token"'},
        )
    request.state.api_key_id = principal.id
    return principal


def _lookup(rt: Runtime, presented: str) -> Principal | None:
    with rt.db.session() as s:  # own short session: the request session stays unopened
        row = repo.authenticate(session=s, key=presented)
        if row is None:
            return None
        principal = Principal(id=row.id, role=row.role, name=row.name)
    rt.auth_cache.put(presented, principal)
    return principal


CurrentKey = Annotated[Principal, Depends(get_current_key)]


def require_role(minimum: Role) -> Callable[[Principal], Awaitable[Principal]]:
    """Dependency factory: the current key must have at least ``minimum`` (else 403)."""

    async def _check(key: CurrentKey) -> Principal:
        if not role_at_least(key.role, minimum):
            raise ProblemError(
                403,
                "forbidden",
                "Forbidden",
                f"this action needs role '{minimum}' (key has '{key.role}')",
            )
        return key

    return _check
