"""Profile faces and measured vertices of an aligned scan (DESIGN.md §5 steps 4-5).

Every face is *found* by seeded Open3D RANSAC (``segment_plane``) on the voxel points near
its nominal place whose normals agree with it, and *decided* by least-squares refits on the
full-density points in a band (:func:`core.scan.fitting.band_refit_line`), trimmed by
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

from core.scan.cloud import ransac_plane
from core.scan.fitting import FailedFit, LineFit, band_refit_line, intersect_lines
from core.scan.form import FaceForm, evaluate_form
from core.scan.nominal import NominalJaw, endpoint_label
from core.scan.uncertainty import (
    DatumUncertainty,
    correlation_length,
    line_u_at,
    registration_covariance,
    vertex_covariance,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Points3D

__all__ = ["MeasuredJaw", "MeasuredVertex", "measure_jaw"]


@dataclass(frozen=True, slots=True)
class MeasuredVertex:
    """One measured endpoint (W, mm): ``point`` (2,) or None with ``reason``; ``cov`` (2, 2)
    mm²; ``method`` "horizontal" | "corner" | "neighbours"; ``horizontal`` the fitted
    horizontal (if any); ``parts`` the covariance by budget component (``fit``,
    ``alignment``, ``registration``, ``model``; they sum to ``cov``)."""

    label: str
    point: Array | None
    cov: Array | None
    method: str
    reason: str
    horizontal: LineFit | None
    parts: dict[str, Array] | None = None

    @classmethod
    def unmeasured(cls, label: str, reason: str) -> MeasuredVertex:
        """The endpoint ``label`` left unmeasured (method "none") because of ``reason``."""
        return cls(label=label, point=None, cov=None, method="none", reason=reason, horizontal=None)


@dataclass(frozen=True, slots=True)
class MeasuredJaw:
    """Fitted contact lines (per segment, nominal order), measured endpoints (m, 2) and the
    filtered profile of each contact face (:mod:`core.scan.form`; FailedFit with the reason,
    None when no y coordinates were given); ``corr_length`` the residuals' correlation length
    and ``depth`` the faces' extent along y (their area for n_eff), ``datum_u`` the frame's
    uncertainty (the budgets' alignment component)."""

    contacts: tuple[LineFit | FailedFit, ...]
    vertices: tuple[tuple[MeasuredVertex, MeasuredVertex], ...]
    rough_ends: tuple[tuple[Array | None, Array | None], ...]
    forms: tuple[FaceForm | FailedFit | None, ...] = ()
    corr_length: float = 0.0
    depth: float = 0.0
    datum_u: DatumUncertainty | None = None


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
    full_y: Array | None = None,
) -> MeasuredJaw:
    """Fit the contact faces and horizontals of an aligned scan and intersect them.

    Parameters
    ----------
    full_xz : (n, 2) full-density side-wall points in W (end faces trimmed), mm.
    vox_w, vox_n : (k, 3) voxel points and normals in W.
    nominal : the class's nominal jaw of the scanned side.
    datum_u : uncertainty of the datum frame, added to every vertex covariance.
    seed : RANSAC seed (fixed per face from it).
    full_y : (n,) W y of ``full_xz`` (the profile with form needs it; None skips it).
    """
    sigma = nominal.scanner_sigma
    cosmin = np.cos(np.radians(tol.face_normal_deg))
    wall = np.abs(vox_n[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))
    vxz = vox_w[:, [0, 2]]
    nxz = vox_n[:, [0, 2]]
    fx, fz = np.ascontiguousarray(full_xz[:, 0]), np.ascontiguousarray(full_xz[:, 1])
    contacts: list[LineFit | FailedFit] = []
    rough: list[tuple[Array | None, Array | None]] = []
    forms: list[FaceForm | FailedFit | None] = []
    face_pts: dict[int, tuple[Points2D, NDArray[np.intp], tuple[float, float]]] = {}
    shared_ends = {e for pair in nominal.shared_corners(tol) for e in pair}
    floor = np.eye(2) * tol.u_fit_floor**2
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
        box: NDArray[np.intp] = np.flatnonzero(
            (fx > bx[0]) & (fx < bx[1]) & (fz > bz[0]) & (fz < bz[1])
        )
        pp = full_xz[box]
        near = np.abs((pp[:, 0] - p[0]) * n[0] + (pp[:, 1] - p[1]) * n[1]) < s
        pp, box = pp[near], box[near]
        fit = band_refit_line(pp, start, band=tol.refit_band, tol=tol)
        if isinstance(fit, FailedFit):
            contacts.append(FailedFit(f"contact face {lab}: {fit.reason}"))
            rough.append((None, None))
            continue
        inb = pp[np.abs(fit.signed_distance(pp)) <= tol.refit_band]
        t = fit.along(inb)
        t_lo, t_hi = _dense_extent(t)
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
        for end_c in (0, 1):  # a tip at a shared corner lies inside the J_max segment
            if (k, end_c) in shared_ends:
                t_c = float(fit.along(nominal.segments[k, end_c])[0])
                t_o = float(fit.along(nominal.segments[k, 1 - end_c])[0])
                if t_c > t_o:
                    t_hi = min(t_hi, t_c)
                else:
                    t_lo = max(t_lo, t_c)
        ends = [fit.point_at(t_lo), fit.point_at(t_hi)]
        # end 0 (p) is the one lying toward p along e
        if (ends[0] - ends[1]) @ e > 0:
            ends = ends[::-1]
        contacts.append(final)
        rough.append((ends[0], ends[1]))
        ta, tb = sorted(float(final.along(w)[0]) for w in ends)
        face_pts[k] = (pp, box, (ta, tb))
    depth = max(nominal.plate.depth - 2.0 * tol.end_trim, tol.refit_band)
    corr = 0.0
    if full_y is not None:
        for k_, (pp_, box_, _) in face_pts.items():
            cf_ = contacts[k_]
            if isinstance(cf_, LineFit):
                r_ = cf_.signed_distance(pp_)
                ok = np.abs(r_) < 3.0 * max(cf_.rms, sigma)
                corr = max(corr, correlation_length(cf_.along(pp_)[ok], full_y[box_][ok], r_[ok]))
    radius = 0.5 * nominal.extent()

    def parts_of(fit_cov: Array, v: Array, n_a: Array, n_b: Array) -> dict[str, Array]:
        reg = registration_covariance(
            nominal.registration_error, v, datum_u.pivot, radius, normals=(n_a, n_b)
        )
        return {"fit": fit_cov, "alignment": datum_u.covariance(v), "registration": reg,
                "model": floor}  # fmt: skip

    shared = {}
    for a, b in nominal.shared_corners(tol):
        shared[a], shared[b] = b, a
    verts: list[tuple[MeasuredVertex, MeasuredVertex]] = []
    corner_hz: dict[tuple[int, int], LineFit | FailedFit] = {}
    for a, b in nominal.shared_corners(tol):
        ra, rb = rough[a[0]][a[1]], rough[b[0]][b[1]]
        if ra is not None and rb is not None:
            corner_hz.update(_corner_horizontals(full_xz, fx, fz, nominal, a, b, ra, rb, tol))
    for k in range(nominal.m):
        pair: list[MeasuredVertex] = []
        placed: tuple[MeasuredVertex, MeasuredVertex] | None = None
        if isinstance(contacts[k], FailedFit):
            at_corner = ((k, 0) in shared_ends, (k, 1) in shared_ends)
            placed = _placed_by_neighbours(
                full_xz, fx, fz, nominal, k, at_corner, datum_u, tol, corr, depth
            )
        if placed is not None:
            verts.append(placed)
            continue
        for end in (0, 1):
            lab = endpoint_label(nominal.side, k, end)
            cf = contacts[k]
            r = rough[k][end]
            if isinstance(cf, FailedFit) or r is None:
                why = cf.reason if isinstance(cf, FailedFit) else ""
                pair.append(MeasuredVertex.unmeasured(lab, f"contact face unmeasured: {why}"))
                continue
            other = shared.get((k, end))
            if other is not None and (k, end) in corner_hz:
                hz = corner_hz[(k, end)]
            else:
                hz = _horizontal(
                    full_xz, vox_w, nxz, wall, nominal, k, end, r, tol.horizontal_search, cosmin,
                    seed, tol, other is not None,
                )  # fmt: skip
            if isinstance(hz, LineFit):
                v = intersect_lines(cf, hz)
                if v is not None:
                    parts = parts_of(
                        vertex_covariance(cf, hz, v, sigma, corr_length=corr, depth=depth),
                        v,
                        cf.normal,
                        hz.normal,
                    )
                    pair.append(
                        MeasuredVertex(
                            label=lab,
                            point=v,
                            cov=sum(parts.values(), np.zeros((2, 2))),
                            method="horizontal",
                            reason="",
                            horizontal=hz,
                            parts=parts,
                        )
                    )
                    continue
            r2 = rough[other[0]][other[1]] if other is not None else None
            if other is not None and isinstance(contacts[other[0]], LineFit) and r2 is not None:
                cf2 = contacts[other[0]]
                assert isinstance(cf2, LineFit)
                v = intersect_lines(cf, cf2)
                # a closed corner: the two faces' point sets meet (within the corner trim)
                if v is not None and float(np.hypot(*(r - r2))) <= tol.corner_trim:
                    parts = parts_of(
                        vertex_covariance(cf, cf2, v, sigma, corr_length=corr, depth=depth),
                        v,
                        cf.normal,
                        cf2.normal,
                    )
                    pair.append(
                        MeasuredVertex(
                            label=lab,
                            point=v,
                            cov=sum(parts.values(), np.zeros((2, 2))),
                            method="corner",
                            reason="",
                            horizontal=None,
                            parts=parts,
                        )
                    )
                    continue
            why = (
                hz.reason
                if isinstance(hz, FailedFit)
                else "horizontal parallel to the contact face"
            )
            pair.append(
                MeasuredVertex.unmeasured(lab, f"horizontal face through {lab} unmeasured: {why}")
            )
        verts.append((pair[0], pair[1]))
    lines = [c for c in contacts if isinstance(c, LineFit)]
    lines += [v.horizontal for pair in verts for v in pair if v.horizontal is not None]
    lines += [h for h in corner_hz.values() if isinstance(h, LineFit)]
    for k in range(nominal.m):
        cf = contacts[k]
        if full_y is None or k not in face_pts or not isinstance(cf, LineFit):
            forms.append(None)
            continue
        pp, box, t_range = face_pts[k]
        # each point belongs to the nearest measured face (another face's points near a
        # corner are not this face's form)
        own = np.abs(cf.signed_distance(pp))
        mine = np.ones(len(pp), dtype=bool)
        for other_line in lines:
            if other_line is not cf:
                mine &= own <= _segment_distance(other_line, pp)
        form = evaluate_form(
            pp[mine], full_y[box[mine]], cf, t_range, nominal.segments[k, 0],
            nominal.direction(k), nominal.outward_normal(k),
            t_profile=nominal.t_profile, sigma=sigma, mp=nominal.measurand, tol=tol,
        )  # fmt: skip
        forms.append(form)
    return MeasuredJaw(
        tuple(contacts), tuple(verts), tuple(rough), tuple(forms), corr, depth, datum_u
    )


