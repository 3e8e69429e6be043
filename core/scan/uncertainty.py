"""Measurement uncertainty of fitted lines, vertices and lambda (DESIGN.md §5 step 5).

Model (documented in docs/inspection.md):

* per-point noise of a fitted face ``sigma_eff = max(rms residual, scanner sigma)`` - the
  larger of what the residuals show and what the scanner states;
* correlated noise: the residuals' correlation length l (:func:`correlation_length`, from
  pairs of contact-face residuals at separations 0.1-5 mm) gives the effective number of
  independent points of a face of area A, ``n_eff = 1 / (1/n + 2 pi l² / A)``
  (:func:`effective_points`; l = 0: n_eff = n);
* a fitted line's normal position at along-coordinate t has variance
  ``sigma_eff² / n_eff (1 + t² / spread²)`` (:meth:`core.scan.fitting.LineFit.offset_variance`);
* a vertex is the intersection of two lines: with N = [n1; n2] (unit normals),
  Cov(v) = N⁻¹ diag(u1², u2²) N⁻ᵀ, u_i the line's normal-position uncertainty at the vertex;
* the alignment adds the uncertainty of its frame (:class:`DatumUncertainty`: offsets in x, z
  and the in-profile rotation; whatever mode made the frame fills it, ``source`` names it);
* multi-view registration (a scanner property stated with its sigma: each view's rigid merge
  error, 1 sigma) moves a face seen in some views against the datum faces seen in others by
  the translation and by the rotation (r / jaw radius) with the lever arm rho from the
  alignment's pivot: ``2 (r² + (r rho / radius)²) I`` per point
  (:func:`registration_covariance`), not divided by any number of points;
* expanded U = k u with k = ``tol.coverage_k`` (ISO GUM, k = 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from core.scan.fitting import LineFit
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Vec2

__all__ = [
    "DatumUncertainty",
    "budget_entry",
    "correlation_length",
    "effective_points",
    "effective_sigma",
    "expanded",
    "line_u_at",
    "projected_u",
    "registration_covariance",
    "vertex_covariance",
]


@dataclass(frozen=True, slots=True)
class DatumUncertainty:
    """Standard uncertainties of the datum frame (mm, rad).

    u_x : offset of D1 (moves every x); u_z : offset of D2 (moves every z);
    u_rot : in-profile rotation from the D1 tilt (rad); pivot : (2,) W point the rotation is
    about (D1's centroid in the profile plane). source : the alignment that made the frame
    (``datum``, ``datum+simulator``, ``fixture``, ``best-fit``): the interface between the
    alignment stage and the characteristics' budgets (docs/inspection.md §5).
    """

    u_x: float
    u_z: float
    u_rot: float
    pivot: Array
    source: str = "datum"

    def covariance(self, point: Vec2) -> Array:
        """(2, 2) covariance (mm²) the datum frame adds to a W point."""
        r = np.asarray(point, dtype=np.float64) - self.pivot
        rot = np.array([-r[1], r[0]]) * self.u_rot
        return np.diag([self.u_x**2, self.u_z**2]) + np.outer(rot, rot)


def effective_sigma(fit: LineFit, scanner_sigma: float) -> float:
    """Per-point standard uncertainty of a face: max(rms residual, stated scanner sigma)."""
    return max(float(fit.rms), float(scanner_sigma))


def correlation_length(t: Array, y: Array, r: Array, *, max_points: int = 3000) -> float:
    """Correlation length (mm) of a face's residuals r at positions (t, y): the smallest
    separation (0.1-5 mm bins) at which their correlation falls below exp(-1/2) (a Gaussian
    correlation's l); 0 when it already does at the closest bin (white noise). A regular
    subsample of at most ``max_points`` points keeps it cheap."""
    from scipy.spatial import cKDTree

    step = max(1, len(t) // max_points)
    tt, yy, rr = t[::step], y[::step], r[::step]
    if len(rr) < 50:
        return 0.0
    rr = rr - float(np.median(rr))
    var = float(np.mean(rr * rr))
    if var <= 0.0:
        return 0.0
    pairs = cKDTree(np.c_[tt, yy]).query_pairs(5.0, output_type="ndarray")
    if len(pairs) == 0:
        return 0.0
    dist = np.hypot(tt[pairs[:, 0]] - tt[pairs[:, 1]], yy[pairs[:, 0]] - yy[pairs[:, 1]])
    prod = rr[pairs[:, 0]] * rr[pairs[:, 1]]
    edges = np.array([0.0, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0])
    idx = np.digitize(dist, edges) - 1
    thr = float(np.exp(-0.5))
    for b in range(len(edges) - 1):
        sel = idx == b
        if sel.sum() < 30:
            continue
        rho = float(prod[sel].mean()) / var
        if rho < thr:
            return float(edges[b]) if b > 0 else 0.0
    return float(edges[-1])


def effective_points(n: int, area: float, corr_length: float) -> float:
    """Effective independent points of n points over ``area`` mm² with correlation length l:
    var(mean) = sigma² (1/n + 2 pi l² / area), so n_eff = 1 / (1/n + 2 pi l² / area)."""
    if n <= 0:
        return 0.0
    if corr_length <= 0.0 or area <= 0.0:
        return float(n)
    return float(1.0 / (1.0 / n + 2.0 * np.pi * corr_length**2 / area))


def registration_covariance(
    registration_error: float,
    point: Vec2,
    pivot: Vec2,
    radius: float,
    normals: tuple[Array, Array] | None = None,
) -> Array:
    """(2, 2) covariance (mm²) a multi-view registration error adds to a measured point.

    Stations state it as each view's rigid merge error, 1 sigma: a translation of sigma per
    axis and a rotation of sigma / radius (sigma at the jaw's radius). A face seen in one view
    moves against the datum faces seen in others (two independent errors: x 2), the rotation
    with the lever arm from the alignment's pivot: u² = 2 (sigma² + (sigma rho / radius)²).
    A registration error moves *faces*. For a vertex = two fitted lines (unit ``normals``):
    when both faces come from the same views the vertex moves rigidly with them (u² I); when
    from different views, each line's normal position moves independently by u and the vertex
    by N⁻¹ diag(u², u²) N⁻ᵀ (amplified where the lines meet at a small angle). Adjacent faces
    share some of their views, so half of u² is taken each way; without ``normals`` (a point
    on one face): u² I.
    """
    r = float(registration_error)
    rho = float(np.hypot(*(np.asarray(point, dtype=np.float64) - np.asarray(pivot))))
    u2 = 2.0 * (r * r + (r * rho / max(radius, 1e-9)) ** 2)
    if normals is None:
        return np.eye(2) * u2
    ninv = np.linalg.inv(np.array([normals[0], normals[1]], dtype=np.float64))
    return np.asarray(0.5 * u2 * (np.eye(2) + ninv @ ninv.T))


def line_u_at(
    fit: LineFit,
    point: Vec2,
    scanner_sigma: float,
    *,
    corr_length: float = 0.0,
    depth: float = 0.0,
) -> float:
    """Standard uncertainty (mm) of the line's normal position at ``point`` (``depth``: the
    face's extent along the extrusion, for its area with ``corr_length``)."""
    t = float(np.dot(np.asarray(point) - fit.centroid, fit.direction))
    n_eff = effective_points(fit.n_points, (fit.t_max - fit.t_min) * depth, corr_length)
    var = fit.offset_variance(t, effective_sigma(fit, scanner_sigma)) * fit.n_points / n_eff
    return float(np.sqrt(var))


def vertex_covariance(
    a: LineFit,
    b: LineFit,
    vertex: Vec2,
    scanner_sigma: float,
    *,
    corr_length: float = 0.0,
    depth: float = 0.0,
) -> Array:
    """(2, 2) covariance (mm²) of the intersection ``vertex`` of lines a and b (fit only)."""
    n = np.array([a.normal, b.normal])
    ninv = np.linalg.inv(n)
    ua = line_u_at(a, vertex, scanner_sigma, corr_length=corr_length, depth=depth)
    ub = line_u_at(b, vertex, scanner_sigma, corr_length=corr_length, depth=depth)
    return np.asarray(ninv @ np.diag([ua * ua, ub * ub]) @ ninv.T)


def budget_entry(component: str, u: float, note: str, kind: str = "standard") -> dict[str, Any]:
    """One row of a characteristic's budget: ``{component, u, type, note}`` (mm)."""
    return {"component": component, "u": float(u), "type": kind, "note": note}


def projected_u(cov: Array, direction: Vec2) -> float:
    """Standard uncertainty (mm) of the component of a 2D value along ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.hypot(d[0], d[1])
    return float(np.sqrt(max(float(d @ cov @ d), 0.0)))


def expanded(u: float, tol: Tolerances = DEFAULT_TOL) -> float:
    """Expanded uncertainty U = k u (k = ``tol.coverage_k``, ISO GUM)."""
    return float(tol.coverage_k * u)
