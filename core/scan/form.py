"""Profile with form: the filtered extracted profile of a contact face (DESIGN.md §4, issue 12).

The contact-face profile characteristic is an ISO 1101 line profile (datums D1|D2): every
point of the *filtered extracted* profile over the evaluated length must lie within
t_profile / 2 of the nominal line. :func:`evaluate_form` measures it on the full-density
points of one face:

1. **Extraction.** The points within ``tol.face_search`` of the fitted contact line whose
   along-coordinate lies in the face's measured extent less ``end_trim_mm`` at both ends (the
   evaluated length). Residuals r are taken from the fitted line, coordinates (t, y) along the
   line and along the extrusion.
2. **Outliers.** Points more than 5 robust (MAD) sigmas off the fitted line are off-surface
   candidates; they are linked in (t, y) within 2.5 mean point spacings. A group of at least
   ``_MIN_DEFECT_POINTS`` is surface (a burr, chip or dent) and stays; smaller groups are
   scanner outliers (spikes, mixed pixels) and are dropped. So the filter below never has to
   be robust against single points, and a defect is never mistaken for noise.
3. **Filter.** Gaussian profile filter (ISO 16610-21 weighting function
   ``s(x) = exp(-pi (x / (alpha lambda_c))^2)``, alpha = sqrt(ln 2 / pi), 50 % transmission
   at the cut-off) along the profile with ``cutoff_mm``, and the same weighting across the
   profile sections with ``section_cutoff_mm``, evaluated as a normalised convolution of the
   residuals binned on a grid of ``min(cut-offs) / 10`` cells: at the ends of the face the
   weights are renormalised (zero-order Gaussian regression, as ISO 16610-28 suggests for end
   effects). The filter removes scanner noise (wavelengths << lambda_c), not form: a defect
   wider than ~lambda_c / 2 keeps most of its height.
4. **Value.** The largest distance of the filtered profile from the nominal line over the
   evaluated area (the fitted line's offset + the filtered residual). Beside it: the fitted
   line's offset (at the middle of the evaluated length) and tilt, and the form (the largest
   filtered residual from the fitted line).
5. **Defects.** Connected cells of the filtered surface that lie outside the profile zone and
   deviate from the fitted line by more than ``max(4 u_filter, t_profile / 4)`` (local, not an
   offset or tilt of the whole face, not noise) form a defect when their extent along or
   across the profile is at least ``min_defect_mm``: position (W point, y, distance from the
   face's p end), height (signed: + burr, - dent or chip), length, width, area.

Noise in the filtered value (docs/inspection.md §5): u_filter = sigma / sqrt(N_eff) at the
cell of the maximum, N_eff = (sum w)^2 / sum w^2 of the filter weights of the points there;
the maximum over M ~ area / (4 pi s_t s_y) independent filter footprints picks up the noise
maximum, an uncorrected bias ~ u_filter sqrt(2 ln M) that is added to U (ISO 14253-2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from core.scan.fitting import FailedFit, LineFit
from core.tolerances import DEFAULT_TOL, MeasurandParams, Tolerances
from core.typed import Array, Points2D, Vec2

__all__ = ["GAUSS_ALPHA", "FaceDefect", "FaceForm", "evaluate_form", "filter_description"]

#: alpha of the ISO 16610-21 Gaussian weighting function, sqrt(ln 2 / pi)
GAUSS_ALPHA = float(np.sqrt(np.log(2.0) / np.pi))
#: an off-surface group of fewer points is scanner outliers, not a defect
_MIN_DEFECT_POINTS = 5
#: off-surface candidates lie beyond this many robust sigmas of the fitted line
_OFF_SIGMAS = 5.0


def filter_description(mp: MeasurandParams) -> str:
    """One line naming the filter and its cut-offs (the reports print it)."""
    return (
        f"Gaussian profile filter (ISO 16610-21), cut-off {mp.cutoff_mm:g} mm along the profile, "
        f"{mp.section_cutoff_mm:g} mm across sections; end trim {mp.end_trim_mm:g} mm"
    )


@dataclass(frozen=True, slots=True)
class FaceDefect:
    """A local defect of a contact face (W, mm): ``point`` (2,) at its peak, ``y`` there,
    ``t`` its distance from the face's p end along the nominal segment, ``height`` the peak
    filtered deviation from the fitted line (+ burr, - dent/chip), ``deviation`` the peak
    distance from the nominal line, ``length`` / ``width`` its extent along / across the
    profile, ``area`` mm², ``n_points`` points in it."""

    point: Vec2
    y: float
    t: float
    height: float
    deviation: float
    length: float
    width: float
    area: float
    n_points: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-able (the ``defect:<face>`` characteristic's details)."""
        return {
            "point": [float(self.point[0]), float(self.point[1])],
            "y": self.y,
            "t": self.t,
            "height": self.height,
            "deviation": self.deviation,
            "length": self.length,
            "width": self.width,
            "area": self.area,
            "n_points": self.n_points,
        }


