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
    station: str | None = Field(
        None,
        min_length=1,
        max_length=200,
        description="A registered station's name: the key's uploads are attributed to it, and "
        "an upload naming another station is refused (422).",
    )


class ApiKeyPublic(BaseModel):
    id: str
    name: str
    role: str
    prefix: str
    created_at: dt.datetime
    revoked_at: dt.datetime | None
    station: str | None = Field(description="the station the key is bound to")

    @classmethod
    def from_row(cls, row: ApiKey) -> ApiKeyPublic:
        return cls(
            id=row.id,
            name=row.name,
            role=row.role,
            prefix=row.prefix,
            created_at=row.created_at,
            revoked_at=row.revoked_at,
            station=None if row.station is None else row.station.name,
        )


class ApiKeyCreated(ApiKeyPublic):
    key: str = Field(description="The secret; shown once, stored only as a hash.")


class ApiKeysPublic(BaseModel):
    data: list[ApiKeyPublic]
    count: int
    next_cursor: str | None = None
