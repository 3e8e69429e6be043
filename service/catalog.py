"""Use cases of the catalogue (parts, designs, classes) shared by the API and the seed.

These call core exactly once per operation and store the results through
service.storage.repo. Two kinds, following the session rule of :mod:`service.deps`:

* the API's writes (:func:`create_part`, :func:`create_design`, :func:`create_class`) take
  the :class:`~service.storage.db.Database` and open their own transactions (the CPU work of
  Problem (2) runs outside any transaction);
* the building blocks (:func:`ensure_part`, :func:`register_design`, :func:`save_class`,
  :func:`compute_class`) take ``*, session``: their caller (the seed, or the functions above)
  owns the transaction.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from service.jobs.tasks import jsonable
from service.problems import ProblemError, not_found
from service.schemas.designs import canonical_design
from service.storage import repo
from service.storage.db import Database
from service.storage.models import DesignRow, PartRow, ToleranceClassRow

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = [
    "check_design",
    "compute_class",
    "create_class",
    "create_design",
    "create_part",
    "effective_sigma",
    "ensure_part",
    "make_class",
    "register_design",
    "save_class",
]


# --- the API's writes (own transactions) -----------------------------------------------------


def create_part(*, db: Database, name: str, description: str = "") -> PartRow:
    """A new part; the name is unique (409 ``conflict`` when taken)."""
    try:
        with db.transaction() as s:
            return repo.create_part(session=s, name=name, description=description)
    except IntegrityError:
        raise ProblemError(409, "conflict", "Conflict", f"a part named {name!r} exists") from None


def create_design(
    *, db: Database, part_id: str, name: str, doc: dict[str, Any]
) -> tuple[DesignRow, bool]:
    """Store a design of a stored part (404 when there is no such part); returns (row, created).

    The same content is stored once per part: a concurrent identical post that wins the race
    is answered with its row.
    """
    for attempt in (1, 2):
        try:
            with db.transaction() as s:
                if repo.get_part(session=s, part_id=part_id) is None:
                    raise not_found("part", part_id)
                return register_design(session=s, part_id=part_id, name=name, doc=doc)
        except IntegrityError:
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def create_class(
    *,
    db: Database,
    design_id: str,
    t_vertex: float,
    t_profile: float,
    scanner_sigma: float | None,
) -> tuple[ToleranceClassRow, bool]:
    """Find or compute-and-store the tolerance class of a stored design; returns (row, created).

    404 when there is no such design. The design is read in a short session, Problem (2) runs
    outside any transaction, and the class is stored in its own; a concurrent identical create
    that stores first is answered with its row.
    """
    sigma = effective_sigma(scanner_sigma)
    with db.session() as s:
        design = repo.get_design(session=s, design_id=design_id)
        if design is None:
            raise not_found("design", design_id)
        found = repo.find_class_by_params(
            session=s,
            design_id=design.id,
            t_vertex=t_vertex,
            t_profile=t_profile,
            scanner_sigma=sigma,
        )
        doc = design.document
    if found is not None:
        return found, False
    tc = make_class(doc, t_vertex=t_vertex, t_profile=t_profile, scanner_sigma=sigma)
    try:
        with db.transaction() as s:
            return save_class(
                session=s,
                design_id=design_id,
                tc=tc,
                t_vertex=t_vertex,
                t_profile=t_profile,
                scanner_sigma=sigma,
            )
    except IntegrityError:  # a concurrent identical create stored it first
        with db.session() as s:
            row = repo.get_class(session=s, revision=tc.revision)
        if row is None:
            raise
        return row, False


# --- stateless checks and building blocks (the caller's session and transaction) ---------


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
) -> ToleranceClass:
    """Problem (2) on a stored design document (CPU work; call outside any transaction)."""
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    tc = tolerance_class(
        parse_design(doc), t_vertex=t_vertex, t_profile=t_profile, scanner_sigma=scanner_sigma
    )
    if tc.self_check_ok is False:  # never store a class that promises more than it admits
        raise ProblemError(
            422,
            "class-self-check",
            "Tolerance class failed its self-check",
            str(tc.self_check_reason),
        )
    return tc


def save_class(
    *,
    session: Session,
    design_id: str,
    tc: ToleranceClass,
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
