"""Tolerance classes (Problem (2)): immutable revisions computed by core.mechanics.tolerance_class."""

from __future__ import annotations

import datetime as dt
from typing import Any

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import ToleranceClassRow

__all__ = [
    "AdmissibilityRequest",
    "ToleranceClassCreate",
    "ToleranceClassPublic",
    "ToleranceClassesPublic",
]


class ToleranceClassCreate(Strict):
    design_id: str
    t_vertex: float = Field(0.10, gt=0, le=10, description="Vertex position tolerance, mm.")
    t_profile: float = Field(0.10, gt=0, le=10, description="Profile tolerance, mm.")
    scanner_sigma: float | None = Field(
        None, gt=0, le=10, description="Stated scanner accuracy (1 sigma), mm; default from core."
    )


class ToleranceClassPublic(BaseModel):
    revision: str = Field(description="sha256 of the class content; the class's identity.")
    design_id: str
    t_vertex: float
    t_profile: float
    scanner_sigma: float
    lambda_max: float | None
    binding: str | None
    created_at: dt.datetime
    document: dict[str, Any] = Field(description="The class file (jawqc.tolerance-class/1).")
    links: Links

    @classmethod
    def from_row(cls, row: ToleranceClassRow) -> ToleranceClassPublic:
        base = f"/v1/tolerance-classes/{row.revision}"
        return cls(
            revision=row.revision,
            design_id=row.design_id,
            t_vertex=row.t_vertex,
            t_profile=row.t_profile,
            scanner_sigma=row.scanner_sigma,
            lambda_max=row.lambda_max,
            binding=row.binding,
            created_at=row.created_at,
            document=row.document,
            links=Links(
                self=base,
                design=f"/v1/designs/{row.design_id}",
                toppling_graph=f"{base}/toppling-graph.svg",
                figure=f"{base}/figure.svg",
                inspections=f"/v1/inspections?class_revision={row.revision}",
            ),
        )


class ToleranceClassesPublic(BaseModel):
    data: list[ToleranceClassPublic]
    count: int
    next_cursor: str | None = None


class AdmissibilityRequest(Strict):
    """Exactly one of ``design`` (a design document) or ``design_id`` (a stored design)."""

    design: dict[str, Any] | None = None
    design_id: str | None = None
