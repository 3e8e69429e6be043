"""The uncertainty budget of every characteristic (issue 12; docs/inspection.md §5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from core.mechanics.tolerance_class import tolerance_class
from core.scan.formats import scan_from_points
from core.scan.nominal import nominal_from_class
from core.scan.pipeline import InspectOptions, inspect_scan
from core.scan.synth import SampleOptions, sample_scan, synth_jaw
from core.scan.uncertainty import correlation_length, effective_points, registration_covariance


def _field(ell: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points on a 30 x 20 mm face with Gaussian-correlated noise of correlation length ell."""
    from scipy.ndimage import gaussian_filter

    gen = np.random.default_rng(seed)
    cell = 0.05
    grid = gen.normal(size=(600, 400))
    if ell > 0:
        # a Gaussian kernel of sigma s gives a correlation exp(-r²/(4 s²)): l = s sqrt 2
        grid = gaussian_filter(grid, ell / math.sqrt(2) / cell, mode="wrap")
    grid /= grid.std()
    t = gen.uniform(0, 30, 8000)
    y = gen.uniform(0, 20, 8000)
    r = 0.02 * grid[(t / cell).astype(int), (y / cell).astype(int)]
    return t, y, r


def test_correlation_length_of_white_and_correlated_noise() -> None:
    t, y, r = _field(0.0, 1)
    assert correlation_length(t, y, r) == 0.0
    t, y, r = _field(1.0, 2)
    assert 0.5 <= correlation_length(t, y, r) <= 1.5


def test_effective_points() -> None:
    assert effective_points(1000, 600.0, 0.0) == 1000.0
    # 2 pi l² = 6.28 mm² of 600 mm²: ~96 independent areas
    assert effective_points(100_000, 600.0, 1.0) == pytest.approx(95.4, abs=0.5)
    assert effective_points(10, 600.0, 1.0) < 10


def test_registration_grows_with_the_lever_arm() -> None:
    near = registration_covariance(0.005, np.array([0.0, 0.0]), np.array([0.0, 0.0]), 60.0)
    far = registration_covariance(0.005, np.array([0.0, 60.0]), np.array([0.0, 0.0]), 60.0)
    assert near[0, 0] == pytest.approx(2 * 0.005**2)
    assert far[0, 0] == pytest.approx(4 * 0.005**2)


@pytest.fixture(scope="module")
def tclass(seed_design):
    return tolerance_class(seed_design)


def _inspect(tclass, registration_error):
    jaw = synth_jaw(nominal_from_class(tclass, "right"), tclass.lambda_max / 2)
    pts, _ = sample_scan(jaw, SampleOptions(n_points=30000, sigma=0.02), rng=4)
    opt = InspectOptions(registration_error=registration_error)
    return {
        c.name: c
        for c in inspect_scan(scan_from_points(pts), tclass, "right", options=opt).characteristics
    }


def test_every_budget_adds_up_to_U_and_registration_is_not_averaged(tclass) -> None:
    plain, reg = _inspect(tclass, 0.0), _inspect(tclass, 0.01)
    for name, c in reg.items():
        if c.kind == "admissibility":
            assert c.budget == ()
            continue
        comps = {b["component"]: b for b in c.budget}
        assert {"fit", "alignment", "registration", "model"} <= set(comps)
        std = math.sqrt(sum(b["u"] ** 2 for b in c.budget if b["type"] == "standard"))
        bias = sum(b["u"] for b in c.budget if b["type"] == "bias")
        if c.kind == "vertex_position" and c.value < 3 * std:
            assert 2.0 * std <= c.U  # radial coverage near 0 (2.45 u_max)
        else:
            assert pytest.approx(2.0 * std + bias, rel=1e-9) == c.U
        # a 0.01 mm per-view registration error: at least sqrt(2) x 0.01 on every position
        assert comps["registration"]["u"] >= 0.01 * math.sqrt(2) - 1e-12
        assert plain[name].U < c.U
        if c.kind == "profile":
            assert {"filter", "sampling", "filter-maximum"} <= set(comps)
