"""Router aggregation: ``root_router`` (operations + page, no key) and ``api_router`` (/v1)."""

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

__all__ = ["api_router", "root_router"]

root_router = APIRouter()
root_router.include_router(health.router)
root_router.include_router(web.router)

api_router = APIRouter()
for _r in (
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
):
    api_router.include_router(_r)
