"""Shared route helpers: documented problem responses, role dependencies, cursor errors, pages."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from fastapi import Depends
from pydantic import BaseModel

from service.deps import require_role
from service.problems import STORAGE_FAULT_MAP, ProblemError, not_found
from service.storage import faults as F
from service.storage import repo

__all__ = [
    "ADMIN",
    "ENGINEER",
    "OPERATOR",
    "bad_cursor",
    "declare_storage_faults",
    "fetch_page",
    "list_page",
    "not_found",
    "problems",
]

R = TypeVar("R")
P = TypeVar("P", bound=BaseModel)

_DESCRIPTIONS = {
    400: "Malformed body (JSON or multipart)",
    401: "Missing or unknown API key",
    403: "The key's role is too low",
    404: "No such resource",
    409: "Conflict",
    413: "Upload larger than the configured cap",
    415: "Unsupported media type (JSON operations take application/json)",
    422: "Validation failed or the input was refused (the `type` says why)",
    429: "Rate limit of the key or client exhausted (`Retry-After` says when to retry)",
}


def problems(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` for problem+json answers (always 401/403/422/429)."""
    out: dict[int | str, dict[str, Any]] = {}
    for code in sorted({401, 403, 422, 429, *codes}):
        out[code] = {
            "description": _DESCRIPTIONS.get(code, "Problem"),
            "content": {
                "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
            },
        }
    return out


OPERATOR = [Depends(require_role("operator"))]
ENGINEER = [Depends(require_role("engineer"))]
ADMIN = [Depends(require_role("admin"))]


def bad_cursor() -> ProblemError:
    return ProblemError(
        422,
        "validation",
        "Request validation failed",
        "invalid: cursor",
        errors=[{"field": "cursor", "pointer": "/cursor", "message": "not a cursor of this list"}],
    )


def fetch_page(fetch: Callable[[], repo.Page[R]]) -> repo.Page[R]:
    """Run one page of a repo list query; a cursor this service did not issue is a 422."""
    try:
        return fetch()
    except repo.InvalidCursor:
        raise bad_cursor() from None


def list_page(public: type[P], item: Callable[[R], Any], fetch: Callable[[], repo.Page[R]]) -> P:
    """The list answer ``public(data, count, next_cursor)`` of one page, each row as ``item``."""
    page = fetch_page(fetch)
    return public(
        data=[item(r) for r in page.items], count=page.count, next_cursor=page.next_cursor
    )


#: operations whose method writes but which never write (a stateless computation): only 503
_STATELESS = frozenset({"admissibility-check_admissibility"})
_WRITES = frozenset({"post", "put", "patch", "delete"})
#: storage faults a read can meet (opening a connection to a deleted or unreadable SQLite
#: file, an unreachable PostgreSQL server); a read never waits for a writer's lock
_READ_FAULTS = (F.DatabaseMissing, F.DatabaseUnavailable, F.StorageUnwritable)


def _fault_list(faults: tuple[type[F.StorageFault], ...], status: int) -> str:
    return ", ".join(
        f"`{f.kind}` ({STORAGE_FAULT_MAP[f][1].lower()})"
        for f in faults
        if STORAGE_FAULT_MAP[f][0] == status
    )


def declare_storage_faults(schema: dict[str, Any]) -> None:
    """Declare the storage-fault answers (issue 11 item 5) on every ``/v1`` operation of the
    OpenAPI document ``schema``, in place: 503 problem+json with ``Retry-After`` on each (the
    key lookup and every resource read the database), and 507 ``insufficient-storage`` on the
    operations that write. Derived from :data:`service.problems.STORAGE_FAULT_MAP`, so a new
    fault class shows up here; an operation's own 503/507 declaration is kept."""

    def problem() -> dict[str, Any]:  # a new dict each time: no YAML anchors in openapi.yaml
        return {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}

    all_faults = tuple(STORAGE_FAULT_MAP)
    for path, item in schema.get("paths", {}).items():
        if not path.startswith("/v1/"):
            continue
        for method, op in item.items():
            if not isinstance(op, dict) or "responses" not in op:
                continue
            writes = method in _WRITES and op.get("operationId") not in _STATELESS
            faults = all_faults if writes else _READ_FAULTS
            kept = "; nothing was kept" if writes else ""
            op["responses"].setdefault(
                "503",
                {
                    "description": f"Storage fault{kept}: {_fault_list(faults, 503)}; "
                    "send again after `Retry-After` seconds",
                    "headers": {
                        "Retry-After": {
                            "description": "seconds after which the request may be sent again",
                            "schema": {"type": "integer", "minimum": 1},
                        }
                    },
                    "content": problem(),
                },
            )
            if writes:
                op["responses"].setdefault(
                    "507",
                    {
                        "description": f"Insufficient storage{kept}: "
                        f"{_fault_list(faults, 507)}; free space, then send again",
                        "content": problem(),
                    },
                )
