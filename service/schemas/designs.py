"""Jaw designs (nominal J_max of a part) in the design JSON of docs/formats.md."""

from __future__ import annotations

import datetime as dt
import hashlib
import json
from typing import Any

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import DesignRow

__all__ = ["DesignCreate", "DesignPublic", "DesignsPublic", "canonical_design"]


def canonical_design(doc: dict[str, Any]) -> tuple[Any, dict[str, Any], str]:
    """Parse with core (DesignError on malformed input): (Design, normalised dict, sha256)."""
    from core.mechanics.design import design_to_dict, parse_design

    design = parse_design(doc)
    norm = design_to_dict(design)
    digest = hashlib.sha256(
        json.dumps(norm, sort_keys=True, separators=(",", ":")).encode()
    ).hexdigest()
    return design, norm, digest


class DesignCreate(Strict):
    part_id: str
    name: str = Field(min_length=1, max_length=200)
    design: dict[str, Any] = Field(description="Design document (docs/formats.md).")


class DesignPublic(BaseModel):
    id: str
    part_id: str
    name: str
    digest: str = Field(description="sha256 of the canonical design JSON.")
    design: dict[str, Any]
    admissible: bool = Field(
        description="Problem (1) on this J_max (core.mechanics.admissibility)."
    )
    failures: list[str]
    created_at: dt.datetime
    links: Links

    @classmethod
    def from_row(cls, row: DesignRow) -> DesignPublic:
        return cls(
            id=row.id,
            part_id=row.part_id,
            name=row.name,
            digest=row.digest,
            design=row.document,
            admissible=row.admissible,
            failures=row.failures,
            created_at=row.created_at,
            links=Links(
                self=f"/v1/designs/{row.id}",
                part=f"/v1/parts/{row.part_id}",
                tolerance_classes=f"/v1/tolerance-classes?design_id={row.id}",
            ),
        )


class DesignsPublic(BaseModel):
    data: list[DesignPublic]
    count: int
    next_cursor: str | None = None
