"""Deterministic least-squares line and plane fits (DESIGN.md §5 step 4, STYLE.md §11).

A fit either succeeds (:class:`LineFit`, :class:`PlaneFit`) or returns a
:class:`FailedFit` that says why, so that an unmeasurable characteristic can be reported as
inconclusive with its reason. Fits are total least squares (orthogonal regression) on
centred coordinates: the same points always give the same result, whatever Open3D's RANSAC
did to find them.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 10.0, 50)
>>> fit = LineFit.from_points(np.c_[t, 2.0 + 0.0 * t])
>>> round(float(abs(fit.normal[1])), 6), round(fit.offset_at(np.array([3.0, 2.0])), 9)
(1.0, 0.0)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Points3D, Vec2, readonly

__all__ = [
    "FailedFit",
    "LineFit",
    "PlaneFit",
    "band_refit_line",
    "intersect_lines",
]


def _proj(p: Array, c: Array, v: Array) -> Array:
    """(n,) (p - c) · v for (n, k) points, by columns (no BLAS call: big clouds, busy cores)."""
    out = (p[:, 0] - c[0]) * v[0]
    for i in range(1, p.shape[1]):
        out += (p[:, i] - c[i]) * v[i]
    return np.asarray(out)


@dataclass(frozen=True, slots=True)
class FailedFit:
    """A fit that could not be made; ``reason`` is a sentence for the report."""

    reason: str


@dataclass(frozen=True, slots=True)
class LineFit:
    """A 2D line fitted to points by total least squares (profile plane, W, mm).

    Attributes
    ----------
    centroid : (2,) mm. Mean of the fitted points.
    direction : (2,) unit vector along the line.
    normal : (2,) unit normal (direction rotated +90°, sign fixed by ``orient``).
    n_points : int. Points in the fit.
    rms : mm. RMS orthogonal residual.
    t_min, t_max : mm. Extent of the points along ``direction`` from the centroid.
    spread : mm. RMS of the along-line coordinates (lever arm of the angle uncertainty).
    peak : mm. Largest absolute residual.
    """

    centroid: Vec2
    direction: Vec2
    normal: Vec2
    n_points: int
    rms: float
    t_min: float
    t_max: float
    spread: float
    peak: float

    @classmethod
    def from_points(cls, pts: Points2D, *, min_points: int = 3) -> LineFit | FailedFit:
        """Fit a line to (n, 2) points (mm); FailedFit when too few or degenerate."""
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
        if len(p) < max(min_points, 3):
            return FailedFit(f"{len(p)} points, at least {max(min_points, 3)} needed")
        c = p.mean(axis=0)
        dx = p[:, 0] - c[0]  # contiguous columns: single-threaded dot products
        dz = p[:, 1] - c[1]
        sxz = float((dx * dz).sum())
        cov = np.array([[float((dx * dx).sum()), sxz], [sxz, float((dz * dz).sum())]])
        w, v = np.linalg.eigh(cov)
        if not w[1] > 0.0 or w[0] > 0.25 * w[1]:
            return FailedFit("points do not lie along a line (rank-deficient or isotropic spread)")
        e = v[:, 1]
        if e[0] < 0 or (e[0] == 0 and e[1] < 0):
            e = -e
        n = np.array([-e[1], e[0]])
        t = dx * e[0] + dz * e[1]
        r = dx * n[0] + dz * n[1]
        return cls(
            centroid=readonly(c),
            direction=readonly(e),
            normal=readonly(n),
            n_points=len(p),
            rms=float(np.sqrt(np.mean(r * r))),
            t_min=float(t.min()),
            t_max=float(t.max()),
            spread=float(np.sqrt(np.mean(t * t))),
            peak=float(np.abs(r).max()),
        )

    def orient(self, normal: Vec2) -> LineFit:
        """The same line with ``normal`` pointing to the half-plane of ``normal``."""
        if float(np.dot(self.normal, normal)) >= 0:
            return self
        return LineFit(
            centroid=self.centroid,
            direction=readonly(-self.direction),
            normal=readonly(-self.normal),
            n_points=self.n_points,
            rms=self.rms,
            t_min=-self.t_max,
            t_max=-self.t_min,
            spread=self.spread,
            peak=self.peak,
        )

    def signed_distance(self, pts: Points2D) -> Array:
        """(n,) signed orthogonal distance of points from the line (mm, + along ``normal``)."""
        return _proj(np.asarray(pts, dtype=np.float64).reshape(-1, 2), self.centroid, self.normal)

    def along(self, pts: Points2D) -> Array:
        """(n,) coordinate of points along the line from the centroid (mm)."""
        return _proj(
            np.asarray(pts, dtype=np.float64).reshape(-1, 2), self.centroid, self.direction
        )

    def point_at(self, t: float) -> Vec2:
        """(2,) the point of the line at along-coordinate ``t``."""
        return np.asarray(self.centroid + t * self.direction)

    def offset_at(self, point: Vec2) -> float:
        """Signed distance of ``point`` from the line (mm)."""
        return float(np.dot(np.asarray(point) - self.centroid, self.normal))

    def offset_variance(self, t: float | Array, sigma: float) -> float | Array:
        """Variance (mm²) of the line's normal position at along-coordinate t.

        With per-point noise ``sigma`` and n independent points the intercept has variance
        sigma²/n at the centroid and the slope sigma²/(n spread²), so the normal position at t
        has sigma²/n (1 + t²/spread²) (straight-line regression; GUM H.3).
        """
        s2 = sigma * sigma / self.n_points
        return s2 * (1.0 + np.square(t) / max(self.spread, 1e-12) ** 2)


@dataclass(frozen=True, slots=True)
class PlaneFit:
    """A 3D plane fitted by total least squares (mm).

    centroid : (3,); normal : (3,) unit; n_points; rms; spread : (2,) RMS extents along the
    two in-plane principal directions (lever arms of the tilt uncertainty); axes : (2, 3)
    in-plane principal directions.
    """

    centroid: Array
    normal: Array
    n_points: int
    rms: float
    spread: Array
    axes: Array

    @classmethod
    def from_points(cls, pts: Points3D, *, min_points: int = 3) -> PlaneFit | FailedFit:
        """Fit a plane to (n, 3) points; FailedFit when too few or collinear."""
        p = np.asarray(pts, dtype=np.float64).reshape(-1, 3)
        if len(p) < max(min_points, 3):
            return FailedFit(f"{len(p)} points, at least {max(min_points, 3)} needed")
        c = p.mean(axis=0)
        d = p - c
        w, v = np.linalg.eigh(d.T @ d)
        if not w[1] > 0.0 or w[0] > 0.25 * w[1]:
            return FailedFit("points do not lie on a plane (collinear or isotropic)")
        n = v[:, 0]
        r = d @ n
        ax = v[:, 1:].T
        sp = np.sqrt(np.maximum(w[1:], 0.0) / len(p))
        return cls(
            centroid=readonly(c),
            normal=readonly(n),
            n_points=len(p),
            rms=float(np.sqrt(np.mean(r * r))),
            spread=readonly(sp),
            axes=readonly(ax),
        )

    def orient(self, normal: Array) -> PlaneFit:
        """The same plane with its normal toward ``normal``."""
        if float(np.dot(self.normal, normal)) >= 0:
            return self
        return PlaneFit(
            centroid=self.centroid,
            normal=readonly(-self.normal),
            n_points=self.n_points,
            rms=self.rms,
            spread=self.spread,
            axes=self.axes,
        )

    def signed_distance(self, pts: Points3D) -> Array:
        """(n,) signed distance of points from the plane (mm)."""
        return _proj(np.asarray(pts, dtype=np.float64).reshape(-1, 3), self.centroid, self.normal)


def band_refit_line(
    pts: Points2D,
    start: LineFit,
    *,
    band: float,
    t_range: tuple[float, float] | None = None,
    iterations: int = 3,
    tol: Tolerances = DEFAULT_TOL,
) -> LineFit | FailedFit:
    """Refit a line on the points within ``band`` mm of ``start`` (DESIGN.md §5 step 4).

    ``t_range`` (mm, along ``start`` from its centroid) limits the points to a piece of the
    line. The band is re-selected around each refit (``iterations`` times), so the result
    depends only on the points, not on how exactly the start line was found; inside the band,
    points beyond 3.5 robust (MAD) sigmas are left out (outliers that happen to fall in it).
    """
    p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    fit: LineFit | FailedFit = start
    c0, e0 = start.centroid, start.direction
    lo, hi = (-np.inf, np.inf) if t_range is None else t_range
    t0 = _proj(p, c0, e0)
    sel_t = (t0 >= lo) & (t0 <= hi)
    pp = p[sel_t]
    cut = band
    n_it = max(iterations, 1) + 1
    # the intermediate re-selections run on a regular subsample (<= 20k points); the last,
    # deciding fit uses every point in the final band
    sub = pp[:: max(1, len(pp) // 20000)]
    for i in range(n_it):
        assert isinstance(fit, LineFit)
        cur = pp if i == n_it - 1 else sub
        d = np.abs(_proj(cur, fit.centroid, fit.normal))
        inl = d <= cut
        new = LineFit.from_points(cur[inl], min_points=tol.min_face_points)
        if isinstance(new, FailedFit):
            return new
        fit = new.orient(start.normal)
        if i == 0 or i == iterations - 1:
            # robust cut: 3.5 MAD-sigmas of the band residuals (outlier spikes that fall in
            # the band are not the face), never wider than the band, never below band/5
            r = np.abs(fit.signed_distance(cur[d <= band]))
            cut = min(band, max(tol.robust_cut_sigmas * 1.4826 * float(np.median(r)), band / 5.0))
    return fit


def intersect_lines(a: LineFit, b: LineFit) -> Vec2 | None:
    """(2,) intersection of two fitted lines, None when (nearly) parallel."""
    m = np.array([a.normal, b.normal])
    det = float(np.linalg.det(m))
    if abs(det) < 1e-9:
        return None
    rhs = np.array([a.normal @ a.centroid, b.normal @ b.centroid])
    return np.asarray(np.linalg.solve(m, rhs), dtype=np.float64)
