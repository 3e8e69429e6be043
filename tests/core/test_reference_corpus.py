"""Fast vs brute-force reference on the cases of issue 10 item 7 (MECHANICS.md §11 contract).

Single-tip LENGTH bindings (the segment that ends at A or A' cut short, issue 10 item 1), a tip
ending within 0.1 mm of A or A' (around tol_on_edge), friction ranges containing 0, a scaled part
and a 100-vertex part. Each case compares the verdict, the failure codes, the λ_max binding and
λ_max itself to the reference's 1e-4 mm contract (scaled with the part, as the tolerances are).
These are evidence (the expected values are the reference's), not regression pins. The larger
parts (200-300 vertices) and the dense θ step are in benchmarks/accuracy_mechanics.py.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from core.mechanics.tolerance_class import tolerance_class
from tests.reference import reference_check
from tests.reference.corpus import (
    friction_from_zero,
    refined_design,
    scaled_design,
    single_tip_seed,
)
from tests.support.generators import build_jaws_for_part, random_convex_part

ROOT = Path(__file__).resolve().parents[2]
STEP = 0.25  # deg, reference sampling (the λ search does not depend on it for LENGTH bindings)
LAMBDA_CONTRACT_MM = 1e-4  # MECHANICS.md §11, for the seed's size (scaled with the part)


def _seed() -> dict[str, Any]:
    out: dict[str, Any] = json.loads((ROOT / "samples/seed/design.json").read_text())
    return out


def _cases() -> list[tuple[str, dict[str, Any], float]]:
    """(name, design, length scale k relative to the seed)."""
    seed = _seed()
    base = build_jaws_for_part(random_convex_part(19, n=8), 19)  # admitted by both
    big = refined_design(base, 100)
    assert big is not None
    return [
        ("single tip R2 10 mm (issue 10 item 1)", single_tip_seed(seed, "right", 10.0), 1.0),
        ("single tip L2 1 mm", single_tip_seed(seed, "left", 1.0), 1.0),
        ("tip 0.07 mm from A", single_tip_seed(seed, "right", 0.07), 1.0),
        ("tip 0.09 mm from A'", single_tip_seed(seed, "left", 0.09), 1.0),
        ("tip 0.04 mm from A (merged with A)", single_tip_seed(seed, "right", 0.04), 1.0),
        ("mu_gripper [0, 0.2]", friction_from_zero(seed, 0.2, None), 1.0),
        ("mu both [0, 5] (issue 10 item 4)", friction_from_zero(seed, 5.0, 5.0), 1.0),
        ("single tip R2 x 1e-3", scaled_design(single_tip_seed(seed, "right", 10.0), 1e-3), 1e-3),
        ("100 vertices", big, 1.0),
    ]


CASES = _cases()


@pytest.mark.parametrize(("name", "doc", "k"), CASES, ids=[c[0] for c in CASES])
def test_fast_agrees_with_reference_on_issue_10_cases(
    name: str, doc: dict[str, Any], k: float
) -> None:
    ref = reference_check(doc, dtheta_deg=STEP, lambda_grid=4, recheck_jmin=False)
    design = parse_design(doc)
    fast = check_admissible(design)
    assert bool(fast.admissible) == bool(ref["admissible"]), name
    assert sorted(fast.failures) == ref["failures"], name
    tc = tolerance_class(design)
    lam_r = ref["lambda_max"]
    if lam_r is None:
        assert tc.lambda_max is None, name
        return
    assert tc.lambda_max is not None, name
    assert str(tc.binding) == ref["lambda"]["binding"], name
    assert abs(tc.lambda_max - lam_r) <= LAMBDA_CONTRACT_MM * k, (name, tc.lambda_max, lam_r)


def test_the_corpus_covers_single_tip_bindings_and_near_contact_tips() -> None:
    """The cases above exercise what item 7 asks for: LENGTH bound by a segment with one tip
    (on both jaws), tips within 0.1 mm of A / A', friction from 0, a scaled and a 100-vertex
    part."""
    names = [c[0] for c in CASES]
    seed = _seed()
    r10 = single_tip_seed(seed, "right", 10.0)
    p, q = r10["jaws"]["right"]["segments"][1]
    assert (
        q == [5.905, 95.568] and abs(((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2) ** 0.5 - 10) < 1e-9
    )
    assert sum("from A" in n for n in names) >= 3
    big = CASES[-1][1]
    assert len(big["part"]["vertices"]) == 100