@dataclass(frozen=True, slots=True)
class FaceForm:
    """The filtered profile of one contact face (mm; see the module docstring).

    value : largest distance of the filtered profile from the nominal line.
    point, y, t_fit : where (W point, y, along-coordinate of the fitted line).
    t_from, t_to : evaluated length, from the face's p end along the nominal segment.
    offset, tilt_deg, tilt_mm : the fitted line against the nominal (at the middle of the
        evaluated length; tilt_mm = the offset change over the evaluated length).
    form : largest filtered residual from the fitted line.
    u_filter, bias, n_eff : noise of the filtered value at the maximum (standard u), the noise
        maximum's expected bias, effective points there.
    u_sampling : standard u of the maximum from where the grid stops short of the evaluated
        length's ends (a tilted face is largest at an end): slope x gap / sqrt 3.
    n_points, outliers : points evaluated, isolated off-surface points dropped.
    defects : local defects, largest first.
    """

    value: float
    point: Vec2
    y: float
    t_fit: float
    t_from: float
    t_to: float
    offset: float
    tilt_deg: float
    tilt_mm: float
    form: float
    u_filter: float
    bias: float
    n_eff: float
    u_sampling: float
    n_points: int
    outliers: int
    defects: tuple[FaceDefect, ...]

    def details(self, mp: MeasurandParams) -> dict[str, Any]:
        """The ``profile:<face>`` characteristic's details (JSON-able)."""
        return {
            "filter": filter_description(mp),
            "cutoff_mm": mp.cutoff_mm,
            "section_cutoff_mm": mp.section_cutoff_mm,
            "end_trim_mm": mp.end_trim_mm,
            "evaluated_from": self.t_from,
            "evaluated_to": self.t_to,
            "evaluated_length": self.t_to - self.t_from,
            "at": [float(self.point[0]), float(self.point[1])],
            "at_y": self.y,
            "fit_offset": self.offset,
            "fit_tilt_deg": self.tilt_deg,
            "fit_tilt_mm": self.tilt_mm,
            "form": self.form,
            "n_points": self.n_points,
            "outliers_dropped": self.outliers,
            "n_defects": len(self.defects),
        }


