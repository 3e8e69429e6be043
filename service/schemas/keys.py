"""API keys (admin)."""

from __future__ import annotations

import datetime as dt

from pydantic import BaseModel, Field

from service.auth import Role
from service.schemas.common import Strict
from service.storage.models import ApiKey

__all__ = ["ApiKeyCreate", "ApiKeyCreated", "ApiKeyPublic", "ApiKeysPublic"]


class ApiKeyCreate(Strict):
    name: str = Field(min_length=1, max_length=200)
    role: Role


class ApiKeyPublic(BaseModel):
    id: str
    name: str
    role: str
    prefix: str
    created_at: dt.datetime
    revoked_at: dt.datetime | None

    @classmethod
    def from_row(cls, row: ApiKey) -> ApiKeyPublic:
        return cls(
            id=row.id,
            name=row.name,
            role=row.role,
            prefix=row.prefix,
            created_at=row.created_at,
            revoked_at=row.revoked_at,
        )


class ApiKeyCreated(ApiKeyPublic):
    key: str = Field(description="The secret; shown once, stored only as a hash.")


class ApiKeysPublic(BaseModel):
    data: list[ApiKeyPublic]
    count: int
    next_cursor: str | None = None
