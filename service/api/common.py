"""Shared route helpers: documented problem responses, role dependencies, cursor errors, pages."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from fastapi import Depends
from pydantic import BaseModel

from service.deps import require_role
from service.problems import ProblemError, not_found
from service.storage import repo

__all__ = [
    "ADMIN",
    "ENGINEER",
    "OPERATOR",
    "bad_cursor",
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