def _components(n: int, pairs: Array) -> NDArray[np.intp]:
    """Connected-component label per node of an undirected graph given as (k, 2) pairs."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    if len(pairs) == 0:
        return np.arange(n)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    return np.asarray(lab, dtype=np.intp)


def evaluate_form(
    pts: Points2D,
    ys: Array,
    fit: LineFit,
    t_range: tuple[float, float],
    p0: Vec2,
    e0: Vec2,
    n0: Vec2,
    *,
    t_profile: float,
    sigma: float,
    mp: MeasurandParams,
    tol: Tolerances = DEFAULT_TOL,
) -> FaceForm | FailedFit:
    """The filtered profile of a face (module docstring).

    Parameters
    ----------
    pts, ys : (n, 2) W points near the face (x, z) and their y, mm.
    fit : the face's fitted contact line (normal outward).
    t_range : the face's measured extent along ``fit`` (before the end trim).
    p0, e0, n0 : the nominal segment's p, unit direction and outward normal.
    t_profile : zone width; sigma : the scanner's stated 1-sigma noise (a floor).
    """
    from scipy.ndimage import gaussian_filter, label
    from scipy.spatial import cKDTree

    trim = float(mp.end_trim_mm)
    t_lo, t_hi = float(t_range[0]) + trim, float(t_range[1]) - trim
    if t_hi - t_lo < 2.0 * tol.refit_band:
        return FailedFit(
            f"evaluated length {max(t_hi - t_lo, 0.0):.2f} mm after the {trim:g} mm end trim "
            "is too short for a profile"
        )
    p = np.asarray(pts, dtype=np.float64).reshape(-1, 2)
    y = np.asarray(ys, dtype=np.float64).reshape(-1)
    t = fit.along(p)
    r = fit.signed_distance(p)
    sel = (t >= t_lo) & (t <= t_hi) & (np.abs(r) <= tol.face_search)
    t, r, y = t[sel], r[sel], y[sel]
    if len(t) < tol.min_face_points:
        return FailedFit(f"{len(t)} points over the evaluated length (unseen)")
    med = float(np.median(r))
    s_rob = max(1.4826 * float(np.median(np.abs(r - med))), 1e-4)
    y_lo, y_hi = float(np.quantile(y, 0.001)), float(np.quantile(y, 0.999))
    area = max((t_hi - t_lo) * max(y_hi - y_lo, tol.refit_band), 1e-9)
    spacing = float(np.sqrt(area / len(t)))
    off = np.abs(r - med) > _OFF_SIGMAS * s_rob
    keep = ~off
    if off.any():
        io = np.flatnonzero(off)
        tree = cKDTree(np.c_[t[io], y[io]])
        pairs = tree.query_pairs(2.5 * spacing, output_type="ndarray")
        lab = _components(len(io), pairs)
        sizes = np.bincount(lab)
        keep[io[sizes[lab] >= _MIN_DEFECT_POINTS]] = True
    n_out = int((~keep).sum())
    t, r, y = t[keep], r[keep], y[keep]
    # the grid: cell = the smaller cut-off / 10; Gaussian sigma of the weighting in cells
    cell = min(mp.cutoff_mm, mp.section_cutoff_mm) / 10.0
    nt = max(1, int(np.ceil((t_hi - t_lo) / cell)))
    ny = max(1, int(np.ceil((y_hi - y_lo) / cell)))
    it = np.clip(((t - t_lo) / cell).astype(np.int64), 0, nt - 1)
    iy = np.clip(((y - y_lo) / cell).astype(np.int64), 0, ny - 1)
    flat = it * ny + iy
    C = np.bincount(flat, minlength=nt * ny).reshape(nt, ny).astype(np.float64)
    S = np.bincount(flat, weights=r, minlength=nt * ny).reshape(nt, ny)
    st = GAUSS_ALPHA * mp.cutoff_mm / np.sqrt(2.0 * np.pi) / cell
    sy = GAUSS_ALPHA * mp.section_cutoff_mm / np.sqrt(2.0 * np.pi) / cell
    Cs = gaussian_filter(C, (st, sy), mode="constant", truncate=3.0)
    Ss = gaussian_filter(S, (st, sy), mode="constant", truncate=3.0)
    C2 = gaussian_filter(C, (st / np.sqrt(2), sy / np.sqrt(2)), mode="constant", truncate=3.0)
    C2 = C2 / (4.0 * np.pi * st * sy)
    occupied = Cs[C > 0]
    valid = Cs >= 0.5 * float(np.median(occupied)) if len(occupied) else Cs > 0
    if not valid.any():
        return FailedFit("no filtered profile over the evaluated length")
    f = np.where(valid, Ss / np.where(Cs > 0, Cs, 1.0), 0.0)
    n_eff = np.where(valid, Cs * Cs / np.where(C2 > 0, C2, np.inf), 0.0)
    tc = t_lo + (np.arange(nt) + 0.5) * cell
    yc = y_lo + (np.arange(ny) + 0.5) * cell
    # distance of the filtered profile from the nominal line
    line_off = (fit.centroid - p0) @ n0 + tc * float(fit.direction @ n0)
    dev = line_off[:, None] + f * float(fit.normal @ n0)
    adev = np.where(valid, np.abs(dev), -1.0)
    i, j = np.unravel_index(int(np.argmax(adev)), adev.shape)
    s_eff = max(s_rob, float(sigma))
    u_cell = s_eff / np.sqrt(np.maximum(n_eff, 1.0))
    u_f = float(u_cell[i, j])
    m_ind = max(area / (4.0 * np.pi * st * sy * cell * cell), 1.0)
    bias = float(np.median(u_cell[valid])) * float(np.sqrt(2.0 * np.log(m_ind)))
    where = fit.point_at(float(tc[i])) + float(f[i, j]) * fit.normal
    t_mid = 0.5 * (t_lo + t_hi)
    offset = float((fit.point_at(t_mid) - p0) @ n0)
    tilt_mm = float(line_off[-1] - line_off[0]) if nt > 1 else 0.0
    tilt_deg = float(np.degrees(np.arcsin(np.clip(fit.direction @ n0, -1.0, 1.0))))

    def along_nominal(q: Array) -> float:
        return float((np.asarray(q) - p0) @ e0)

    ends = sorted((along_nominal(fit.point_at(t_lo)), along_nominal(fit.point_at(t_hi))))
    rows = np.flatnonzero(valid.any(axis=1))
    gap = max(float(tc[rows[0]] - t_lo), float(t_hi - tc[rows[-1]]))
    u_sampling = abs(float(fit.direction @ n0)) * gap / np.sqrt(3.0)
    # local defects: outside the zone and clearly off the fitted line
    half = 0.5 * t_profile
    out = valid & (np.abs(dev) > half) & (np.abs(f) > np.maximum(4.0 * u_cell, 0.25 * t_profile))
    defects: list[FaceDefect] = []
    if out.any():
        regions, n_reg = label(out, structure=np.ones((3, 3), dtype=bool))
        for k in range(1, n_reg + 1):
            cells = np.argwhere(regions == k)
            length = float((cells[:, 0].max() - cells[:, 0].min() + 1) * cell)
            width = float((cells[:, 1].max() - cells[:, 1].min() + 1) * cell)
            if max(length, width) < mp.min_defect_mm:
                continue
            af = np.abs(f[cells[:, 0], cells[:, 1]])
            a, b = cells[int(np.argmax(af))]
            peak = fit.point_at(float(tc[a])) + float(f[a, b]) * fit.normal
            defects.append(
                FaceDefect(
                    point=np.asarray(peak),
                    y=float(yc[b]),
                    t=along_nominal(peak),
                    height=float(f[a, b]),
                    deviation=float(abs(dev[a, b])),
                    length=length,
                    width=width,
                    area=float(len(cells) * cell * cell),
                    n_points=int(C[cells[:, 0], cells[:, 1]].sum()),
                )
            )
        defects.sort(key=lambda d: -d.area)
    return FaceForm(
        value=float(abs(dev[i, j])),
        point=np.asarray(where),
        y=float(yc[j]),
        t_fit=float(tc[i]),
        t_from=ends[0],
        t_to=ends[1],
        offset=offset,
        tilt_deg=tilt_deg,
        tilt_mm=tilt_mm,
        form=float(np.abs(np.where(valid, f, 0.0)).max()),
        u_filter=u_f,
        bias=bias,
        n_eff=float(n_eff[i, j]),
        u_sampling=u_sampling,
        n_points=len(t),
        outliers=n_out,
        defects=tuple(defects),
    )
