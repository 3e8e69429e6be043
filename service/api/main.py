"""Router aggregation: ``root_router`` (operations + page, no key) and ``api_router`` (/v1, the
polled reads first); ``api_doc_router`` lists the /v1 routes in the order of the contract."""

from __future__ import annotations

from fastapi import APIRouter

from service.api import (
    admissibility,
    batches,
    classes,
    design_syntheses,
    designs,
    health,
    inspections,
    jobs,
    keys,
    parts,
    reports,
    spc,
    stations,
    web,
    webhooks,
)

__all__ = ["DOCUMENTED", "api_doc_router", "api_router", "root_router"]

root_router = APIRouter()
root_router.include_router(health.router)
root_router.include_router(web.router)

#: the /v1 routers in the order the contract lists them (openapi.yaml is built from these)
DOCUMENTED = (
    parts.router,
    designs.router,
    design_syntheses.router,
    classes.router,
    admissibility.router,
    inspections.router,
    reports.router,
    batches.router,
    spc.router,
    jobs.router,
    stations.router,
    keys.router,
    webhooks.router,
)
#: tried first when a request is routed: the router matches candidates in order and each
#: miss costs (docs/benchmarks.md, "reading one inspection, the CPU budget"); these are the
#: reads stations and MES systems poll. No path of theirs is another router's.
_HOT = (inspections.router, jobs.router)

api_router = APIRouter()
for _r in (*_HOT, *(r for r in DOCUMENTED if r not in _HOT)):
    api_router.include_router(_r)

#: the same routes in the documented order, for the OpenAPI document only
api_doc_router = APIRouter()
for _r in DOCUMENTED:
    api_doc_router.include_router(_r)
