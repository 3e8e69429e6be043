"""J_max synthesis from a part (issue 15): ``POST /v1/design-syntheses`` and its resource.

Small parts are synthesized in the request (201 with the design and its class summary); larger
ones are queued as a job (202, ``Location: /v1/jobs/{id}``, ``Content-Location`` the synthesis
resource to poll). ``store: true`` saves the design as a design of the part
(``links.design``). A part with no admissible jaw is a 422 ``no-admissible-jaw`` problem naming
the requirement that cannot be met.
"""

from __future__ import annotations

from fastapi import APIRouter, status
from fastapi.responses import JSONResponse

from service import design_syntheses
from service.api.common import ENGINEER, not_found, problems
from service.deps import RuntimeDep, SessionDep
from service.schemas.syntheses import DesignSynthesisCreate, DesignSynthesisPublic

__all__ = ["router"]

router = APIRouter(prefix="/design-syntheses", tags=["designs"], dependencies=ENGINEER)

_LOC = {"description": "/v1/design-syntheses/{id}", "schema": {"type": "string"}}


@router.post(
    "",
    response_model=DesignSynthesisPublic,
    status_code=status.HTTP_201_CREATED,
    responses={
        **problems(400, 404, 415),
        201: {"description": "Synthesized in the request", "headers": {"Location": _LOC}},
        202: {
            "description": "Accepted as a job; `Location` is the job status resource",
            "model": DesignSynthesisPublic,
            "headers": {
                "Location": {"description": "/v1/jobs/{id}", "schema": {"type": "string"}},
                "Content-Location": _LOC,
            },
        },
    },
)
def create_synthesis(body: DesignSynthesisCreate, rt: RuntimeDep) -> JSONResponse:
    """Synthesize the maximal admissible jaw design J_max of a part (core.mechanics.synthesis):
    every returned design is admissible with its contacts identified, and comes with its
    tolerance class summary. Parts above `JAWQC_SYNTHESIS_SYNC_MAX_VERTICES` vertices run as a
    job. 422 `design-invalid` names the malformed field of the part document; 422
    `no-admissible-jaw` names the requirement no candidate design meets."""
    started = design_syntheses.start_synthesis(
        rt=rt, part_id=body.part_id, part=body.part, store=body.store, name=body.name
    )
    out = started.synthesis
    headers = {"Location": out.links.self}
    code = status.HTTP_201_CREATED
    if started.queued:
        headers = {"Location": f"/v1/jobs/{out.job_id}", "Content-Location": out.links.self}
        code = status.HTTP_202_ACCEPTED
    return JSONResponse(out.model_dump(mode="json"), status_code=code, headers=headers)


@router.get("/{synthesis_id}", response_model=DesignSynthesisPublic, responses=problems(404))
def get_synthesis(synthesis_id: str, session: SessionDep) -> DesignSynthesisPublic:
    """A synthesis: its state (queued, running, completed, failed), the design when found, or
    the problem (e.g. `no-admissible-jaw`)."""
    found = design_syntheses.find_synthesis(session=session, synthesis_id=synthesis_id)
    if found is None:
        raise not_found("design synthesis", synthesis_id)
    return found