#: a near-vanished face must show at least this many points of its own between its horizontals
_MIN_OWN_POINTS = 10


def _placed_by_neighbours(
    full_xz: Points2D,
    fx: Array,
    fz: Array,
    nominal: NominalJaw,
    k: int,
    at_corner: tuple[bool, bool],
    datum_u: DatumUncertainty,
    tol: Tolerances,
    corr: float = 0.0,
    depth: float = 0.0,
) -> tuple[MeasuredVertex, MeasuredVertex] | None:
    """Both ends of a contact face too short to fit, placed by its neighbouring horizontals.

    The horizontal faces through the segment's two ends (a tip's, and A's / A''s or the other
    tip's) are found between the nominal contact line and the plate front within the
    segment's height span (clusters of full-density heights, each refit like any horizontal;
    at a shared corner of J_max the span ends at the corner: the other face's tip lies beyond).
    Each end = its horizontal ∩ the contact line, taken as the nominal line moved by the
    offset delta of the face's own few points (their median normal distance). Only when the
    two ends lie on two distinct horizontals, the face shows at least ``_MIN_OWN_POINTS`` of its
    own between them, and the ends prove it short (closer than 2 corner trims + 2 face-search
    widths: a face that could be fitted if it were seen) are they used: an occluded or unseen
    face (e.g. one facing the table) stays unmeasured.
    Cov(end) = J diag(u_h², u_delta²) Jᵀ + datum + floor, J = d end / d (horizontal, delta).
    """
    p0, q0 = nominal.segments[k]
    e, n = nominal.direction(k), nominal.outward_normal(k)
    if abs(e[1]) < np.sin(np.radians(tol.face_normal_deg)):
        return None  # a nearly horizontal contact face: its horizontals cannot place it
    xf, trim, hs = nominal.plate.x_front, tol.corner_trim, tol.horizontal_search
    ext = [0.0 if at_corner[i] else hs for i in (0, 1)]  # beyond a shared corner: the other face
    (z_lo, e_lo), (z_hi, e_hi) = sorted(((float(p0[1]), ext[0]), (float(q0[1]), ext[1])))
    z_lo, z_hi = z_lo - e_lo, z_hi + e_hi
    x_line = p0[0] + (fz - p0[1]) * e[0] / e[1]
    if nominal.side == "right":
        zone = (fx > x_line + trim) & (fx < xf - trim)
    else:
        zone = (fx < x_line - trim) & (fx > xf + trim)
    zone &= (fz > z_lo) & (fz < z_hi)
    pts = full_xz[zone]
    if len(pts) < tol.min_face_points:
        return None
    order = np.argsort(pts[:, 1], kind="stable")
    zs = pts[order, 1]
    cuts = np.flatnonzero(np.diff(zs) > 8.0 * nominal.scanner_sigma) + 1
    groups = [g for g in np.split(order, cuts) if len(g) >= tol.min_face_points]
    if not groups:
        return None
    cands = [float(np.median(pts[g, 1])) for g in groups]
    sigma = nominal.scanner_sigma
    ends: list[tuple[Array, LineFit]] = []
    chosen = [
        min(cands, key=lambda zc: abs(zc - float(nominal.segments[k, e_, 1]))) for e_ in (0, 1)
    ]
    if chosen[0] == chosen[1]:
        return (
            None  # one horizontal for both ends: no proof of a short face (unseen, e.g. on a table)
        )
    for end in (0, 1):
        c = chosen[end]
        g = pts[np.abs(pts[:, 1] - c) < tol.refit_band]
        start = LineFit.from_points(g, min_points=tol.min_face_points)
        if isinstance(start, FailedFit):
            return None
        sign = 1.0 if nominal.segments[k, end, 1] > nominal.segments[k, 1 - end, 1] else -1.0
        hz = band_refit_line(g, start.orient(np.array([0.0, sign])), band=tol.refit_band, tol=tol)
        if not isinstance(hz, LineFit):
            return None
        if abs(hz.normal[1]) < np.cos(np.radians(tol.face_normal_deg)):
            return None
        ends.append((np.zeros(2), hz.orient(np.array([0.0, sign]))))
    # the face's own points between its two horizontals: its offset from the nominal line
    za = float(ends[0][1].point_at(0.0)[1])
    zb = float(ends[1][1].point_at(0.0)[1])
    lo_z, hi_z = min(za, zb) + tol.refit_band, max(za, zb) - tol.refit_band
    d_all = (fx - p0[0]) * n[0] + (fz - p0[1]) * n[1]
    own = (np.abs(d_all) < tol.face_search) & (fz > lo_z) & (fz < hi_z)
    d_own = d_all[own]
    if len(d_own) < _MIN_OWN_POINTS:
        return None  # the face itself is not seen between its horizontals: unseen, not short
    delta = float(np.median(d_own))
    spread = 1.4826 * float(np.median(np.abs(d_own - delta)))
    u_delta = 1.2533 * max(spread, sigma) / np.sqrt(len(d_own))
    floor = np.eye(2) * tol.u_fit_floor**2
    out: list[MeasuredVertex] = []
    pts_end: list[Array] = []
    for end, (_, hz) in enumerate(ends):
        m = np.array([hz.normal, n])
        if abs(float(np.linalg.det(m))) < 1e-6:
            return None
        rhs = np.array([float(hz.normal @ hz.centroid), float(n @ p0) + delta])
        v = np.linalg.solve(m, rhs)
        minv = np.linalg.inv(m)  # d v / d (horizontal offset, delta) = columns of M⁻¹
        u_h = line_u_at(hz, v, sigma, corr_length=corr, depth=depth)
        parts = {
            "fit": np.asarray(minv @ np.diag([u_h * u_h, u_delta * u_delta]) @ minv.T),
            "alignment": datum_u.covariance(v),
            "registration": registration_covariance(
                nominal.registration_error,
                v,
                datum_u.pivot,
                0.5 * nominal.extent(),
                normals=(hz.normal, n),
            ),
            "model": floor,
        }
        pts_end.append(v)
        out.append(
            MeasuredVertex(
                label=endpoint_label(nominal.side, k, end),
                point=v,
                cov=sum(parts.values(), np.zeros((2, 2))),
                method="neighbours",
                reason="",
                horizontal=hz,
                parts=parts,
            )
        )
    if float(np.hypot(*(pts_end[1] - pts_end[0]))) > 2.0 * (trim + tol.face_search):
        return None  # the neighbours do not show a short face: it is unseen, not vanished
    return out[0], out[1]


