"""Parts."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response, status

from service import catalog
from service.api.common import ENGINEER, OPERATOR, list_page, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.parts import PartCreate, PartPublic, PartsPublic
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/parts", tags=["parts"])


@router.post(
    "",
    response_model=PartPublic,
    status_code=status.HTTP_201_CREATED,
    dependencies=ENGINEER,
    responses=problems(400, 409, 415),
)
def create_part(body: PartCreate, rt: RuntimeDep, response: Response) -> PartPublic:
    """Create a part (the name is unique: 409 when taken)."""
    row = catalog.create_part(db=rt.db, name=body.name, description=body.description)
    response.headers["Location"] = f"/v1/parts/{row.id}"
    return PartPublic.from_row(row)


@router.get("", response_model=PartsPublic, dependencies=OPERATOR, responses=problems())
def list_parts(
    session: SessionDep,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> PartsPublic:
    return list_page(
        PartsPublic,
        PartPublic.from_row,
        lambda: repo.list_parts(session=session, cursor=cursor, limit=limit),
    )


@router.get("/{part_id}", response_model=PartPublic, dependencies=OPERATOR, responses=problems(404))
def get_part(part_id: str, session: SessionDep) -> PartPublic:
    row = repo.get_part(session=session, part_id=part_id)
    if row is None:
        raise not_found("part", part_id)
    return PartPublic.from_row(row)
