"""First-start provisioning: the bootstrap admin key and the seed example (idempotent)."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from service.catalog import compute_class, ensure_part, register_design
from service.storage import repo
from service.storage.db import Database

__all__ = ["SEED_DESIGN_NAME", "SEED_PART_NAME", "bootstrap_admin", "seed_example"]

_log = logging.getLogger("jawqc.service")
SEED_PART_NAME = "seed"
SEED_DESIGN_NAME = "seed J_max (DESIGN.md §3)"


def bootstrap_admin(db: Database) -> str | None:
    """Create an admin key when the key table is empty; returns the plaintext once, else None."""
    with db.transaction() as s:
        if repo.count_api_keys(session=s) > 0:
            return None
        _, key = repo.create_api_key(session=s, name="bootstrap admin", role="admin")
    _log.info("bootstrap admin key created")
    return key


def seed_example(db: Database, path: Path) -> str | None:
    """Preload part, design and default tolerance class from ``path``; returns the class revision."""
    if not path.is_file():
        _log.warning("seed design not found; skipping", extra={"path": str(path)})
        return None
    doc = json.loads(path.read_text())
    with db.transaction() as s:
        part, _ = ensure_part(
            session=s, name=SEED_PART_NAME, description="Seed example part of DESIGN.md §3"
        )
        design, _ = register_design(session=s, part_id=part.id, name=SEED_DESIGN_NAME, doc=doc)
        tclass, created = compute_class(
            session=s, design=design, t_vertex=0.10, t_profile=0.10, scanner_sigma=None
        )
    if created:
        _log.info("seed tolerance class computed", extra={"revision": tclass.revision})
    return tclass.revision