def _segment_distance(line: LineFit, pts: Points2D) -> Array:
    """(n,) distance of points from the fitted face as a segment (its points' extent)."""
    t = np.clip(line.along(pts), line.t_min, line.t_max)
    dx = pts[:, 0] - (line.centroid[0] + t * line.direction[0])
    dz = pts[:, 1] - (line.centroid[1] + t * line.direction[1])
    return np.asarray(np.hypot(dx, dz))


def _dense_extent(t: Array, frac: float = 0.2) -> tuple[float, float]:
    """Extent of a face along its line: the run of bins around the median point whose counts
    stay above ``frac`` of the median occupied bin (bins hold ~15 points on average; one
    sparse bin is tolerated). Outlier spikes beyond a tip are sparse and are not the face."""
    lo, hi = float(t.min()), float(t.max())
    bin_mm = max(0.25, 15.0 * (hi - lo) / max(len(t), 1))
    nb = max(1, int(np.ceil((hi - lo) / bin_mm)))
    hist, edges = np.histogram(t, bins=nb, range=(lo, lo + nb * bin_mm))
    occ = hist[hist > 0]
    thr = max(frac * float(np.median(occ)), 1.0) if len(occ) else 1.0
    dense = hist >= thr
    i0 = min(int((float(np.median(t)) - lo) / bin_mm), nb - 1)  # the face's middle
    a = i0
    while a > 0 and (dense[a - 1] or (a > 1 and dense[a - 2])):
        a -= 1
    b = i0
    while b < nb - 1 and (dense[b + 1] or (b < nb - 2 and dense[b + 2])):
        b += 1
    inside = t[(t >= edges[a]) & (t <= edges[b + 1])]
    return float(inside.min()), float(inside.max())


