"""J_max synthesis requests (issue 15): ``POST /v1/design-syntheses`` and its resource."""

from __future__ import annotations

import datetime as dt
from typing import Any, Literal

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import DesignSynthesisRow

__all__ = ["DesignSynthesisCreate", "DesignSynthesisPublic", "SynthesisClassSummary"]


class DesignSynthesisCreate(Strict):
    part_id: str = Field(description="The catalogue part the design is for (404 when unknown).")
    part: dict[str, Any] = Field(
        description="Part document: a design document without `jaws` (docs/formats.md)."
    )
    store: bool = Field(False, description="Save the synthesized design as a design of the part.")
    name: str | None = Field(
        None, min_length=1, max_length=200, description="Name of the stored design."
    )


class SynthesisClassSummary(BaseModel):
    revision: str
    lambda_max: float | None
    binding: str | None


class DesignSynthesisPublic(BaseModel):
    id: str
    part_id: str
    name: str
    state: Literal["queued", "running", "completed", "failed"]
    store: bool
    found: bool | None = Field(None, description="An admissible design was found (once run).")
    design: dict[str, Any] | None = Field(None, description="The synthesized J_max document.")
    contact_length_mm: float | None = None
    tolerance_class: SynthesisClassSummary | None = Field(
        None, description="Summary of the design's tolerance class (Problem (2))."
    )
    result: dict[str, Any] | None = Field(
        None, description="The synthesis document (format jawqc.design-synthesis/1)."
    )
    problem: dict[str, Any] | None = Field(
        None, description="Why it failed (e.g. no-admissible-jaw naming the requirement)."
    )
    design_id: str | None = None
    job_id: str | None = None
    created_at: dt.datetime
    completed_at: dt.datetime | None
    links: Links

    @classmethod
    def from_row(
        cls, row: DesignSynthesisRow, job_state: str | None = None
    ) -> DesignSynthesisPublic:
        state = row.state
        if state in ("queued", "running") and job_state in ("running", "failed"):
            state = "running" if job_state == "running" else "failed"
        res = row.result or {}
        tc = res.get("tolerance_class")
        links: dict[str, str] = {
            "self": f"/v1/design-syntheses/{row.id}",
            "part": f"/v1/parts/{row.part_id}",
        }
        if row.job_id:
            links["job"] = f"/v1/jobs/{row.job_id}"
        if row.design_id:
            links["design"] = f"/v1/designs/{row.design_id}"
        problem = row.problem
        if state == "failed" and problem is None:
            problem = {
                "type": "urn:jawqc:problem:job-attempts-exhausted",
                "title": "Synthesis abandoned",
                "status": 500,
                "detail": "the synthesis job was interrupted too many times",
            }
        return cls(
            id=row.id,
            part_id=row.part_id,
            name=row.name,
            state=state,  # type: ignore[arg-type]
            store=row.store,
            found=None if row.result is None else bool(res.get("found")),
            design=res.get("design"),
            contact_length_mm=res.get("contact_length_mm") if row.result is not None else None,
            tolerance_class=None if not tc else SynthesisClassSummary(**tc),
            result=row.result,
            problem=problem,
            design_id=row.design_id,
            job_id=row.job_id,
            created_at=row.created_at,
            completed_at=row.completed_at,
            links=Links(**links),
        )
