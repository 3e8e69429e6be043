"""Every numerical threshold of jawqc, in one frozen object.

Algorithm modules never hold literal tolerances: public functions take
``tol: Tolerances = DEFAULT_TOL`` and read the field they need. Each field is
documented with its unit and the MECHANICS.md / DESIGN.md clause that fixes it.

Examples
--------
>>> from core.tolerances import DEFAULT_TOL
>>> DEFAULT_TOL.tol_on_edge
0.05
>>> strict = DEFAULT_TOL.replace(strict=True)
>>> strict.strict
True
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["DEFAULT_MEASURAND", "DEFAULT_TOL", "MeasurandParams", "Tolerances"]


@dataclass(frozen=True, slots=True)
class Tolerances:
    """Thresholds used by the mechanics model and the scan pipeline.

    Mechanics (MECHANICS.md)
    ------------------------
    tol_on_edge : mm. Max distance of a segment endpoint from its assigned part
        edge at theta_f, and the coincidence tolerance for declared contacts and
        shared endpoints (§1.4, §1.7).
    tau_id : mm. Tie tolerance of contact identification (§2.5).
    tol_pen : mm. Erosion of the part before the collision test (§8.1).
    tau_lambda : mm. Bisection resolution of lambda_max and the offset of J_min
        below lambda_max (§10).
    min_segment_length : mm. Segments at or below this length are degenerate.
    origin_tol : mm. v_1 = (0, 0) and z_2 = 0 are checked to this (§1.1).
    det_rel : 1. |Delta|/rho at or below this is a JAM (§5.2).
    jam_margin : 1. m_jam must exceed this (§5.3).
    fc_rank_tol : 1. Relative SVD tolerance of the form-closure rank test (§9).
    fc_lp_t : 1. LP value t* must exceed this (§9).
    fc_eps : 1. Ferrari-Canny margin must exceed this (§9).
    convex_tol : mm^2. Cross products at or below this count as collinear (§1.1).
    grid_per_regime : count. Fixed sample grid per regime before Brent (§5.6).
    root_xtol_deg : degrees. Brent bracketing resolution for theta roots (§5.6).
    strict : bool. Run expensive self-checks (the test suite turns it on).
    relative_lengths : bool. The mechanics lengths above are given for a part of size
        ``reference_length`` and scale with the part (issue 10 item 5, docs/errata.md 10.5):
        ``for_part(rho)`` multiplies tol_on_edge, tau_id, tol_pen, tau_lambda,
        min_segment_length and origin_tol by s = rho / reference_length and convex_tol by s^2
        (the dimensionless fields and the angles are unchanged) and returns a copy with
        ``relative_lengths = False`` (so applying it twice is a no-op). False: absolute mm.
    reference_length : mm. rho = max_j |v_j| of the seed part (v4 = (37.5, 96.2)), for which
        the mechanics lengths are stated (MECHANICS.md defaults).

    Scan pipeline (DESIGN.md §5)
    ----------------------------
    scanner_sigma : mm. Default stated scanner accuracy (1 sigma).
    voxel_size : mm. Voxel edge of the coarse cloud.
    outlier_nb : count. Neighbours of statistical outlier removal.
    outlier_std : 1. Std ratio of statistical outlier removal.
    normal_radius : mm. Radius of the normal estimation on the voxel cloud.
    axis_angle_deg : degrees. |n . a| < sin(this) counts a normal as
        perpendicular to the extrusion axis (§5.3).
    ransac_distance : mm. Inlier distance of the seeded RANSAC face search.
    ransac_iterations : count. RANSAC iterations per face.
    refit_band : mm. Half-width of the band of full-density points used by the
        least-squares refit of each face.
    min_face_points : count. A face with fewer points in its band is unseen.
    min_scan_points : count. A scan with fewer points is rejected.
    coverage_k : 1. Coverage factor of expanded uncertainty (ISO GUM, k = 2).
    mesh_sample_density : points/mm². Sampling density of mesh scans (STL/OBJ/PLY faces).
    mesh_min_points, mesh_max_points : count. Bounds of the number of points sampled.
    extent_percentile : %. Trim on each axis of the robust scan extent (§5.1).
    extent_ratio_lo, extent_ratio_hi : 1. Allowed ratio of the scan's robust bounding-box
        diagonal to the nominal jaw's; outside it, ×1000 / ×25.4 name metres / inches.
    coarse_points : count. Points the coarse stages keep at most before the voxel grid
        (per-cell capped, ``core.scan.cloud.capped_sample``).
    coarse_cell : mm. Cell edge of that capped sampling (issue 12: every face keeps its share).
    scene_voxel : mm. Voxel edge of the scene cloud in which the jaw is looked for.
    scene_plane_distance : mm. Inlier distance of the RANSAC search for scene planes.
    scene_plane_factor : 1. A plane whose inliers span more than this times the jaw's
        extent is scene (table, vise face), not jaw, and is removed (``core.scan.scene``).
    scene_max_planes : count. Planes tried by that search.
    scene_size_ratio : 1. The largest scene, in jaw extents, that a scan in metres or
        inches is recognised as (×1000, ×25.4).
    scene_cluster_eps : mm. DBSCAN neighbourhood of the connected components of the rest.
    scene_cluster_min : count. DBSCAN core-point neighbours.
    scene_cut_keep : 1. Cutting a scene component at the jaw's depth along the extrusion
        (clutter on an end face) is accepted only when it keeps this share of the side-wall
        points inside that depth.
    simulator_angle_deg : degrees. A removed plane parallel to a missing datum face within
        this, and ``simulator_offset`` mm from it in the coarse pose, is that datum's
        simulator (ISO 5459).
    simulator_offset : mm. See ``simulator_angle_deg``.
    simulator_u : mm. Standard uncertainty of a datum simulator beyond its fit (the surface
        plate's flatness under the jaw and the contact; ISO 5459).
    match_retry_fraction : 1. Below this coarse match fraction, the profile match also starts
        from the corners of the box (clutter attached to the jaw).
    bestfit_min_info : count. The best fit on the non-functional faces must be constrained
        in every direction (x, z, rotation at a 50 mm lever) by at least this many
        points' worth of normal information, else the pose is unconstrained.
    axis_candidates : count. Directions tried by the extrusion-axis search (§5.3).
    icp_points : count. Points of the 2D ICP of the coarse profile match (§5.3).
    icp_iterations : count. Iterations per ICP distance stage.
    align_min_inliers : 1. Fraction of profile points within ``align_inlier_dist`` of the
        nominal needed to accept the coarse match (else AlignmentError / ScanSideError).
    align_inlier_dist : mm. Inlier distance of that test.
    face_search : mm. Half-width of the search zone around a nominal face line (finds the
        faces of a jaw whatever its state; the refit band then decides).
    face_normal_deg : degrees. Max angle between a voxel normal and the nominal face normal
        for the RANSAC face search.
    corner_trim : mm. Length cut from both ends of a face before its refit (corners and
        rounded edges are not the face).
    end_trim : mm. Points this close to the end faces y = 0, D are left out of profile fits.
    horizontal_search : mm. Half-height of the search zone of a tip's horizontal face.
    side_margin : 1. The other jaw's nominal must match this much better (fraction of the
        profile) before a scan is called the other side (ScanSideError).
    side_min_fraction : 1. ... and match at least this fraction of the profile itself (a
        partial view fits a mirrored other jaw about as badly as its own; issue 12).
    corner_split_sigmas : 1. The two horizontals of an opened shared corner must lie this many
        point sigmas apart to be told apart.
    robust_cut_sigmas : 1. Inside a refit band, points beyond this many robust (MAD) sigmas
        are left out.
    u_fit_floor : mm. Standard uncertainty added in quadrature to every measured vertex
        coordinate and profile deviation: alignment and face-extent effects that the
        per-point statistics do not capture (synthetic sweep: errors up to ~2x the purely
        statistical u; docs/inspection.md §5).
    """

    # --- mechanics ---
    tol_on_edge: float = 0.05
    tau_id: float = 1e-3
    tol_pen: float = 1e-3
    tau_lambda: float = 1e-6
    min_segment_length: float = 1e-9
    origin_tol: float = 1e-9
    det_rel: float = 1e-14
    jam_margin: float = 1e-9
    fc_rank_tol: float = 1e-9
    fc_lp_t: float = 1e-9
    fc_eps: float = 1e-9
    convex_tol: float = 1e-9
    grid_per_regime: int = 64
    root_xtol_deg: float = 1e-7
    strict: bool = False
    relative_lengths: bool = True
    reference_length: float = 103.25061743156793  # math.hypot(37.5, 96.2)
    # --- scan pipeline ---
    scanner_sigma: float = 0.02
    voxel_size: float = 1.0
    outlier_nb: int = 20
    outlier_std: float = 2.5
    normal_radius: float = 2.5
    axis_angle_deg: float = 5.0
    ransac_distance: float = 0.15
    ransac_iterations: int = 500
    refit_band: float = 0.25
    min_face_points: int = 30
    min_scan_points: int = 2000
    coverage_k: float = 2.0
    mesh_sample_density: float = 20.0
    mesh_min_points: int = 50_000
    mesh_max_points: int = 500_000
    extent_percentile: float = 0.5
    extent_ratio_lo: float = 0.4
    extent_ratio_hi: float = 2.5
    coarse_points: int = 200_000
    coarse_cell: float = 2.0
    scene_voxel: float = 3.0
    scene_plane_distance: float = 0.5
    scene_plane_factor: float = 1.15
    scene_max_planes: int = 6
    scene_size_ratio: float = 12.0
    scene_cluster_eps: float = 7.0
    scene_cluster_min: int = 4
    scene_cut_keep: float = 0.8
    simulator_angle_deg: float = 3.0
    simulator_offset: float = 2.0
    simulator_u: float = 0.003
    match_retry_fraction: float = 0.85
    bestfit_min_info: float = 30.0
    axis_candidates: int = 800
    icp_points: int = 1500
    icp_iterations: int = 8
    align_min_inliers: float = 0.4
    align_inlier_dist: float = 0.5
    face_search: float = 1.0
    face_normal_deg: float = 15.0
    corner_trim: float = 1.0
    end_trim: float = 0.5
    horizontal_search: float = 1.5
    side_margin: float = 0.1
    side_min_fraction: float = 0.75
    corner_split_sigmas: float = 6.0
    robust_cut_sigmas: float = 3.5
    u_fit_floor: float = 0.003

    def replace(self, **changes: Any) -> Tolerances:
        """Return a copy with ``changes`` applied (the object itself is frozen)."""
        return dataclasses.replace(self, **changes)

    def for_part(self, rho: float) -> Tolerances:
        """The mechanics lengths for a part with rho = max_j |v_j| (mm), issue 10 item 5.

        A copy with the length fields scaled by s = rho / reference_length (convex_tol by s^2)
        and ``relative_lengths = False``; ``self`` if already absolute. A rho that is not a
        positive finite number (a part validation rejects) leaves the values as they are.
        """
        if not self.relative_lengths:
            return self
        if not (math.isfinite(rho) and rho > 0.0):
            rho = math.nan
        key = (id(self), rho)
        hit = _SCALED.get(key)
        if hit is not None and hit[0] is self:
            return hit[1]
        out = self._scaled(rho)
        if len(_SCALED) >= 256:  # a bounded memo of immutable values (dataclasses.replace of
            _SCALED.clear()  # ~50 fields costs ~40 us, more than a Problem (1) stage)
        _SCALED[key] = (self, out)
        return out

    def _scaled(self, rho: float) -> Tolerances:
        if rho != rho:  # not a usable length: keep the values, mark them absolute
            return dataclasses.replace(self, relative_lengths=False)
        k = rho / self.reference_length
        return dataclasses.replace(
            self,
            tol_on_edge=self.tol_on_edge * k,
            tau_id=self.tau_id * k,
            tol_pen=self.tol_pen * k,
            tau_lambda=self.tau_lambda * k,
            min_segment_length=self.min_segment_length * k,
            origin_tol=self.origin_tol * k,
            convex_tol=self.convex_tol * k * k,
            relative_lengths=False,
        )

    def for_vertices(self, vertices: Any) -> Tolerances:
        """``for_part`` with rho = max |v_j| of ``vertices`` ((n, 2) mm, P at the origin)."""
        if not self.relative_lengths:
            return self
        try:
            pts = vertices.tolist() if hasattr(vertices, "tolist") else vertices
            rho = max(math.hypot(x, z) for x, z in pts)
        except (TypeError, ValueError):
            rho = math.nan
        return self.for_part(float(rho))


#: (id(base), rho) -> (base, scaled): ``Tolerances.for_part`` results (values are immutable)
_SCALED: dict[tuple[int, float], tuple[Tolerances, Tolerances]] = {}

DEFAULT_TOL = Tolerances()


# --- measurand parameters of a tolerance class (issue 12; docs/inspection.md §6) -----------


@dataclass(frozen=True, slots=True)
class MeasurandParams:
    """How the contact-face profile and its local defects are measured (DESIGN.md §4).

    They are limits of the tolerance class: a class that states them hashes them into its
    revision (``limits.measurand`` of the class file); a class stored without them is judged
    with these defaults, which are frozen for the method ``profile/filtered-1`` (changing a
    default means a new method name, so SPC never mixes the two).

    profile_filter : "gaussian". Gaussian profile filter (ISO 16610-21 weighting function,
        zero-order regression at the ends) along the profile.
    cutoff_mm : mm. Its cut-off wavelength lambda_c along the profile (50 % transmission).
    section_cutoff_mm : mm. Cut-off of the same Gaussian across the profile sections (along
        the extrusion): neighbouring sections are combined over this length, so scanner noise
        averages out while a defect wider than it keeps its height.
    end_trim_mm : mm. Cut from both ends of a contact face before its profile is evaluated
        (corners, edge rounding); the evaluated length is the face less twice this.
    min_defect_mm : mm. A region of the filtered face outside the profile zone is a local
        defect (``defect:<face>``) when its extent along or across the profile is at least this.
    """

    profile_filter: str = "gaussian"
    cutoff_mm: float = 8.0
    section_cutoff_mm: float = 8.0
    end_trim_mm: float = 1.0
    min_defect_mm: float = 1.0

    def to_dict(self) -> dict[str, Any]:
        """The class file's ``limits.measurand`` object."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, doc: Any) -> MeasurandParams:
        """Read ``limits.measurand``: every key, the values checked (ValueError says which)."""
        if not isinstance(doc, dict):
            raise ValueError("measurand must be an object")
        names = [f.name for f in dataclasses.fields(cls)]
        extra, missing = sorted(set(doc) - set(names)), sorted(set(names) - set(doc))
        if extra or missing:
            raise ValueError(f"measurand: unknown keys {extra}, missing keys {missing}")
        out = cls(**{k: doc[k] for k in names})
        out.check()
        return out

    def check(self) -> None:
        """ValueError naming the first parameter out of range."""
        if self.profile_filter != "gaussian":
            raise ValueError(f"profile_filter must be 'gaussian', got {self.profile_filter!r}")
        for name, lo, hi in (
            ("cutoff_mm", 0.08, 25.0),
            ("section_cutoff_mm", 0.08, 100.0),
            ("end_trim_mm", 0.0, 10.0),
            ("min_defect_mm", 0.05, 50.0),
        ):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not lo <= float(v) <= hi:
                raise ValueError(f"{name} must be a number of mm in [{lo}, {hi}], got {v!r}")


DEFAULT_MEASURAND = MeasurandParams()