def _corner_horizontals(
    full_xz: Points2D,
    fx: Array,
    fz: Array,
    nominal: NominalJaw,
    a: tuple[int, int],
    b: tuple[int, int],
    ra: Array,
    rb: Array,
    tol: Tolerances,
) -> dict[tuple[int, int], LineFit | FailedFit]:
    """The two horizontals of an opened shared corner (lambda > 0), found together.

    Between the two tips lies a piece of plate front; each tip has its own horizontal, the
    tip of the segment running downward from the corner on the lower one. Both are searched in one zone (between the faces' ends and the
    plate front) and told apart by a two-means split of the points' heights, so they are never
    mixed however small the opening. No points there = a closed corner (returns {}).
    """
    xf, trim, hs = nominal.plate.x_front, tol.corner_trim, tol.horizontal_search
    if nominal.side == "right":
        x_a, x_b = min(ra[0], rb[0]) + trim, xf - trim
    else:
        x_a, x_b = xf + trim, max(ra[0], rb[0]) - trim
    z_lo, z_hi = min(ra[1], rb[1]) - hs, max(ra[1], rb[1]) + hs
    sel = (fx > x_a) & (fx < x_b) & (fz > z_lo) & (fz < z_hi)
    pts = full_xz[sel]
    if len(pts) < tol.min_face_points or x_b - x_a < 3 * tol.refit_band:
        return {}
    z = pts[:, 1]
    # the tip whose segment runs downward from the corner opens downward (nominal geometry;
    # the faces' rough ends cross each other when the opening is small)
    za_other = nominal.segments[a[0], 1 - a[1], 1]
    zb_other = nominal.segments[b[0], 1 - b[1], 1]
    lo_end, hi_end = (a, b) if za_other <= zb_other else (b, a)
    c = np.array([min(ra[1], rb[1]), max(ra[1], rb[1])], dtype=np.float64)
    for _ in range(30):
        upper = z > 0.5 * (c[0] + c[1])
        if upper.all() or not upper.any():
            break
        c_new = np.array([z[~upper].mean(), z[upper].mean()])
        if np.allclose(c_new, c, atol=1e-12, rtol=0.0):
            break
        c = c_new
    upper = z > 0.5 * (c[0] + c[1])
    groups = {}
    for e_, g in ((lo_end, pts[~upper]), (hi_end, pts[upper])):
        # each horizontal runs from its own tip to the plate front (not the other face's points)
        x_tip = (ra if e_ == a else rb)[0]
        keep = g[:, 0] > x_tip + trim if nominal.side == "right" else g[:, 0] < x_tip - trim
        groups[e_] = g[keep]
    spreads = [float(g[:, 1].std()) for g in groups.values() if len(g) >= tol.min_face_points]
    sep = float(c[1] - c[0])
    sigma = max([*spreads, nominal.scanner_sigma])
    out: dict[tuple[int, int], LineFit | FailedFit] = {}
    if min(len(g) for g in groups.values()) < tol.min_face_points:
        why = "its horizontal face has too few points (unseen)"
        return {lo_end: FailedFit(why), hi_end: FailedFit(why)}
    if sep < tol.corner_split_sigmas * sigma:
        why = f"the corner opened by ~{max(sep, 0.0):.3f} mm: its two horizontals cannot be told apart"
        return {lo_end: FailedFit(why), hi_end: FailedFit(why)}
    band = min(tol.refit_band, sep / 3.0)
    for (k, end), g in groups.items():
        start = LineFit.from_points(g, min_points=tol.min_face_points)
        if isinstance(start, FailedFit):
            out[(k, end)] = start
            continue
        sign = 1.0 if nominal.segments[k, end, 1] > nominal.segments[k, 1 - end, 1] else -1.0
        fit = band_refit_line(g, start.orient(np.array([0.0, sign])), band=band, tol=tol)
        if isinstance(fit, LineFit) and abs(fit.normal[1]) < np.cos(
            np.radians(tol.face_normal_deg)
        ):
            fit = FailedFit("the face found is not horizontal")
        out[(k, end)] = fit.orient(np.array([0.0, sign])) if isinstance(fit, LineFit) else fit
    return out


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
    one_sided: bool = False,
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
    z_min, z_max = z0 - h, z0 + h
    if one_sided:  # at a shared corner the tip moves from the corner toward its other end
        zc, zo = nominal.segments[k, end, 1], nominal.segments[k, 1 - end, 1]
        z_min, z_max = (max(z_min, zc), z_max) if zo > zc else (z_min, min(z_max, zc))
    vxz = vox_w[:, [0, 2]]
    reg = (
        wall
        & (vxz[:, 0] > x_a)
        & (vxz[:, 0] < x_b)
        & (vxz[:, 1] > z_min)
        & (vxz[:, 1] < z_max)
        & (np.abs(nxz[:, 1]) > cosmin)
    )
    if reg.sum() < 3:
        return FailedFit(f"{int(reg.sum())} voxel points on it (unseen)")
    start = _found_line(vox_w, reg, tol, seed + 1000 + 10 * k + end)
    if isinstance(start, FailedFit):
        return start
    fx, fz = full_xz[:, 0], full_xz[:, 1]
    pp = full_xz[(fx > x_a) & (fx < x_b) & (fz > z_min) & (fz < z_max)]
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
