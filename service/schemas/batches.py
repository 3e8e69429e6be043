"""Batch resources at the HTTP boundary: one batch with its items, and the list of batches."""

from __future__ import annotations

import datetime as dt
from typing import Any, Literal

from pydantic import BaseModel, Field

from service.schemas.inspections import InspectionState, InspectionVerdict, Side

__all__ = [
    "BatchCounts",
    "BatchItemPublic",
    "BatchLinks",
    "BatchPublic",
    "BatchState",
    "BatchSummary",
    "BatchesPublic",
]

#: ``accepting`` while the POST creates the items; ``running`` until every item's inspection
#: is completed or rejected (or the item was refused); then ``completed``
BatchState = Literal["accepting", "running", "completed"]


class BatchCounts(BaseModel):
    """Items by state (``refused``: the scan was not accepted, e.g. unreadable) and by verdict."""

    by_state: dict[str, int] = Field(
        description="queued, running, completed, rejected, refused (every key present)"
    )
    by_verdict: dict[str, int] = Field(description="pass, fail, inconclusive (every key present)")


class BatchItemPublic(BaseModel):
    position: int = Field(description="0-based manifest row (the manifest's row is position + 1)")
    file: str
    side: Side
    serial: str
    station: str | None
    operator: str | None
    lot: str | None
    inspection_id: str | None
    state: InspectionState | Literal["refused"] | None
    verdict: InspectionVerdict | None
    progress: float = Field(ge=0, le=1)
    problem: dict[str, Any] | None = Field(
        description="Why the scan was refused, or the inspection's problem when rejected"
    )
    links: dict[str, str]


class BatchLinks(BaseModel):
    self: str
    report_csv: str
    report_pdf: str
    report_json: str
    tolerance_class: str


class BatchSummary(BaseModel):
    id: str
    class_revision: str
    state: BatchState
    source: Literal["multipart", "archive"]
    n_items: int
    progress: float = Field(ge=0, le=1, description="Share of items finished (0..1)")
    counts: BatchCounts
    created_at: dt.datetime
    accepted_at: dt.datetime | None
    completed_at: dt.datetime | None = Field(
        description="When the last item finished (the batch.completed event's time)"
    )
    links: BatchLinks


class BatchPublic(BatchSummary):
    items: list[BatchItemPublic]


class BatchesPublic(BaseModel):
    data: list[BatchSummary]
    count: int
    next_cursor: str | None = None
