"""FastAPI dependencies as ``Annotated`` aliases: settings, session, blobs, current key (with
its rate limits), roles.

Sessions follow one rule in every router:

* **Reads** take the request's session from ``SessionDep``: a read session (deferred, so on
  SQLite readers never block a writer), opened at the first query and closed when the
  request ends. It never writes: a flush on it raises. A handler that computes after reading
  (drawing a figure, Problem (1)) calls ``session.close()`` first so no transaction stays
  open meanwhile.
* **Writes** are use cases beside the routers (``service/catalog.py``,
  ``service/inspections.py``, ``service/keys.py``) that take the ``Database`` (``rt.db``)
  and open ``db.transaction()`` themselves (``BEGIN IMMEDIATE`` on SQLite), one per unit of
  work, committed before the answer is built. A router never opens a session or commits.
* Jobs and the API-key lookup open their own sessions, never a request's.
"""

from __future__ import annotations

from collections.abc import AsyncIterator, Awaitable, Callable
from typing import Annotated, Any, TypeVar

from fastapi import Depends, Request, Security
from fastapi.concurrency import run_in_threadpool
from fastapi.security import APIKeyHeader, HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy import event
from sqlalchemy.orm import Session

from service.auth import Principal, Role, role_at_least
from service.problems import ProblemError
from service.ratelimit import client_address, rate_limited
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
    "run_read",
]

T = TypeVar("T")


async def get_runtime(request: Request) -> Runtime:
    rt: Runtime = request.app.state.runtime
    return rt


RuntimeDep = Annotated[Runtime, Depends(get_runtime)]


async def get_settings_dep(rt: RuntimeDep) -> Settings:
    return rt.settings


async def get_blobs(rt: RuntimeDep) -> BlobStore:
    return rt.blobs


class _RequestSession(Session):
    """The request's read session: a flush raises (the listener is registered once on the
    class, not per request)."""


def _refuse_writes(session: Session, *_: object) -> None:
    raise RuntimeError(
        "the request session only reads: write in a use case's own transaction (service/deps.py)"
    )


event.listen(_RequestSession, "before_flush", _refuse_writes)


async def get_session(rt: RuntimeDep) -> AsyncIterator[Session]:
    """The request's read session (see the module docstring); it refuses to write.

    Made on the event loop: a session does no I/O until its first query (which runs where the
    handler runs), so entering it needs no worker thread. Closing it ends the read
    transaction: inline on SQLite (a local ROLLBACK of a read, microseconds), in a worker
    thread on a server database when a transaction is open (a round trip). The profile that
    led here (each worker-thread hop is a GIL hand-over): docs/benchmarks.md, "reading one
    inspection, the CPU budget".
    """
    session = _RequestSession(bind=rt.db.engine, expire_on_commit=False)
    try:
        yield session
    finally:
        if rt.db.is_sqlite or not session.in_transaction():
            session.close()
        else:
            await run_in_threadpool(session.close)


async def run_read(rt: Runtime, fn: Callable[..., T], *args: Any) -> T:
    """Run the read ``fn(*args)`` of an ``async def`` route: inline on SQLite, where a read
    is a local, non-blocking call (WAL: readers never wait for a writer's lock) that costs
    less than the hop to a worker thread; in a worker thread on a server database (network
    round trips must not stall the event loop)."""
    if rt.db.is_sqlite:
        return fn(*args)
    return await run_in_threadpool(fn, *args)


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
    """The authenticated key (401 problem when missing or unknown, 429 when rate-limited).

    Verified keys are cached in the process for ``JAWQC_AUTH_CACHE_SECONDS`` (a revocation
    is effective at once in the revoking process, within that time in the others); a miss
    looks the key up in a worker thread, never on the event loop. Failed authentications
    spend the client's ``auth`` bucket: once it is empty the client gets 429 without a
    lookup (so guessing learns nothing), except with a key this process verified within the
    last hour (``AuthCache.recently_verified``: still looked up, so a revocation counts). A
    verified key then spends its ``key`` bucket (service/ratelimit.py).
    """
    limits, limiter = rt.limits, rt.limiter
    presented = x_api_key or (bearer.credentials if bearer is not None else None)
    principal = rt.auth_cache.get(presented) if presented else None
    if principal is None:
        client = client_address(request.scope)
        known = presented is not None and rt.auth_cache.recently_verified(presented)
        if (
            limits.auth is not None
            and not known
            and (refused := limiter.blocked(limits.auth, client))
        ):
            raise rate_limited(limits.auth, refused)
        if presented:
            principal = await run_in_threadpool(_lookup, rt, presented)
        if principal is None:
            if limits.auth is not None:
                decision = await limiter.hit(limits.auth, client)
                if not decision.allowed:
                    raise rate_limited(limits.auth, decision)
            raise _unauthenticated(bool(presented))
    request.state.api_key_id = principal.id
    if limits.key is not None:
        decision = await limiter.hit(limits.key, principal.id)
        if not decision.allowed:
            raise rate_limited(limits.key, decision)
    return principal


def _unauthenticated(presented: bool) -> ProblemError:
    if not presented:
        return ProblemError(
            401,
            "unauthenticated",
            "Authentication required",
            "send an API key as 'X-API-Key: <key>' or 'Authorization: Bearer <key>'",
            headers={"WWW-Authenticate": 'Bearer realm="jawqc"'},
        )
    return ProblemError(
        401,
        "unauthenticated",
        "Authentication required",
        "unknown or revoked API key",
        headers={"WWW-Authenticate": 'Bearer realm="jawqc", error="invalid_token"'},
    )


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
