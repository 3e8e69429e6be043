"""Stations (engineer to write, operator to read): what an upload's ``station`` names."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response, status

from service import stations
from service.api.common import ENGINEER, OPERATOR, list_page, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.stations import (
    StationCreate,
    StationPublic,
    StationsPublic,
    StationUpdate,
)
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/stations", tags=["stations"])


@router.post(
    "",
    response_model=StationPublic,
    status_code=status.HTTP_201_CREATED,
    dependencies=ENGINEER,
    responses=problems(400, 409, 415),
)
def create_station(body: StationCreate, rt: RuntimeDep, response: Response) -> StationPublic:
    """Register a station (the name is unique: 409 when taken). From now on uploads naming it
    are inspected with its scanner sigma and registration error."""
    row = stations.create_station(db=rt.db, body=body)
    response.headers["Location"] = f"/v1/stations/{row.id}"
    return StationPublic.from_row(row)


@router.get("", response_model=StationsPublic, dependencies=OPERATOR, responses=problems())
def list_stations(
    session: SessionDep,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> StationsPublic:
    return list_page(
        StationsPublic,
        StationPublic.from_row,
        lambda: repo.list_stations(session=session, cursor=cursor, limit=limit),
    )


@router.get(
    "/{station_id}", response_model=StationPublic, dependencies=OPERATOR, responses=problems(404)
)
def get_station(station_id: str, session: SessionDep) -> StationPublic:
    row = repo.get_station(session=session, station_id=station_id)
    if row is None:
        raise not_found("station", station_id)
    return StationPublic.from_row(row)


@router.patch(
    "/{station_id}",
    response_model=StationPublic,
    dependencies=ENGINEER,
    responses=problems(400, 404, 409, 415),
)
def update_station(station_id: str, body: StationUpdate, rt: RuntimeDep) -> StationPublic:
    """Change the fields given (``null`` clears sigma, registration_error or fixture).
    Inspections already made keep the scanner values recorded in their result."""
    return StationPublic.from_row(
        stations.update_station(db=rt.db, station_id=station_id, body=body)
    )
