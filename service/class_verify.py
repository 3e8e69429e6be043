"""Re-check of stored tolerance-class revisions against the running mechanics (issue 10 item 2).

A revision is immutable: its content and revision hash never change. When the running
mechanics (``core.mechanics.MECHANICS_VERSION``) computes another class for the revision's
design and parameters, i.e. a different verdict, binding, or lambda_max beyond the resolution
tau_lambda of either computation, the new class is stored as a revision of its own and the old
one is marked ``superseded_by`` it; the inspections judged against the old revision are listed
(``GET /v1/tolerance-classes/{revision}/supersession``, ``jawqc classes verify``) so a quality
manager can see which jaws were passed against a wrong class. A revision whose recomputation
only differs within tau_lambda (or not at all) is recorded as verified by this version.

Each revision is verified once per mechanics version (``verified_mechanics``): new classes are
stored verified, so only revisions computed by an older version are re-checked. The service
runs this in a background thread after start (``ClassVerifier``; it never delays readiness,
``JAWQC_VERIFY_CLASSES_SECONDS`` bounds it); ``jawqc classes verify`` runs it on demand.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from sqlalchemy.exc import IntegrityError

from core.mechanics import MECHANICS_VERSION
from service.jobs.tasks import jsonable
from service.storage import repo
from service.storage.db import Database
from service.storage.models import utcnow

__all__ = ["ClassVerifier", "VerifyOutcome", "verify_pending", "verify_revision"]

_log = logging.getLogger("jawqc.classes")


@dataclass(frozen=True, slots=True)
class VerifyOutcome:
    """What the re-check of one revision found.

    status : "verified" (the running mechanics computes the same class), "superseded" (another
    class: ``new_revision`` replaces it), "skipped" (already superseded or verified by this
    version) or "error" (the recomputation failed; left unverified, retried next time).
    inspections : (id, serial, side, verdict, created_at ISO) judged against ``revision``
    (filled when superseded).
    """

    revision: str
    status: str
    new_revision: str | None = None
    lambda_max_old: float | None = None
    lambda_max_new: float | None = None
    binding_old: str | None = None
    binding_new: str | None = None
    message: str = ""
    inspections: list[tuple[str, str | None, str, str | None, str]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "revision": self.revision,
            "status": self.status,
            "new_revision": self.new_revision,
            "lambda_max_old": self.lambda_max_old,
            "lambda_max_new": self.lambda_max_new,
            "binding_old": self.binding_old,
            "binding_new": self.binding_new,
            "message": self.message,
            "inspections": [
                {"id": i, "serial": s, "side": d, "verdict": v, "created_at": c}
                for i, s, d, v, c in self.inspections
            ],
        }


def _same_class(doc: dict[str, Any], tc: Any) -> bool:
    """The stored class document and the recomputed class promise the same: same verdict and
    binding, lambda_max equal within the larger tau_lambda of the two computations."""
    if bool(doc.get("admissible")) != bool(tc.admissible) or doc.get("binding") != tc.binding:
        return False
    old, new = doc.get("lambda_max"), tc.lambda_max
    if old is None or new is None:
        return old is None and new is None
    tau = max(float(doc.get("tau_lambda") or 0.0), float(tc.tau_lambda))
    return abs(float(old) - float(new)) <= tau + 1e-12 * max(1.0, abs(float(old)))


def verify_revision(db: Database, revision: str) -> VerifyOutcome:
    """Re-check one stored revision with the running mechanics (see the module docstring)."""
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    with db.session() as s:
        row = repo.get_class(session=s, revision=revision)
        if row is None:
            return VerifyOutcome(revision, "error", message="no such revision")
        if row.superseded_by is not None or row.verified_mechanics == MECHANICS_VERSION:
            return VerifyOutcome(
                revision,
                "skipped",
                new_revision=row.superseded_by,
                lambda_max_old=row.lambda_max,
                binding_old=row.binding,
            )
        design = repo.get_design(session=s, design_id=row.design_id)
        params = (row.t_vertex, row.t_profile, row.scanner_sigma)
        old_doc = dict(row.document)
        old_lam, old_binding = row.lambda_max, row.binding
        design_doc = None if design is None else design.document
    if design_doc is None:
        return VerifyOutcome(revision, "error", message=f"design {row.design_id} is missing")
    try:  # CPU work, outside any transaction
        tc = tolerance_class(
            parse_design(design_doc),
            t_vertex=params[0],
            t_profile=params[1],
            scanner_sigma=params[2],
        )
    except Exception as exc:  # reported, the revision stays unverified (retried next time)
        return VerifyOutcome(
            revision,
            "error",
            lambda_max_old=old_lam,
            binding_old=old_binding,
            message=f"{type(exc).__name__}: {' '.join(str(exc).split())}",
        )
    new_lam = None if tc.lambda_max is None else float(tc.lambda_max)
    same = tc.revision == revision or _same_class(old_doc, tc)
    if not same and tc.self_check_ok is False:
        return VerifyOutcome(
            revision,
            "error",
            lambda_max_old=old_lam,
            lambda_max_new=new_lam,
            binding_old=old_binding,
            binding_new=tc.binding,
            message=str(tc.self_check_reason),
        )
    now = utcnow()
    try:
        with db.transaction() as s:
            row = repo.lock_class(session=s, revision=revision)
            if row is None or row.superseded_by is not None:  # another process got here first
                return VerifyOutcome(
                    revision, "skipped", new_revision=None if row is None else row.superseded_by
                )
            row.verified_mechanics, row.verified_at = MECHANICS_VERSION, now
            if same:
                return VerifyOutcome(
                    revision,
                    "verified",
                    lambda_max_old=old_lam,
                    lambda_max_new=new_lam,
                    binding_old=old_binding,
                    binding_new=tc.binding,
                )
            row.superseded_by, row.superseded_at = tc.revision, now
            s.flush()  # the old row leaves the "current" unique index before the new one enters
            if repo.get_class(session=s, revision=tc.revision) is None:
                repo.store_class(
                    session=s,
                    design_id=row.design_id,
                    revision=tc.revision,
                    t_vertex=params[0],
                    t_profile=params[1],
                    scanner_sigma=params[2],
                    lambda_max=new_lam,
                    binding=tc.binding,
                    document=jsonable(tc.to_dict()),
                )
            judged = repo.inspections_judged_against(session=s, revision=revision)
    except IntegrityError:  # a concurrent verifier stored the new revision first
        return VerifyOutcome(revision, "skipped")
    out = VerifyOutcome(
        revision,
        "superseded",
        new_revision=tc.revision,
        lambda_max_old=old_lam,
        lambda_max_new=new_lam,
        binding_old=old_binding,
        binding_new=tc.binding,
        inspections=[(i, sn, sd, v, c.isoformat()) for i, sn, sd, v, c in judged],
    )
    _log.warning(
        "tolerance class revision superseded",
        extra={
            "revision": revision,
            "superseded_by": tc.revision,
            "lambda_max_old": old_lam,
            "lambda_max_new": new_lam,
            "inspections": len(judged),
        },
    )
    return out


def verify_pending(
    db: Database, *, budget_seconds: float = math.inf, stop: threading.Event | None = None
) -> list[VerifyOutcome]:
    """Re-check every current revision not yet verified by the running mechanics, oldest first,
    until done, ``budget_seconds`` have passed or ``stop`` is set (the rest: next time)."""
    with db.session() as s:
        pending = repo.classes_to_verify(session=s, version=MECHANICS_VERSION)
    t0 = time.monotonic()
    out: list[VerifyOutcome] = []
    for rev in pending:
        if (stop is not None and stop.is_set()) or time.monotonic() - t0 > budget_seconds:
            break
        out.append(verify_revision(db, rev))
    return out


class ClassVerifier:
    """The start-up re-check in a daemon thread (readiness is not delayed)."""

    def __init__(self, db: Database, budget_seconds: float) -> None:
        self.db = db
        self.budget = budget_seconds
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.outcomes: list[VerifyOutcome] = []
        self.done = threading.Event()

    def start(self) -> None:
        if self.budget <= 0:
            self.done.set()
            return
        self._thread = threading.Thread(target=self._run, name="jawqc-class-verify", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self.outcomes = verify_pending(self.db, budget_seconds=self.budget, stop=self._stop)
            n_sup = sum(o.status == "superseded" for o in self.outcomes)
            if self.outcomes:
                _log.info(
                    "stored tolerance classes re-checked",
                    extra={"checked": len(self.outcomes), "superseded": n_sup},
                )
        except Exception:  # never take the service down; logged, retried at the next start
            _log.exception("re-check of stored tolerance classes failed")
        finally:
            self.done.set()

    def stop(self, timeout: float = 5.0) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
