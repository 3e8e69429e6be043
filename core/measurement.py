"""Profile faces and measured vertices of an aligned scan (DESIGN.md §5 steps 4-5).

Every face is *found* by seeded Open3D RANSAC (``segment_plane``) on the voxel points near
its nominal place whose normals agree with it, and *decided* by least-squares refits on the
full-density points in a band (:func:`core.fitting.band_refit_line`), trimmed by
``tol.corner_trim`` at both ends. Measured vertices (§5 step 4):

* a tip (or a fixed A / A' not at a shared corner) = its contact line ∩ the horizontal face
  through it, found next to the end of the contact face's points;
* a shared corner of J_max (a2 = a3) whose horizontals are absent (lambda = 0) = the two
  contact lines' intersection; when lambda > 0 it opens into two tips, each on its own
  horizontal, with a piece of plate front between them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from core.cloud import ransac_plane
from core.fitting import FailedFit, LineFit, band_refit_line, intersect_lines
from core.nominal import NominalJaw, endpoint_label
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Points3D
from core.uncertainty import DatumUncertainty, vertex_covariance

__all__ = ["MeasuredJaw", "MeasuredVertex", "measure_jaw"]


@dataclass(frozen=True, slots=True)
class MeasuredVertex:
    """One measured endpoint (W, mm): ``point`` (2,) or None with ``reason``; ``cov`` (2, 2)
    mm²; ``method`` "horizontal" | "corner"; ``horizontal`` the fitted horizontal (if any)."""

    label: str
    point: Array | None
    cov: Array | None
    method: str
    reason: str
    horizontal: LineFit | None


@dataclass(frozen=True, slots=True)
class MeasuredJaw:
    """Fitted contact lines (per segment, nominal order) and measured endpoints (m, 2)."""

    contacts: tuple[LineFit | FailedFit, ...]
    vertices: tuple[tuple[MeasuredVertex, MeasuredVertex], ...]
    rough_ends: tuple[tuple[Array | None, Array | None], ...]


def _found_line(
    vox: Points3D, cand: NDArray[np.bool_], tol: Tolerances, seed: int
) -> LineFit | FailedFit:
    """RANSAC (seeded) on candidate voxel points -> start line in (x, z) from its inliers."""
    if cand.sum() < tol.min_face_points // 3 + 3:
        return FailedFit(f"{int(cand.sum())} voxel points near the nominal face (unseen)")
    found = ransac_plane(
        vox[cand], distance=tol.ransac_distance, iterations=tol.ransac_iterations, seed=seed
    )
    if found is None:
        return FailedFit("RANSAC found no plane")
    _, inl = found
    return LineFit.from_points(vox[cand][inl][:, [0, 2]], min_points=3)


def measure_jaw(
    full_xz: Points2D,
    vox_w: Points3D,
    vox_n: Points3D,
    nominal: NominalJaw,
    datum_u: DatumUncertainty,
    *,
    seed: int,
    tol: Tolerances = DEFAULT_TOL,
) -> MeasuredJaw:
    """Fit the contact faces and horizontals of an aligned scan and intersect them.

    Parameters
    ----------
    full_xz : (n, 2) full-density side-wall points in W (end faces trimmed), mm.
    vox_w, vox_n : (k, 3) voxel points and normals in W.
    nominal : the class's nominal jaw of the scanned side.
    datum_u : uncertainty of the datum frame, added to every vertex covariance.
    seed : RANSAC seed (fixed per face from it).
    """
    sigma = nominal.scanner_sigma
    cosmin = np.cos(np.radians(tol.face_normal_deg))
    wall = np.abs(vox_n[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))
    vxz = vox_w[:, [0, 2]]
    nxz = vox_n[:, [0, 2]]
    fx, fz = full_xz[:, 0], full_xz[:, 1]
    contacts: list[LineFit | FailedFit] = []
    rough: list[tuple[Array | None, Array | None]] = []
    for k in range(nominal.m):
        p, q = nominal.segments[k]
        e, n = nominal.direction(k), nominal.outward_normal(k)
        length = float(np.hypot(*(q - p)))
        s = tol.face_search
        dv, tv = (vxz - p) @ n, (vxz - p) @ e
        cand = wall & (np.abs(dv) < s) & (tv > -s) & (tv < length + s) & (np.abs(nxz @ n) > cosmin)
        start = _found_line(vox_w, cand, tol, seed + 10 * k)
        lab = nominal.labels()[k]
        if isinstance(start, FailedFit):
            contacts.append(FailedFit(f"contact face {lab}: {start.reason}"))
            rough.append((None, None))
            continue
        start = start.orient(n)
        bx = (min(p[0], q[0]) - s, max(p[0], q[0]) + s)
        bz = (min(p[1], q[1]) - s, max(p[1], q[1]) + s)
        box = (fx > bx[0]) & (fx < bx[1]) & (fz > bz[0]) & (fz < bz[1])
        pp = full_xz[box]
        pp = pp[np.abs((pp - p) @ n) < s]
        fit = band_refit_line(pp, start, band=tol.refit_band, tol=tol)
        if isinstance(fit, FailedFit):
            contacts.append(FailedFit(f"contact face {lab}: {fit.reason}"))
            rough.append((None, None))
            continue
        inb = pp[np.abs(fit.signed_distance(pp)) <= tol.refit_band]
        t = fit.along(inb)
        t_lo, t_hi = float(np.percentile(t, 0.1)), float(np.percentile(t, 99.9))
        final = band_refit_line(
            inb,
            fit,
            band=tol.refit_band,
            t_range=(t_lo + tol.corner_trim, t_hi - tol.corner_trim),
            tol=tol,
        )
        if isinstance(final, FailedFit):
            contacts.append(FailedFit(f"contact face {lab}: {final.reason}"))
            rough.append((None, None))
            continue
        final = final.orient(n)
        ends = [fit.point_at(t_lo), fit.point_at(t_hi)]
        # end 0 (p) is the one lying toward p along e
        if (ends[0] - ends[1]) @ e > 0:
            ends = ends[::-1]
        contacts.append(final)
        rough.append((ends[0], ends[1]))
    shared = {}
    for a, b in nominal.shared_corners(tol):
        shared[a], shared[b] = b, a
    verts: list[tuple[MeasuredVertex, MeasuredVertex]] = []
    hz_cache: dict[tuple[int, int], LineFit | FailedFit] = {}
    for k in range(nominal.m):
        pair: list[MeasuredVertex] = []
        for end in (0, 1):
            lab = endpoint_label(nominal.side, k, end)
            cf = contacts[k]
            r = rough[k][end]
            if isinstance(cf, FailedFit) or r is None:
                pair.append(
                    MeasuredVertex(
                        lab,
                        None,
                        None,
                        "none",
                        f"contact face unmeasured: {cf.reason if isinstance(cf, FailedFit) else ''}",
                        None,
                    )
                )
                continue
            h_lim = tol.horizontal_search
            other = shared.get((k, end))
            if other is not None and rough[other[0]][other[1]] is not None:
                gap = abs(float(r[1] - rough[other[0]][other[1]][1]))  # type: ignore[index]
                h_lim = min(h_lim, 0.5 * gap)
            hz = _horizontal(
                full_xz, vox_w, nxz, wall, nominal, k, end, r, h_lim, cosmin, seed, tol
            )
            hz_cache[(k, end)] = hz
            if isinstance(hz, LineFit):
                v = intersect_lines(cf, hz)
                if v is not None:
                    cov = vertex_covariance(cf, hz, v, sigma) + datum_u.covariance(v)
                    pair.append(MeasuredVertex(lab, v, cov, "horizontal", "", hz))
                    continue
            if other is not None and isinstance(contacts[other[0]], LineFit):
                cf2 = contacts[other[0]]
                assert isinstance(cf2, LineFit)
                v = intersect_lines(cf, cf2)
                if v is not None and np.hypot(*(v - r)) < 4 * tol.horizontal_search:
                    cov = vertex_covariance(cf, cf2, v, sigma) + datum_u.covariance(v)
                    pair.append(MeasuredVertex(lab, v, cov, "corner", "", None))
                    continue
            why = (
                hz.reason
                if isinstance(hz, FailedFit)
                else "horizontal parallel to the contact face"
            )
            pair.append(
                MeasuredVertex(
                    lab,
                    None,
                    None,
                    "none",
                    f"horizontal face through {lab} unmeasured: {why}",
                    None,
                )
            )
        verts.append((pair[0], pair[1]))
    return MeasuredJaw(tuple(contacts), tuple(verts), tuple(rough))


def _horizontal(
    full_xz: Points2D,
    vox_w: Points3D,
    nxz: Points2D,
    wall: NDArray[np.bool_],
    nominal: NominalJaw,
    k: int,
    end: int,
    rough: Array,
    h: float,
    cosmin: float,
    seed: int,
    tol: Tolerances,
) -> LineFit | FailedFit:
    """The horizontal face through endpoint (k, end), searched beside its rough position."""
    if h <= tol.refit_band:
        return FailedFit("no room for a horizontal face (closed corner)")
    xf = nominal.plate.x_front
    trim = tol.corner_trim
    x_a, x_b = (
        (rough[0] + trim, xf - trim) if nominal.side == "right" else (xf + trim, rough[0] - trim)
    )
    if x_b - x_a < 3 * tol.refit_band:
        return FailedFit(f"the horizontal face would be {max(x_b - x_a + 2 * trim, 0):.2f} mm long")
    z0 = float(rough[1])
    vxz = vox_w[:, [0, 2]]
    reg = (
        wall
        & (vxz[:, 0] > x_a)
        & (vxz[:, 0] < x_b)
        & (np.abs(vxz[:, 1] - z0) < h)
        & (np.abs(nxz[:, 1]) > cosmin)
    )
    if reg.sum() < 3:
        return FailedFit(f"{int(reg.sum())} voxel points on it (unseen)")
    start = _found_line(vox_w, reg, tol, seed + 1000 + 10 * k + end)
    if isinstance(start, FailedFit):
        return start
    fx, fz = full_xz[:, 0], full_xz[:, 1]
    pp = full_xz[(fx > x_a) & (fx < x_b) & (np.abs(fz - z0) < h)]
    sign = 1.0 if nominal.segments[k, end, 1] > nominal.segments[k, 1 - end, 1] else -1.0
    start = start.orient(np.array([0.0, sign]))
    fit = band_refit_line(pp, start, band=tol.refit_band, tol=tol)
    if isinstance(fit, FailedFit):
        return fit
    if abs(fit.normal[1]) < cosmin:
        return FailedFit(
            f"the face found is not horizontal (normal {fit.normal.round(3).tolist()})"
        )
    return fit.orient(np.array([0.0, sign]))
