"""Parts: the machined part a jaw is designed for (a part number)."""

from __future__ import annotations

import datetime as dt

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import PartRow

__all__ = ["PartCreate", "PartPublic", "PartsPublic"]


class PartCreate(Strict):
    name: str = Field(min_length=1, max_length=200, description="Part number / name (unique).")
    description: str = Field("", max_length=10_000)


class PartPublic(BaseModel):
    id: str
    name: str
    description: str
    created_at: dt.datetime
    links: Links

    @classmethod
    def from_row(cls, row: PartRow) -> PartPublic:
        return cls(
            id=row.id,
            name=row.name,
            description=row.description,
            created_at=row.created_at,
            links=Links(self=f"/v1/parts/{row.id}", designs=f"/v1/designs?part_id={row.id}"),
        )


class PartsPublic(BaseModel):
    data: list[PartPublic]
    count: int = Field(description="Items matching the filters (all pages).")
    next_cursor: str | None = None
