"""Mechanics lengths relative to the part (issue 10 item 5, docs/errata.md 10.5).

Scaling every length of a design by k must give the same verdict and codes, and lambda_max
scaled by k (to 1e-6 relative): the mechanics thresholds of core.tolerances scale with the
part's rho = max_j |v_j| (Tolerances.for_part), in the fast code and in the reference.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from core.mechanics.tolerance_class import tolerance_class
from core.tolerances import DEFAULT_TOL
from tests.reference import reference_check
from tests.reference.corpus import scaled_design
from tests.support.generators import build_jaws_for_part, random_convex_part

FACTORS = (1e-3, 1e-1, 10.0, 1e3)


def _admissible_random(seed: int) -> dict[str, Any]:
    """The first design from ``seed`` onward (generators' random parts, jaws per MECHANICS.md)
    that the fast code admits."""
    for s in range(seed, seed + 200):
        rng = np.random.default_rng(s)
        try:
            d = build_jaws_for_part(random_convex_part(rng), rng)
        except Exception:  # GeometryError: no jaw candidate for this part
            continue
        if check_admissible(parse_design(d)).admissible:
            return d
    raise AssertionError(f"no admissible random design from seed {seed}")  # pragma: no cover


def _assert_scales(d: dict[str, Any]) -> None:
    base = tolerance_class(parse_design(d))
    assert base.lambda_max is not None
    for k in FACTORS:
        tc = tolerance_class(parse_design(scaled_design(d, k)))
        assert tc.check.admissible == base.check.admissible, k
        assert tc.check.failures == base.check.failures, k
        assert tc.binding == base.binding, k
        assert tc.lambda_max is not None
        assert tc.lambda_max / k == pytest.approx(base.lambda_max, rel=1e-6), k


def test_the_seed_scales(seed_doc: dict[str, Any]) -> None:
    _assert_scales(seed_doc)


@settings(
    max_examples=3,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(seed=st.integers(min_value=0, max_value=100_000))
def test_random_admissible_designs_scale(seed: int) -> None:
    _assert_scales(_admissible_random(seed))


def test_for_part_scales_lengths_only_once() -> None:
    t = DEFAULT_TOL.for_part(2 * DEFAULT_TOL.reference_length)
    assert t.tol_on_edge == pytest.approx(0.1) and t.tau_id == pytest.approx(2e-3)
    assert t.tol_pen == pytest.approx(2e-3) and t.tau_lambda == pytest.approx(2e-6)
    assert t.convex_tol == pytest.approx(4e-9)
    assert t.det_rel == DEFAULT_TOL.det_rel and t.root_xtol_deg == DEFAULT_TOL.root_xtol_deg
    assert t.voxel_size == DEFAULT_TOL.voxel_size  # scan-pipeline lengths are not scaled
    assert t.for_part(1.0) is t
    absolute = DEFAULT_TOL.replace(relative_lengths=False)
    assert absolute.for_part(1.0) is absolute
    assert DEFAULT_TOL.for_part(DEFAULT_TOL.reference_length).tol_on_edge == 0.05


def test_reference_agrees_on_the_seed_scaled_by_1e_3(seed_doc: dict[str, Any]) -> None:
    """Before: the reference said INPUT_CONTACT_AMBIGUOUS (0.05 mm merged endpoints of a
    0.1 mm part) and the fast code gave other codes; both now admit it as they admit the seed."""
    small = scaled_design(seed_doc, 1e-3)
    ref = reference_check(small, dtheta_deg=0.5, lambda_search=False, recheck_jmin=False)
    assert ref["admissible"], ref["failures"]
    assert check_admissible(parse_design(small)).admissible
