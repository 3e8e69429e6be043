"""Measurement uncertainty of fitted lines, vertices and lambda (DESIGN.md §5 step 5).

Model (documented in docs/inspection.md):

* per-point noise of a fitted face ``sigma_eff = max(rms residual, scanner sigma)`` - the
  larger of what the residuals show and what the scanner states;
* a fitted line's normal position at along-coordinate t has variance
  ``sigma_eff² / n (1 + t² / spread²)`` (:meth:`core.scan.fitting.LineFit.offset_variance`);
* a vertex is the intersection of two lines: with N = [n1; n2] (unit normals),
  Cov(v) = N⁻¹ diag(u1², u2²) N⁻ᵀ, u_i the line's normal-position uncertainty at the vertex;
* the datum alignment adds the uncertainty of D1 (x) and D2 (z) offsets and tilts;
* expanded U = k u with k = ``tol.coverage_k`` (ISO GUM, k = 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.scan.fitting import LineFit
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Vec2

__all__ = [
    "DatumUncertainty",
    "effective_sigma",
    "expanded",
    "line_u_at",
    "projected_u",
    "vertex_covariance",
]


@dataclass(frozen=True, slots=True)
class DatumUncertainty:
    """Standard uncertainties of the datum frame (mm, rad).

    u_x : offset of D1 (moves every x); u_z : offset of D2 (moves every z);
    u_rot : in-profile rotation from the D1 tilt (rad); pivot : (2,) W point the rotation is
    about (D1's centroid in the profile plane).
    """

    u_x: float
    u_z: float
    u_rot: float
    pivot: Array

    def covariance(self, point: Vec2) -> Array:
        """(2, 2) covariance (mm²) the datum frame adds to a W point."""
        r = np.asarray(point, dtype=np.float64) - self.pivot
        rot = np.array([-r[1], r[0]]) * self.u_rot
        return np.diag([self.u_x**2, self.u_z**2]) + np.outer(rot, rot)


def effective_sigma(fit: LineFit, scanner_sigma: float) -> float:
    """Per-point standard uncertainty of a face: max(rms residual, stated scanner sigma)."""
    return max(float(fit.rms), float(scanner_sigma))


def line_u_at(fit: LineFit, point: Vec2, scanner_sigma: float) -> float:
    """Standard uncertainty (mm) of the line's normal position at ``point``."""
    t = float(np.dot(np.asarray(point) - fit.centroid, fit.direction))
    return float(np.sqrt(fit.offset_variance(t, effective_sigma(fit, scanner_sigma))))


def vertex_covariance(a: LineFit, b: LineFit, vertex: Vec2, scanner_sigma: float) -> Array:
    """(2, 2) covariance (mm²) of the intersection ``vertex`` of lines a and b."""
    n = np.array([a.normal, b.normal])
    ninv = np.linalg.inv(n)
    ua = line_u_at(a, vertex, scanner_sigma)
    ub = line_u_at(b, vertex, scanner_sigma)
    return np.asarray(ninv @ np.diag([ua * ua, ub * ub]) @ ninv.T)


def projected_u(cov: Array, direction: Vec2) -> float:
    """Standard uncertainty (mm) of the component of a 2D value along ``direction``."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.hypot(d[0], d[1])
    return float(np.sqrt(max(float(d @ cov @ d), 0.0)))


def expanded(u: float, tol: Tolerances = DEFAULT_TOL) -> float:
    """Expanded uncertainty U = k u (k = ``tol.coverage_k``, ISO GUM)."""
    return float(tol.coverage_k * u)
