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
from dataclasses import dataclass
from typing import Any

__all__ = ["DEFAULT_TOL", "Tolerances"]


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
    det_rel : 1. |Delta|/rho at or below this is a JAM (§5.2).
    jam_margin : 1. m_jam must exceed this (§5.3).
    fc_rank_tol : 1. Relative SVD tolerance of the form-closure rank test (§9).
    fc_lp_t : 1. LP value t* must exceed this (§9).
    fc_eps : 1. Ferrari-Canny margin must exceed this (§9).
    convex_tol : mm^2. Cross products at or below this count as collinear (§1.1).
    grid_per_regime : count. Fixed sample grid per regime before Brent (§5.6).
    root_xtol_deg : degrees. Brent bracketing resolution for theta roots (§5.6).
    strict : bool. Run expensive self-checks (the test suite turns it on).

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
    """

    # --- mechanics ---
    tol_on_edge: float = 0.05
    tau_id: float = 1e-3
    tol_pen: float = 1e-3
    tau_lambda: float = 1e-6
    min_segment_length: float = 1e-9
    det_rel: float = 1e-14
    jam_margin: float = 1e-9
    fc_rank_tol: float = 1e-9
    fc_lp_t: float = 1e-9
    fc_eps: float = 1e-9
    convex_tol: float = 1e-9
    grid_per_regime: int = 64
    root_xtol_deg: float = 1e-7
    strict: bool = False
    # --- scan pipeline ---
    scanner_sigma: float = 0.02
    voxel_size: float = 0.5
    outlier_nb: int = 20
    outlier_std: float = 2.5
    normal_radius: float = 1.5
    axis_angle_deg: float = 5.0
    ransac_distance: float = 0.15
    ransac_iterations: int = 500
    refit_band: float = 0.25
    min_face_points: int = 30
    min_scan_points: int = 2000
    coverage_k: float = 2.0

    def replace(self, **changes: Any) -> Tolerances:
        """Return a copy with ``changes`` applied (the object itself is frozen)."""
        return dataclasses.replace(self, **changes)


DEFAULT_TOL = Tolerances()
