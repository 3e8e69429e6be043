"""Inspections (scan uploads) and their jobs."""

from __future__ import annotations

import datetime as dt
from typing import Any, Literal

from pydantic import BaseModel, Field

from service.schemas.common import Links, Strict
from service.storage.models import InspectionRow, JobRow, ScanRow

__all__ = [
    "SCAN_FORMATS",
    "InspectionMetadata",
    "InspectionPublic",
    "InspectionsPublic",
    "JobPublic",
    "ScanFormat",
    "ScanInfo",
]

ScanFormat = Literal["ply", "pcd", "xyz", "pts", "stl", "obj"]
SCAN_FORMATS: tuple[str, ...] = ("ply", "pcd", "xyz", "pts", "stl", "obj")
Side = Literal["right", "left"]
_Text = Field(None, min_length=1, max_length=200)


class InspectionMetadata(Strict):
    """Metadata of an upload (multipart form fields, or query parameters with a raw body)."""

    class_revision: str = Field(min_length=1, max_length=64)
    side: Side
    serial: str | None = _Text
    station: str | None = _Text
    operator: str | None = _Text
    format: ScanFormat | None = Field(None, description="Scan format; default from the file name.")


class ScanInfo(BaseModel):
    sha256: str
    size: int
    format: str
    n_points: int

    @classmethod
    def from_row(cls, row: ScanRow) -> ScanInfo:
        return cls(sha256=row.sha256, size=row.size, format=row.format, n_points=row.n_points)


class InspectionPublic(BaseModel):
    id: str
    state: Literal["queued", "running", "completed", "rejected"]
    verdict: Literal["pass", "fail", "inconclusive"] | None
    class_revision: str
    side: Side
    serial: str | None
    station: str | None
    operator: str | None
    filename: str | None
    scan: ScanInfo
    synchronous: bool
    job_id: str | None
    result: dict[str, Any] | None = Field(
        description="core.scan.pipeline InspectionResult.to_dict()."
    )
    problem: dict[str, Any] | None = Field(description="RFC 9457 document when rejected.")
    fit_seconds: float | None
    created_at: dt.datetime
    completed_at: dt.datetime | None
    links: Links

    @classmethod
    def from_rows(cls, row: InspectionRow, scan: ScanRow, job: JobRow | None) -> InspectionPublic:
        base = f"/v1/inspections/{row.id}"
        links: dict[str, str] = {
            "scan": f"{base}/scan",
            "overlay": f"{base}/overlay.svg",
            "tolerance_class": f"/v1/tolerance-classes/{row.class_revision}",
        }
        if job is not None:
            links["job"] = f"/v1/jobs/{job.id}"
        return cls(
            id=row.id,
            state=row.state,  # type: ignore[arg-type]
            verdict=row.verdict,  # type: ignore[arg-type]
            class_revision=row.class_revision,
            side=row.side,  # type: ignore[arg-type]
            serial=row.serial,
            station=row.station,
            operator=row.operator,
            filename=row.filename,
            scan=ScanInfo.from_row(scan),
            synchronous=row.synchronous,
            job_id=job.id if job is not None else None,
            result=row.result,
            problem=row.problem,
            fit_seconds=row.fit_seconds,
            created_at=row.created_at,
            completed_at=row.completed_at,
            links=Links(self=base, **links),
        )


class InspectionsPublic(BaseModel):
    data: list[InspectionPublic]
    count: int
    next_cursor: str | None = None


class JobPublic(BaseModel):
    id: str
    kind: str
    state: Literal["queued", "running", "succeeded", "failed"]
    progress: float = Field(ge=0, le=1)
    stage: str
    attempts: int
    inspection_id: str | None
    created_at: dt.datetime
    started_at: dt.datetime | None
    finished_at: dt.datetime | None
    links: Links

    @classmethod
    def from_row(cls, row: JobRow) -> JobPublic:
        extra = {"inspection": f"/v1/inspections/{row.inspection_id}"} if row.inspection_id else {}
        return cls(
            id=row.id,
            kind=row.kind,
            state=row.state,  # type: ignore[arg-type]
            progress=row.progress,
            stage=row.stage,
            attempts=row.attempts,
            inspection_id=row.inspection_id,
            created_at=row.created_at,
            started_at=row.started_at,
            finished_at=row.finished_at,
            links=Links(self=f"/v1/jobs/{row.id}", **extra),
        )
