"""Stations: a scanning station's name, its scanner's properties and its fixture frame.

``name`` is what an upload's ``station`` field names. ``sigma`` and ``registration_error``
(mm, 1 sigma) override the tolerance class's scanner sigma for that station's uploads; the
``fixture`` document (issue 12) is the calibrated transform from the jaw frame W
(DESIGN.md §2) to scanner coordinates with its standard uncertainties, validated here (a
rigid transform) and stored for the pipeline's fixture alignment.
"""

from __future__ import annotations

import datetime as dt
import math

from pydantic import BaseModel, Field, field_validator

from service.schemas.common import Links, Strict
from service.storage.models import StationRow

__all__ = [
    "FIXTURE_TOLERANCE",
    "Fixture",
    "StationCreate",
    "StationPublic",
    "StationUpdate",
    "StationsPublic",
]

#: |R^T R - I| entries, |det R - 1| and the last row's deviation from (0, 0, 0, 1) allowed in
#: a fixture transform (a calibration written with 9 significant digits passes, a scaled or
#: sheared matrix does not)
FIXTURE_TOLERANCE = 1e-6

_Sigma = Field(
    None, gt=0, le=10, description="mm (1 sigma); null: the tolerance class's scanner sigma"
)


class Fixture(Strict):
    """The calibrated fixture frame of a station (also the ``jawqc inspect --fixture`` file)."""

    scan_from_jaw: list[list[float]] = Field(
        description="4x4 row-major rigid transform, mm: jaw frame W -> scanner coordinates",
        min_length=4,
        max_length=4,
    )
    u_translation_mm: float = Field(ge=0, le=10, description="standard uncertainty, mm")
    u_rotation_deg: float = Field(ge=0, le=10, description="standard uncertainty, degrees")

    @field_validator("scan_from_jaw")
    @classmethod
    def _rigid(cls, m: list[list[float]]) -> list[list[float]]:
        if any(len(row) != 4 for row in m):
            raise ValueError(f"must be 4x4, got rows of {[len(r) for r in m]} entries")
        if not all(math.isfinite(x) for row in m for x in row):
            raise ValueError("entries must be finite")
        last = m[3]
        if max(abs(a - b) for a, b in zip(last, (0.0, 0.0, 0.0, 1.0), strict=True)) > (
            FIXTURE_TOLERANCE
        ):
            raise ValueError(f"the last row must be 0 0 0 1, got {last}")
        r = [row[:3] for row in m[:3]]
        for i in range(3):
            for j in range(3):
                dot = sum(r[k][i] * r[k][j] for k in range(3))
                if abs(dot - (1.0 if i == j else 0.0)) > FIXTURE_TOLERANCE:
                    raise ValueError(
                        "the rotation part is not orthonormal (R^T R differs from I by "
                        f"{abs(dot - (1.0 if i == j else 0.0)):.3g} at [{i}][{j}])"
                    )
        det = (
            r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0])
        )
        if abs(det - 1.0) > FIXTURE_TOLERANCE:
            raise ValueError(f"the rotation part is a reflection (det {det:.6g}, need +1)")
        return m


class StationCreate(Strict):
    name: str = Field(min_length=1, max_length=200, description="what an upload's station names")
    description: str = Field("", max_length=2000)
    sigma: float | None = _Sigma
    registration_error: float | None = Field(
        None, ge=0, le=10, description="multi-view registration error, mm (1 sigma)"
    )
    fixture: Fixture | None = None


class StationUpdate(Strict):
    """Only the fields present change; ``null`` clears sigma, registration_error, fixture."""

    name: str | None = Field(None, min_length=1, max_length=200)
    description: str | None = Field(None, max_length=2000)
    sigma: float | None = _Sigma
    registration_error: float | None = Field(None, ge=0, le=10)
    fixture: Fixture | None = None


class StationPublic(BaseModel):
    id: str
    name: str
    description: str
    sigma: float | None
    registration_error: float | None
    fixture: Fixture | None
    created_at: dt.datetime
    updated_at: dt.datetime
    links: Links

    @classmethod
    def from_row(cls, row: StationRow) -> StationPublic:
        return cls(
            id=row.id,
            name=row.name,
            description=row.description,
            sigma=row.sigma,
            registration_error=row.registration_error,
            fixture=None if row.fixture is None else Fixture.model_validate(row.fixture),
            created_at=row.created_at,
            updated_at=row.updated_at,
            links=Links(self=f"/v1/stations/{row.id}"),
        )


class StationsPublic(BaseModel):
    data: list[StationPublic]
    count: int
    next_cursor: str | None = None
