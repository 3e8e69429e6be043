"""Use cases of the catalogue (parts, designs, classes) shared by the API and the seed.

These call core exactly once per operation and store the results through
service.storage.repo; callers own the transaction.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from service.jobs.tasks import jsonable
from service.schemas.designs import canonical_design
from service.storage import repo
from service.storage.models import DesignRow, PartRow, ToleranceClassRow

__all__ = [
    "check_design",
    "compute_class",
    "effective_sigma",
    "ensure_part",
    "make_class",
    "register_design",
    "save_class",
]


def check_design(doc: dict[str, Any]) -> dict[str, Any]:
    """Problem (1) on a design document: core.mechanics.admissibility tree (DesignError when malformed)."""
    from core.mechanics.admissibility import check_admissible

    design, _, _ = canonical_design(doc)
    out: dict[str, Any] = jsonable(check_admissible(design).to_dict())
    return out


def ensure_part(*, session: Session, name: str, description: str = "") -> tuple[PartRow, bool]:
    row = repo.get_part_by_name(session=session, name=name)
    if row is not None:
        return row, False
    return repo.create_part(session=session, name=name, description=description), True


def register_design(
    *, session: Session, part_id: str, name: str, doc: dict[str, Any]
) -> tuple[DesignRow, bool]:
    """Parse, validate (Problem (1)) and store a design; the same content is stored once per part."""
    from core.mechanics.admissibility import check_admissible

    design, norm, digest = canonical_design(doc)
    found = repo.find_design_by_digest(session=session, part_id=part_id, digest=digest)
    if found is not None:
        return found, False
    res = check_admissible(design)
    row = repo.create_design(
        session=session,
        part_id=part_id,
        name=name,
        digest=digest,
        document=norm,
        admissible=bool(res.admissible),
        failures=list(res.failures),
    )
    return row, True


def effective_sigma(scanner_sigma: float | None) -> float:
    from core.tolerances import DEFAULT_TOL

    return float(DEFAULT_TOL.scanner_sigma if scanner_sigma is None else scanner_sigma)


def make_class(
    doc: dict[str, Any], *, t_vertex: float, t_profile: float, scanner_sigma: float
) -> Any:
    """Problem (2) on a stored design document (CPU work; call outside any transaction)."""
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    return tolerance_class(
        parse_design(doc), t_vertex=t_vertex, t_profile=t_profile, scanner_sigma=scanner_sigma
    )


def save_class(
    *,
    session: Session,
    design_id: str,
    tc: Any,
    t_vertex: float,
    t_profile: float,
    scanner_sigma: float,
) -> tuple[ToleranceClassRow, bool]:
    """Store a computed class unless its revision (or parameter set) is already stored."""
    existing = repo.get_class(session=session, revision=tc.revision) or repo.find_class_by_params(
        session=session,
        design_id=design_id,
        t_vertex=t_vertex,
        t_profile=t_profile,
        scanner_sigma=scanner_sigma,
    )
    if existing is not None:
        return existing, False
    row = repo.store_class(
        session=session,
        design_id=design_id,
        revision=tc.revision,
        t_vertex=t_vertex,
        t_profile=t_profile,
        scanner_sigma=scanner_sigma,
        lambda_max=None if tc.lambda_max is None else float(tc.lambda_max),
        binding=tc.binding,
        document=jsonable(tc.to_dict()),
    )
    return row, True


def compute_class(
    *,
    session: Session,
    design: DesignRow,
    t_vertex: float,
    t_profile: float,
    scanner_sigma: float | None,
) -> tuple[ToleranceClassRow, bool]:
    """Find or compute-and-store the class of a design (seed; holds the caller's transaction)."""
    sigma = effective_sigma(scanner_sigma)
    found = repo.find_class_by_params(
        session=session,
        design_id=design.id,
        t_vertex=t_vertex,
        t_profile=t_profile,
        scanner_sigma=sigma,
    )
    if found is not None:
        return found, False
    tc = make_class(design.document, t_vertex=t_vertex, t_profile=t_profile, scanner_sigma=sigma)
    return save_class(
        session=session,
        design_id=design.id,
        tc=tc,
        t_vertex=t_vertex,
        t_profile=t_profile,
        scanner_sigma=sigma,
    )
