"""The nominal jaw of one side as the scan pipeline needs it (DESIGN.md §2, §4, §5).

A :class:`NominalJaw` holds the J_max segments of one jaw, its resolved plate, which
endpoints are fixed (the toppling vertex A on jaw R, the pushing vertex A' on jaw L) and
which are tips, the shared corners (e.g. a2 = a3), and the class limits. It builds

* the profile polygon of any jaw state J(lambda) (union of module trapezoids and plate,
  MECHANICS.md §1.6) - used by the synthetic scan generator and the overlay;
* the *class-invariant* profile lines (plate faces, full plate front, contact segments)
  that every J(lambda), 0 <= lambda <= lambda_max, lies on - used by the coarse 2D match so
  that the unknown lambda of a scanned jaw does not bias its pose.

Conventions: W frame at the final grasp (x toward jaw R, z up), mm. The outward normal of a
profile face points away from the jaw material.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from core.errors import GeometryError
from core.mechanics.design import Design, Plate, jaw, module_polygons, resolve_plate
from core.tolerances import DEFAULT_MEASURAND, DEFAULT_TOL, MeasurandParams, Tolerances
from core.typed import Array, Points2D, Side, readonly

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = [
    "NominalJaw",
    "endpoint_label",
    "jaw_state_segments",
    "nominal_from_class",
    "nominal_from_design",
    "profile_polygon",
]


def endpoint_label(side: Side, k: int, end: int) -> str:
    """Label of an endpoint: ``R1.p`` = jaw R, first segment, its p (interfaces.md)."""
    return f"{'R' if side == 'right' else 'L'}{k + 1}.{'pq'[end]}"


@dataclass(frozen=True, slots=True)
class NominalJaw:
    """J_max of one jaw with the roles and limits of its tolerance class (DESIGN.md §4).

    Attributes
    ----------
    side : "right" | "left".
    segments : (m, 2, 2) float, mm, W. J_max segments ``[p, q]`` in the nominal order.
    plate : the resolved plate of the class (not toleranced).
    fixed : (m, 2) bool. True where the endpoint is the side's contact vertex (A on R, A' on L).
    contact : (2,) float, mm. The nominal A (R) or A' (L); NaN when the class has none.
    lambda_max : float | None, mm. None when the class is empty.
    t_vertex, t_profile : mm. Limits of DESIGN.md §4.
    scanner_sigma : mm. The scanner's stated accuracy (1 sigma).
    measurand : the class's measurand parameters (profile filter, end trim, defect size).
    registration_error : mm. The scanner's multi-view registration error (1 sigma per view;
        a station's, 0 when none is stated): a systematic term of every position (not /sqrt n).
    """

    side: Side
    segments: Array
    plate: Plate
    fixed: Array
    contact: Array
    lambda_max: float | None
    t_vertex: float
    t_profile: float
    scanner_sigma: float
    measurand: MeasurandParams = DEFAULT_MEASURAND
    registration_error: float = 0.0

    @property
    def m(self) -> int:
        """Number of modules (segments)."""
        return int(self.segments.shape[0])

    @property
    def sign(self) -> float:
        """+1 for jaw R (plate on +x side of the front face), -1 for jaw L."""
        return 1.0 if self.side == "right" else -1.0

    @property
    def x_back(self) -> float:
        """mm, W x of the plate back face = datum D1 (DESIGN.md §2)."""
        return self.plate.x_front + self.sign * self.plate.thickness

    def labels(self) -> list[str]:
        """Segment labels ``R1, R2, ...`` / ``L1, ...`` (interfaces.md)."""
        pre = "R" if self.side == "right" else "L"
        return [f"{pre}{k + 1}" for k in range(self.m)]

    def direction(self, k: int) -> Array:
        """(2,) unit direction p -> q of segment k."""
        p, q = self.segments[k]
        d = q - p
        return np.asarray(d / np.hypot(d[0], d[1]), dtype=np.float64)

    def outward_normal(self, k: int) -> Array:
        """(2,) unit normal of contact face k pointing away from the jaw material."""
        e = self.direction(k)
        n = np.array([-e[1], e[0]])
        if n[0] * self.sign > 0:  # material lies toward the plate (sign * +x)
            n = -n
        return n

    def shared_corners(
        self, tol: Tolerances = DEFAULT_TOL
    ) -> list[tuple[tuple[int, int], tuple[int, int]]]:
        """Pairs of endpoints ((k, end), (k', end')) that coincide in J_max (e.g. a2 = a3)."""
        pts = self.segments.reshape(-1, 2)
        out: list[tuple[tuple[int, int], tuple[int, int]]] = []
        for i in range(len(pts)):
            for j in range(i + 1, len(pts)):
                if i // 2 != j // 2 and np.hypot(*(pts[i] - pts[j])) <= tol.tol_on_edge:
                    out.append(((i // 2, i % 2), (j // 2, j % 2)))
        return out

    def state(self, lam: float) -> Array:
        """(m, 2, 2) segments of J(lambda): tips moved by lam toward the other end (§10)."""
        return jaw_state_segments(self.segments, self.fixed, lam)

    def polygon(self, segments: Array | None = None) -> Points2D:
        """(k, 2) CCW outline of the jaw profile for ``segments`` (default J_max)."""
        segs = self.segments if segments is None else segments
        return profile_polygon(segs, self.plate, self.side)

    def invariant_lines(self) -> list[tuple[str, Array, Array]]:
        """Profile lines shared by every J(lambda) of the class: (name, start, end).

        Plate back (D1), bottom (D2), top, the full plate front and the J_max contact
        segments. The module horizontals move with lambda and are left out.
        """
        pl = self.plate
        xb, xf = self.x_back, pl.x_front
        out: list[tuple[str, Array, Array]] = [
            ("D1", np.array([xb, pl.z_lo]), np.array([xb, pl.z_hi])),
            ("D2", np.array([xf, pl.z_lo]), np.array([xb, pl.z_lo])),
            ("top", np.array([xf, pl.z_hi]), np.array([xb, pl.z_hi])),
            ("front", np.array([xf, pl.z_lo]), np.array([xf, pl.z_hi])),
        ]
        shared = {e for pair in self.shared_corners() for e in pair}
        for k, lab in enumerate(self.labels()):
            out.append((lab, self.segments[k, 0].copy(), self.segments[k, 1].copy()))
            for end in (0, 1):
                if self.fixed[k, end] and (k, end) not in shared:
                    w = self.segments[k, end]
                    out.append((f"{lab}.{'pq'[end]}", w.copy(), np.array([xf, w[1]])))
        return out

    def extent(self) -> float:
        """mm, diagonal of the J_max solid's bounding box (profile bbox x depth)."""
        poly = self.polygon()
        w, h = np.ptp(poly, axis=0)
        return float(np.sqrt(w * w + h * h + self.plate.depth**2))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (W, mm)."""
        return {
            "side": self.side,
            "segments": self.segments.tolist(),
            "plate": {
                "x_front": self.plate.x_front,
                "thickness": self.plate.thickness,
                "z_lo": self.plate.z_lo,
                "z_hi": self.plate.z_hi,
                "depth": self.plate.depth,
            },
            "fixed": self.fixed.tolist(),
            "lambda_max": self.lambda_max,
        }


def jaw_state_segments(segments: Array, fixed: Array, lam: float) -> Array:
    """(m, 2, 2) segments of J(lambda) (paper §4.4, MECHANICS.md §10).

    Every tip (non-fixed endpoint) moves by ``lam`` mm along its segment toward the other
    endpoint; fixed endpoints (A, A') stay. ``lam < 0`` extends the segment beyond J_max.
    """
    segs = np.array(segments, dtype=np.float64).reshape(-1, 2, 2)
    fx = np.asarray(fixed, dtype=bool).reshape(-1, 2)
    out = segs.copy()
    for k in range(len(segs)):
        p, q = segs[k]
        d = q - p
        e = d / np.hypot(d[0], d[1])
        if not fx[k, 0]:
            out[k, 0] = p + lam * e
        if not fx[k, 1]:
            out[k, 1] = q - lam * e
    return out


def profile_polygon(segments: Array, plate: Plate, side: Side) -> Points2D:
    """(k, 2) CCW outline of J_X = union of module trapezoids and plate (MECHANICS.md §1.6).

    Collinear outline vertices are removed. Raises GeometryError when the union is not
    one simple polygon (e.g. a module detached from the plate).
    """
    polys = [Polygon(p) for p in module_polygons(segments, plate, side)]
    union = shapely.union_all([p.buffer(0) for p in polys])
    union = shapely.set_precision(union, 1e-9)
    if union.geom_type != "Polygon":
        raise GeometryError(f"jaw profile is not one polygon ({union.geom_type})")
    union = union.simplify(1e-9)
    ring = np.asarray(union.exterior.coords, dtype=np.float64)[:-1]
    x, z = ring[:, 0], ring[:, 1]
    area2 = float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))
    if area2 < 0:
        ring = ring[::-1].copy()
    return ring


def _fixed_mask(segments: Array, contact: Array | None, tol: Tolerances) -> Array:
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    if contact is None or not np.all(np.isfinite(contact)):
        return np.zeros((len(segs), 2), dtype=bool)
    d = np.hypot(*(segs - np.asarray(contact)[None, None, :]).transpose(2, 0, 1))
    return np.asarray(d <= tol.tol_on_edge, dtype=bool)


def nominal_from_design(
    design: Design,
    side: Side,
    *,
    contact: Array | None,
    lambda_max: float | None,
    t_vertex: float = 0.10,
    t_profile: float = 0.10,
    scanner_sigma: float | None = None,
    measurand: MeasurandParams = DEFAULT_MEASURAND,
    tol: Tolerances = DEFAULT_TOL,
) -> NominalJaw:
    """NominalJaw of ``side`` from a design and explicit class data.

    ``contact`` is A for jaw R or A' for jaw L (W, mm); the endpoints within
    ``tol.tol_on_edge`` of it are fixed, all others are tips (paper §1).
    """
    segs = np.asarray(jaw(design, side).segments, dtype=np.float64).reshape(-1, 2, 2)
    c = np.full(2, np.nan) if contact is None else np.asarray(contact, dtype=np.float64)
    fx = _fixed_mask(segs, contact, tol)
    fx.setflags(write=False)
    return NominalJaw(
        side=side,
        segments=readonly(segs),
        plate=resolve_plate(design, side),
        fixed=fx,
        contact=readonly(c),
        lambda_max=lambda_max,
        t_vertex=float(t_vertex),
        t_profile=float(t_profile),
        scanner_sigma=float(tol.scanner_sigma if scanner_sigma is None else scanner_sigma),
        measurand=measurand,
    )


def nominal_from_class(
    tclass: ToleranceClass, side: Side, tol: Tolerances = DEFAULT_TOL
) -> NominalJaw:
    """NominalJaw of ``side`` from a ``core.mechanics.tolerance_class.ToleranceClass`` (DESIGN.md §4)."""
    contact = tclass.toppling_vertex if side == "right" else tclass.pushing_vertex
    return nominal_from_design(
        tclass.design,
        side,
        contact=None if contact is None else np.asarray(contact, dtype=np.float64),
        lambda_max=None if tclass.lambda_max is None else float(tclass.lambda_max),
        t_vertex=float(tclass.t_vertex),
        t_profile=float(tclass.t_profile),
        scanner_sigma=float(tclass.scanner_sigma),
        measurand=tclass.measurand_params,
        tol=tol,
    )
