"""Shared fixtures: the canonical seed corpus (samples/seed, MECHANICS.md §13).

Other engineers may add fixtures here by small edits.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from core.mechanics.design import Design, parse_design
from core.tolerances import DEFAULT_TOL, Tolerances

ROOT = Path(__file__).resolve().parents[1]
SEED_DIR = ROOT / "samples" / "seed"


@pytest.fixture(scope="session")
def seed_doc() -> dict[str, Any]:
    """The identified-contacts seed design JSON (A, A' not declared)."""
    doc: dict[str, Any] = json.loads((SEED_DIR / "design.json").read_text())
    return doc


@pytest.fixture(scope="session")
def seed_design() -> Design:
    """The canonical seed J_max, contacts identified (MECHANICS.md §13 (a))."""
    return parse_design((SEED_DIR / "design.json").read_text())


@pytest.fixture(scope="session")
def seed_paper_design() -> Design:
    """The seed with the paper's labels A = a2, A' = a6 declared (MECHANICS.md §13 (b))."""
    return parse_design((SEED_DIR / "design-paper-labels.json").read_text())


@pytest.fixture(scope="session")
def strict_tol() -> Tolerances:
    """Tolerances with the expensive self-checks on (STYLE.md §20)."""
    return DEFAULT_TOL.replace(strict=True)
