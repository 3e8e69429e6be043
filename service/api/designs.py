"""Jaw designs (validated by core on create; immutable)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response, status

from service import catalog
from service.api.common import ENGINEER, OPERATOR, list_page, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.designs import DesignCreate, DesignPublic, DesignsPublic
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/designs", tags=["designs"])


@router.post(
    "",
    response_model=DesignPublic,
    status_code=status.HTTP_201_CREATED,
    dependencies=ENGINEER,
    responses={
        **problems(400, 404, 415),
        200: {"description": "The same design was already stored"},
    },
)
def create_design(body: DesignCreate, rt: RuntimeDep, response: Response) -> DesignPublic:
    """Store a nominal design J_max of a part. The design is parsed by core (422 naming the
    field as a JSON pointer when malformed) and checked for admissibility (Problem (1));
    posting identical content again answers 200 with the stored design."""
    row, created = catalog.create_design(
        db=rt.db, part_id=body.part_id, name=body.name, doc=body.design
    )
    if not created:
        response.status_code = status.HTTP_200_OK
    response.headers["Location"] = f"/v1/designs/{row.id}"
    return DesignPublic.from_row(row)


@router.get("", response_model=DesignsPublic, dependencies=OPERATOR, responses=problems())
def list_designs(
    session: SessionDep,
    part_id: str | None = None,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> DesignsPublic:
    return list_page(
        DesignsPublic,
        DesignPublic.from_row,
        lambda: repo.list_designs(session=session, part_id=part_id, cursor=cursor, limit=limit),
    )


@router.get(
    "/{design_id}", response_model=DesignPublic, dependencies=OPERATOR, responses=problems(404)
)
def get_design(design_id: str, session: SessionDep) -> DesignPublic:
    row = repo.get_design(session=session, design_id=design_id)
    if row is None:
        raise not_found("design", design_id)
    return DesignPublic.from_row(row)
