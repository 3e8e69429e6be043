"""Least-squares fits, their failures and their uncertainty (DESIGN.md §5 steps 4-5)."""

from __future__ import annotations

import numpy as np
import pytest

from core.scan.fitting import FailedFit, LineFit, PlaneFit, band_refit_line, intersect_lines
from core.scan.uncertainty import line_u_at, vertex_covariance


def _line_points(
    rng: np.random.Generator, n: int, sigma: float, angle_deg: float = 30.0
) -> np.ndarray:
    e = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
    t = rng.uniform(0.0, 40.0, n)
    return (
        np.c_[t] * e
        + np.array([5.0, 2.0])
        + np.c_[rng.normal(0.0, sigma, n)] * np.array([-e[1], e[0]])
    )


def test_line_fit_recovers_line_and_noise() -> None:
    rng = np.random.default_rng(0)
    fit = LineFit.from_points(_line_points(rng, 4000, 0.02))
    assert isinstance(fit, LineFit)
    assert abs(np.degrees(np.arctan2(fit.direction[1], fit.direction[0])) - 30.0) < 0.01
    assert abs(fit.offset_at(np.array([5.0, 2.0]))) < 0.002
    assert 0.018 < fit.rms < 0.022


def test_failed_fits_say_why() -> None:
    assert isinstance(LineFit.from_points(np.zeros((2, 2))), FailedFit)
    blob = np.random.default_rng(1).normal(size=(500, 2))
    res = LineFit.from_points(blob)
    assert isinstance(res, FailedFit) and "line" in res.reason
    col = np.c_[np.arange(10.0), np.arange(10.0), np.arange(10.0)]
    assert isinstance(PlaneFit.from_points(col), FailedFit)


def test_band_refit_ignores_far_points_and_is_deterministic() -> None:
    rng = np.random.default_rng(2)
    pts = _line_points(rng, 3000, 0.02)
    junk = rng.uniform(-10, 50, (600, 2))
    allp = np.vstack([pts, junk])
    start = LineFit.from_points(pts[:50])
    assert isinstance(start, LineFit)
    a = band_refit_line(allp, start, band=0.1)
    b = band_refit_line(allp[::-1].copy(), start, band=0.1)
    assert isinstance(a, LineFit) and isinstance(b, LineFit)
    assert abs(a.offset_at(np.array([5.0, 2.0]))) < 0.003
    assert abs(a.offset_at(b.centroid)) < 1e-12 and abs(a.direction @ b.normal) < 1e-12


def test_intersection_and_parallel() -> None:
    h = LineFit.from_points(np.c_[np.linspace(0, 10, 20), np.full(20, 3.0)])
    v = LineFit.from_points(np.c_[np.full(20, 4.0), np.linspace(0, 10, 20)])
    assert isinstance(h, LineFit) and isinstance(v, LineFit)
    np.testing.assert_allclose(intersect_lines(h, v), [4.0, 3.0], atol=1e-12)
    assert intersect_lines(h, h) is None


def test_vertex_uncertainty_matches_monte_carlo() -> None:
    """The propagated vertex covariance agrees with the scatter of repeated fits (±25 %)."""
    rng = np.random.default_rng(3)
    sigma, n = 0.03, 400
    verts, covs = [], []
    for _ in range(150):
        a = LineFit.from_points(_line_points(rng, n, sigma, 30.0))
        b = LineFit.from_points(_line_points(rng, n, sigma, 100.0))
        assert isinstance(a, LineFit) and isinstance(b, LineFit)
        v = intersect_lines(a, b)
        assert v is not None
        verts.append(v)
        covs.append(vertex_covariance(a, b, v, scanner_sigma=0.0))
    emp = np.cov(np.array(verts).T)
    pred = np.mean(covs, axis=0)
    assert np.sqrt(np.trace(emp)) == pytest.approx(np.sqrt(np.trace(pred)), rel=0.25)


def test_scanner_sigma_is_a_floor() -> None:
    rng = np.random.default_rng(4)
    fit = LineFit.from_points(_line_points(rng, 1000, 0.001))
    assert isinstance(fit, LineFit)
    low = line_u_at(fit, fit.centroid, 0.0)
    high = line_u_at(fit, fit.centroid, 0.02)
    assert high == pytest.approx(0.02 / np.sqrt(1000), rel=1e-9) and low < high / 5
