"""Tolerance classes: computed on create (Problem (2)), immutable revisions, pictures."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query, Request, Response, status

from service import catalog
from service.api.common import ENGINEER, OPERATOR, list_page, not_found, problems
from service.api.downloads import download, download_content
from service.deps import RuntimeDep, SessionDep
from service.figures_adapter import class_figure_svg, toppling_graph_svg
from service.schemas.classes import (
    AffectedInspection,
    SupersessionPublic,
    ToleranceClassCreate,
    ToleranceClassesPublic,
    ToleranceClassPublic,
)
from service.storage import repo

__all__ = ["router"]

router = APIRouter(prefix="/tolerance-classes", tags=["tolerance-classes"])

_SVG = download_content("image/svg+xml", "SVG picture")


@router.post(
    "",
    response_model=ToleranceClassPublic,
    status_code=status.HTTP_201_CREATED,
    dependencies=ENGINEER,
    responses={
        **problems(400, 404, 415),
        200: {"description": "This class revision was already stored"},
    },
)
def create_tolerance_class(
    body: ToleranceClassCreate, rt: RuntimeDep, response: Response
) -> ToleranceClassPublic:
    """Compute the tolerance class [J_min, J_max] of a stored design (core.mechanics.tolerance_class).
    A class is identified by its content hash (``revision``) and never changes; computing the
    same class again answers 200 with the stored revision."""
    row, created = catalog.create_class(
        db=rt.db,
        design_id=body.design_id,
        t_vertex=body.t_vertex,
        t_profile=body.t_profile,
        scanner_sigma=body.scanner_sigma,
    )
    if not created:
        response.status_code = status.HTTP_200_OK
    response.headers["Location"] = f"/v1/tolerance-classes/{row.revision}"
    return ToleranceClassPublic.from_row(row)


@router.get("", response_model=ToleranceClassesPublic, dependencies=OPERATOR, responses=problems())
def list_tolerance_classes(
    session: SessionDep,
    design_id: str | None = None,
    part_id: str | None = None,
    cursor: str | None = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 50,
) -> ToleranceClassesPublic:
    return list_page(
        ToleranceClassesPublic,
        ToleranceClassPublic.from_row,
        lambda: repo.list_classes(
            session=session, design_id=design_id, part_id=part_id, cursor=cursor, limit=limit
        ),
    )


@router.get(
    "/{revision}",
    response_model=ToleranceClassPublic,
    dependencies=OPERATOR,
    responses=problems(404),
)
def get_tolerance_class(revision: str, session: SessionDep) -> ToleranceClassPublic:
    row = repo.get_class(session=session, revision=revision)
    if row is None:
        raise not_found("tolerance class", revision)
    return ToleranceClassPublic.from_row(row)


@router.get(
    "/{revision}/supersession",
    response_model=SupersessionPublic,
    dependencies=OPERATOR,
    responses=problems(404),
)
def get_supersession(
    revision: str,
    session: SessionDep,
    limit: Annotated[int, Query(ge=1, le=5000)] = 500,
) -> SupersessionPublic:
    """A revision superseded by a later mechanics version (``jawqc classes verify`` or the
    re-check at service start): its replacement with both lambda_max, and the inspections
    judged against it. 404 when the revision does not exist or is not superseded."""
    row = repo.get_class(session=session, revision=revision)
    if row is None:
        raise not_found("tolerance class", revision)
    if row.superseded_by is None:
        raise not_found("supersession of tolerance class", revision)
    new = repo.get_class(session=session, revision=row.superseded_by)
    judged = repo.inspections_judged_against(session=session, revision=revision)
    return SupersessionPublic(
        revision=revision,
        superseded_by=row.superseded_by,
        superseded_at=row.superseded_at,
        lambda_max=row.lambda_max,
        binding=row.binding,
        new_lambda_max=None if new is None else new.lambda_max,
        new_binding=None if new is None else new.binding,
        inspections_count=len(judged),
        inspections=[
            AffectedInspection(id=i, serial=s, side=d, verdict=v, created_at=c)
            for i, s, d, v, c in judged[:limit]
        ],
        links={
            "self": f"/v1/tolerance-classes/{revision}/supersession",
            "revision": f"/v1/tolerance-classes/{revision}",
            "superseded_by": f"/v1/tolerance-classes/{row.superseded_by}",
            "inspections": f"/v1/inspections?class_revision={revision}",
        },
    )


@router.get(
    "/{revision}/toppling-graph.svg",
    response_class=Response,
    dependencies=OPERATOR,
    responses={**problems(404), **_SVG},
)
def get_toppling_graph(revision: str, request: Request, session: SessionDep) -> Response:
    """The toppling graph of J_max (MECHANICS.md; rendered by service.figures)."""
    return _immutable_svg(request, toppling_graph_svg(revision, _class_doc(session, revision)))


@router.get(
    "/{revision}/figure.svg",
    response_class=Response,
    dependencies=OPERATOR,
    responses={**problems(404), **_SVG},
)
def get_class_figure(revision: str, request: Request, session: SessionDep) -> Response:
    """J_max and J_min of the class with the part at final grasp."""
    return _immutable_svg(request, class_figure_svg(revision, _class_doc(session, revision)))


def _immutable_svg(request: Request, svg: bytes) -> Response:
    """An SVG answer cached for good: a class revision never changes."""
    headers = {"Cache-Control": "public, max-age=31536000, immutable"}
    return download(request, svg, "image/svg+xml", headers)


def _class_doc(session: SessionDep, revision: str) -> dict[str, Any]:
    """The stored class document; the session ends here (drawing it is CPU work)."""
    row = repo.get_class(session=session, revision=revision)
    if row is None:
        raise not_found("tolerance class", revision)
    doc = row.document
    session.close()
    return doc
