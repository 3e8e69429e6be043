"""Station use cases: register and change stations; what a station means for an upload.

A station (issue 12) is what an upload's ``station`` field names. Once a station with that
name is registered, its scanner ``sigma`` and ``registration_error`` replace the class's
scanner sigma for the inspection (:func:`scanner_of`), and both are recorded in the result.
An upload naming a station nobody registered keeps working as free text.

An operator key may be bound to a station (issue 14): its uploads are attributed to it, and
an upload naming another station is refused (:func:`attributed_station`), so the station of
an inspection can be trusted for audit and SPC.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service.problems import ProblemError, not_found
from service.schemas.stations import StationCreate, StationUpdate
from service.storage import repo
from service.storage.db import Database
from service.storage.models import StationRow

__all__ = [
    "StationScanner",
    "attributed_station",
    "create_station",
    "fixture_missing",
    "scanner_of",
    "update_station",
]


def create_station(*, db: Database, body: StationCreate) -> StationRow:
    """A new station; the name is unique (409 ``conflict`` when taken)."""
    try:
        with db.transaction() as s:
            return repo.create_station(
                session=s,
                name=body.name,
                description=body.description,
                sigma=body.sigma,
                registration_error=body.registration_error,
                fixture=None if body.fixture is None else body.fixture.model_dump(),
            )
    except IntegrityError:
        raise _taken(body.name) from None


def update_station(*, db: Database, station_id: str, body: StationUpdate) -> StationRow:
    """Change the fields the request carries (404 when there is no such station, 409 when
    the new name is taken). ``name`` and ``description`` cannot be null."""
    changes: dict[str, Any] = {}
    for field in body.model_fields_set:
        value = getattr(body, field)
        if field in ("name", "description") and value is None:
            raise ProblemError(
                422,
                "validation",
                "Request validation failed",
                f"invalid: {field}",
                errors=[{"field": field, "pointer": f"/{field}", "message": "cannot be null"}],
            )
        changes[field] = value.model_dump() if field == "fixture" and value is not None else value
    try:
        with db.transaction() as s:
            row = repo.update_station(session=s, station_id=station_id, changes=changes)
    except IntegrityError:
        raise _taken(str(changes.get("name"))) from None
    if row is None:
        raise not_found("station", station_id)
    return row


def _taken(name: str) -> ProblemError:
    return ProblemError(409, "conflict", "Conflict", f"a station named {name!r} exists")


def attributed_station(
    *, session: Session, api_key_id: str | None, named: str | None
) -> str | None:
    """The station an upload is attributed to: the key's bound station when it has one (an
    upload naming another station is a 422), else the name the upload gave (free text)."""
    if api_key_id is None:
        return named
    bound = repo.station_of_key(session=session, key_id=api_key_id)
    if bound is None:
        return named
    if named is not None and named != bound.name:
        raise ProblemError(
            422,
            "validation",
            "Request validation failed",
            "invalid: station",
            errors=[
                {
                    "field": "station",
                    "pointer": "/station",
                    "message": f"this key is bound to station {bound.name!r}; it cannot upload "
                    f"for {named!r}",
                }
            ],
        )
    return bound.name


@dataclass(frozen=True, slots=True)
class StationScanner:
    """The scanner properties an inspection runs with (recorded as the result's ``scanner``).

    ``sigma`` (None: the class's) and ``registration_error`` (None: 0) are the station's,
    mm; the fits use the sigma per point and the registration error as its own budget term
    (issue 12); :meth:`combined_with` is their quadrature sum (the one-number summary).
    ``fixture`` is the station's calibrated fixture document (None: none), the alignment's
    fallback before the best fit (core.scan.alignment).
    """

    station: str
    sigma: float | None
    registration_error: float | None
    fixture: dict[str, Any] | None = None

    def combined_with(self, class_sigma: float) -> float:
        """The 1-sigma point error of this station's scans: its sigma (or the class's) and its
        multi-view registration error combined in quadrature (independent errors), mm."""
        base = class_sigma if self.sigma is None else self.sigma
        return math.hypot(base, self.registration_error or 0.0)


def scanner_of(*, session: Session, station: str | None) -> StationScanner | None:
    """The registered station an inspection names, as scanner properties; None when the
    upload names no station or an unregistered one (the class's sigma applies)."""
    if station is None:
        return None
    row = repo.get_station_by_name(session=session, name=station)
    if row is None:
        return None
    return StationScanner(
        station=row.name,
        sigma=row.sigma,
        registration_error=row.registration_error,
        fixture=row.fixture,
    )


def fixture_missing(station: str | None) -> ProblemError:
    """422 for ``alignment=fixture`` when the inspection's station has no fixture frame (in the
    request, before anything is stored; in the job, when the station lost it meanwhile)."""
    why = (
        "the upload names no station"
        if station is None
        else f"station {station!r} is not registered or has no fixture document"
    )
    return ProblemError(
        422,
        "validation",
        "Request validation failed",
        "invalid: alignment",
        errors=[
            {
                "field": "alignment",
                "pointer": "/alignment",
                "message": f"alignment 'fixture' needs the station's fixture frame: {why}; "
                "register it (PATCH /v1/stations/{id} fixture) or use datum or best-fit",
            }
        ],
    )
