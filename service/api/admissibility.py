"""Stateless admissibility checks (Problem (1))."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from service.api.common import OPERATOR, not_found, problems
from service.catalog import check_design
from service.deps import SessionDep
from service.problems import ProblemError
from service.schemas.classes import AdmissibilityRequest
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/admissibility-checks", tags=["admissibility"])


@router.post("", dependencies=OPERATOR, responses=problems(400, 404, 415))
def check_admissibility(body: AdmissibilityRequest, session: SessionDep) -> dict[str, Any]:
    """Run Problem (1) on a design document or a stored design; nothing is stored.
    Answers the core.mechanics.admissibility result tree (``admissible``, ``failures``, per-condition
    details). A design that is not admissible is a completed check (200), not an error."""
    if (body.design is None) == (body.design_id is None):
        raise ProblemError(
            422,
            "validation",
            "Request validation failed",
            "invalid: design, design_id",
            errors=[
                {
                    "field": "design",
                    "pointer": "/design",
                    "message": "give exactly one of design, design_id",
                }
            ],
        )
    doc = body.design
    if body.design_id is not None:
        row = repo.get_design(session=session, design_id=body.design_id)
        if row is None:
            raise not_found("design", body.design_id)
        doc = row.document
    session.close()
    assert doc is not None
    return check_design(doc)
