"""Tolerance classes (Problem (2)): immutable revisions computed by core.mechanics.tolerance_class."""

from __future__ import annotations

import datetime as dt
from typing import Any, Literal

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import ToleranceClassRow

__all__ = [
    "AdmissibilityRequest",
    "AffectedInspection",
    "SupersessionPublic",
    "ToleranceClassCreate",
    "ToleranceClassPublic",
    "ToleranceClassesPublic",
]

BindingKind = Literal["LENGTH", "FORM_CLOSURE", "RECHECK"]


def _binding_kind(binding: str | None) -> BindingKind | None:
    if binding is None:
        return None
    if binding.startswith("LENGTH("):
        return "LENGTH"
    return "RECHECK" if binding == "RECHECK" else "FORM_CLOSURE"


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
    binding: str | None = Field(
        description='What bounds lambda_max: "LENGTH(<segment>)", "FORM_CLOSURE" or "RECHECK" '
        "(the class's re-check lowered it, docs/errata.md 10.2); null for an empty class."
    )
    binding_kind: BindingKind | None = Field(description="``binding`` without the segment.")
    created_at: dt.datetime
    superseded_by: str | None = Field(
        None,
        description="The revision that replaces this one: a later mechanics version computed "
        "another class for the same design and parameters (this revision is kept unchanged; "
        "GET .../supersession lists the inspections judged against it).",
    )
    superseded_at: dt.datetime | None = None
    verified_mechanics: str | None = Field(
        None, description="Mechanics version that last re-checked (or computed) this revision."
    )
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
            binding_kind=_binding_kind(row.binding),
            created_at=row.created_at,
            superseded_by=row.superseded_by,
            superseded_at=row.superseded_at,
            verified_mechanics=row.verified_mechanics,
            document=row.document,
            links=Links(
                self=base,
                design=f"/v1/designs/{row.design_id}",
                toppling_graph=f"{base}/toppling-graph.svg",
                figure=f"{base}/figure.svg",
                inspections=f"/v1/inspections?class_revision={row.revision}",
                **(
                    {}
                    if row.superseded_by is None
                    else {
                        "superseded_by": f"/v1/tolerance-classes/{row.superseded_by}",
                        "supersession": f"{base}/supersession",
                    }
                ),
            ),
        )


class AffectedInspection(BaseModel):
    id: str
    serial: str | None
    side: str
    verdict: str | None
    created_at: dt.datetime


class SupersessionPublic(BaseModel):
    """A superseded revision, its replacement and the inspections judged against it."""

    revision: str
    superseded_by: str
    superseded_at: dt.datetime | None
    lambda_max: float | None = Field(description="This (superseded) revision's lambda_max, mm.")
    binding: str | None
    new_lambda_max: float | None = Field(description="The replacing revision's lambda_max, mm.")
    new_binding: str | None
    inspections_count: int = Field(description="Inspections judged against this revision.")
    inspections: list[AffectedInspection] = Field(
        description="Those inspections, oldest first (the first ``limit``)."
    )
    links: Links


class ToleranceClassesPublic(BaseModel):
    data: list[ToleranceClassPublic]
    count: int
    next_cursor: str | None = None


class AdmissibilityRequest(Strict):
    """Exactly one of ``design`` (a design document) or ``design_id`` (a stored design)."""

    design: dict[str, Any] | None = None
    design_id: str | None = None
