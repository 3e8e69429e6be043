"""Validation of a design, MECHANICS.md §1 steps 1-6 (contacts, step 7, are in core.contacts).

Every failure is a *validation code* (a completed computation, verdict not admissible), never
an exception. Order and stop rules (§1): steps 1-3b are all evaluated (a step whose inputs are
undefined is skipped), then stop on any failure; steps 4-5 are both evaluated, then stop on any
failure; step 6 (INPUT_PLATE) never stops.

Decisions where §1 is silent (docs/mechanics.md §V):

* ``l_min < 0`` is listed under both 3b (INPUT_FRICTION) and 4 (INPUT_SEGMENT); 3b comes first
  and stops, so it is reported as INPUT_FRICTION.
* v_1 = (0, 0) and e_1 on the table are checked to ``tol.origin_tol`` (mm).
* A jaw without segments is INPUT_SEGMENT. A segment is degenerate (INPUT_SEGMENT) when its
  snapped length is <= ``tol.min_segment_length`` and horizontal when |z_q - z_p| is.
* INPUT_COM is evaluated whenever the polygon has >= 3 vertices (point-in-polygon on the given
  polygon); INPUT_THETA whenever it has >= 2 vertices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.design import Design, Plate, resolve_plate
from core.geometry import PartGeometry, cross2, part_geometry
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side, Vec2


def _next(a: Array) -> Array:
    """a shifted by one along axis 0 (a[1], ..., a[n-1], a[0]); cheaper than np.roll."""
    return np.concatenate((a[1:], a[:1]))


__all__ = [
    "SIDES",
    "SegmentInfo",
    "ValidatedDesign",
    "ValidationIssue",
    "segment_label",
    "validate_design",
]

SIDES: tuple[Side, Side] = ("right", "left")


@dataclass(frozen=True, slots=True)
class ValidationIssue:
    """One validation code with a message a tooling engineer can act on."""

    code: str
    message: str
    where: str = ""

    def to_dict(self) -> dict[str, str]:
        """``{"code", "message", "where"}``."""
        return {"code": self.code, "message": self.message, "where": self.where}


@dataclass(frozen=True, slots=True, eq=False)
class SegmentInfo:
    """A segment after assignment and snapping (§1.4).

    label : "R1", "R2", ... / "L1", ... (interfaces.md). side, index : jaw and 0-based index.
    edge : 0-based part edge index i (e_{i+1} in 1-based labels), -1 if unassigned.
    p, q : (2,) snapped endpoints in W (mm). snap : (2,) snap distances of p, q (mm).
    distance : max endpoint distance from the assigned edge line (mm).
    """

    label: str
    side: Side
    index: int
    edge: int
    p: Vec2
    q: Vec2
    snap: tuple[float, float]
    distance: float

    @property
    def length(self) -> float:
        """Snapped length (mm)."""
        return float(np.hypot(*(self.q - self.p)))


@dataclass(frozen=True, slots=True, eq=False)
class ValidatedDesign:
    """Result of §1 steps 1-6.

    issues : validation codes found, in evaluation order. stopped : evaluation must end.
    geometry : part geometry when steps 1-3 passed, else None.
    segments : per side, the assigned and snapped segments (empty when step 4 was not reached).
    plates : resolved plates per side (None when not reached or undefined).
    """

    design: Design
    issues: tuple[ValidationIssue, ...]
    stopped: bool
    geometry: PartGeometry | None
    segments: dict[Side, tuple[SegmentInfo, ...]] = field(default_factory=dict)
    plates: dict[Side, Plate | None] = field(default_factory=dict)

    @property
    def codes(self) -> tuple[str, ...]:
        """Sorted distinct codes."""
        return tuple(sorted({i.code for i in self.issues}))

    def endpoints(self, side: Side) -> list[tuple[str, Vec2]]:
        """[(name, point)] of the snapped endpoints of jaw ``side``: "R1.p", "R1.q", ..."""
        out: list[tuple[str, Vec2]] = []
        for s in self.segments.get(side, ()):
            out.append((f"{s.label}.p", s.p))
            out.append((f"{s.label}.q", s.q))
        return out

    def to_dict(self) -> dict[str, Any]:
        """The §11 ``validation`` node."""
        segs = []
        for side in SIDES:
            for s in self.segments.get(side, ()):
                segs.append(
                    {
                        "label": s.label,
                        "side": side,
                        "edge": None if s.edge < 0 else f"e{s.edge + 1}",
                        "p": s.p.tolist(),
                        "q": s.q.tolist(),
                        "snap_mm": list(s.snap),
                        "distance_mm": s.distance,
                        "length_mm": s.length,
                    }
                )
        return {
            "ok": not self.issues,
            "errors": [i.to_dict() for i in self.issues],
            "stopped": self.stopped,
            "segments": segs,
        }


def segment_label(side: Side, index: int) -> str:
    """ "R1" for the first right segment, "L2" for the second left one (interfaces.md)."""
    return f"{'R' if side == 'right' else 'L'}{index + 1}"


def _check_part(design: Design, tol: Tolerances, out: list[ValidationIssue]) -> bool:
    v = design.part.vertices
    n = len(v)
    ok = True

    def bad(msg: str) -> None:
        nonlocal ok
        ok = False
        out.append(ValidationIssue("INPUT_PART", msg, "part.vertices"))

    if n < 3:
        bad(f"the part needs at least 3 vertices, got {n}")
        return False
    if np.hypot(*v[0]) > tol.origin_tol:
        bad(f"v1 must be the pivot P at (0, 0), got ({v[0, 0]:g}, {v[0, 1]:g})")
    if abs(v[1, 1]) > tol.origin_tol or v[1, 0] <= 0:
        bad(f"v2 must be (x2 > 0, 0) so that e1 lies on the table, got ({v[1, 0]:g}, {v[1, 1]:g})")
    e = _next(v) - v
    ln = np.hypot(e[:, 0], e[:, 1])
    if (ln <= tol.min_segment_length).any():
        j = int(np.argmin(ln))
        bad(f"repeated vertex: v{j + 1} and v{(j + 1) % n + 1} coincide")
        return False
    turn = cross2(e, _next(e))
    if (turn <= tol.convex_tol).any():
        j = int(np.argmin(turn))
        kind = "collinear" if abs(turn[j]) <= tol.convex_tol else "a reflex (clockwise) turn"
        bad(f"the part must be strictly convex and counter-clockwise: {kind} at v{(j + 1) % n + 1}")
    else:
        # all left turns: CCW and convex iff the edge directions wind once
        ang = np.arctan2(turn, np.einsum("ij,ij->i", e, _next(e)))
        if abs(float(ang.sum()) - 2 * math.pi) > 1e-6:
            bad("the part polygon is self-intersecting (its edges wind more than once)")
    if n >= 3 and (v[2:, 1] <= 0).any():
        j = int(np.argmin(v[2:, 1])) + 3
        bad(f"v{j} must lie above the table (z > 0), got z = {v[j - 1, 1]:g}")
    return ok


def _point_in_polygon(pt: Vec2, poly: Any) -> bool:
    x, z = float(pt[0]), float(pt[1])
    inside = False
    n = len(poly)
    for a in range(n):
        x1, z1 = poly[a]
        x2, z2 = poly[(a + 1) % n]
        if (z1 > z) != (z2 > z):
            xi = x1 + (z - z1) * (x2 - x1) / (z2 - z1)
            if xi > x:
                inside = not inside
    return inside


def _check_com(design: Design, part_ok: bool, out: list[ValidationIssue]) -> bool:
    v, c = design.part.vertices, design.part.com
    if len(v) < 3:
        return True  # undefined: skipped
    ok = True
    if part_ok:
        e = _next(v) - v
        strictly = bool((cross2(e, c[None, :] - v) > 0).all())
    else:
        strictly = _point_in_polygon(c, v)
    if not strictly:
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_COM",
                f"the COM ({c[0]:g}, {c[1]:g}) must lie strictly inside the part",
                "part.com",
            )
        )
    if not (0 < c[0] < v[1, 0]):
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_COM",
                f"the initial pose is not stable on e1: need 0 < x_c < x2 = {v[1, 0]:g}, got x_c = {c[0]:g}",
                "part.com",
            )
        )
    return ok


def _check_theta(design: Design, out: list[ValidationIssue]) -> bool:
    v = design.part.vertices
    th = design.part.theta_f_deg
    if not 0 < th < 180:
        out.append(
            ValidationIssue(
                "INPUT_THETA",
                f"theta_f must lie in (0, 180) degrees, got {th:g}",
                "part.theta_f_deg",
            )
        )
        return False
    if len(v) < 2:
        return True
    land = 180.0 - math.degrees(float(np.max(np.arctan2(v[1:, 1], v[1:, 0]))))
    if th >= land:
        out.append(
            ValidationIssue(
                "INPUT_THETA",
                f"theta_f = {th:g} deg must be below theta_land = {land:.3f} deg (a second vertex "
                "would reach the table)",
                "part.theta_f_deg",
            )
        )
        return False
    return True


def _check_friction(design: Design, out: list[ValidationIssue]) -> bool:
    ok = True
    for name, fr in (
        ("mu_gripper", design.part.mu_gripper),
        ("mu_surface", design.part.mu_surface),
    ):
        if not (0 <= fr.lo <= fr.hi):
            ok = False
            out.append(
                ValidationIssue(
                    "INPUT_FRICTION",
                    f"{name} needs 0 <= min <= max, got [{fr.lo:g}, {fr.hi:g}]",
                    f"part.{name}",
                )
            )
    if design.part.vertex_clearance < 0:
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_FRICTION",
                f"vertex_clearance must be >= 0, got {design.part.vertex_clearance:g}",
                "part.vertex_clearance",
            )
        )
    if design.min_contact_length < 0:
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_FRICTION",
                f"min_contact_length must be >= 0, got {design.min_contact_length:g}",
                "min_contact_length",
            )
        )
    return ok


def _assign(
    geom: PartGeometry, side: Side, tol: Tolerances, out: list[ValidationIssue], design: Design
) -> tuple[SegmentInfo, ...]:
    segs = design.right.segments if side == "right" else design.left.segments
    if len(segs) == 0:
        out.append(ValidationIssue("INPUT_SEGMENT", f"jaw {side} has no segments", side))
        return ()
    vf = geom.final_vertices()
    phi = geom.psi + geom.theta_f
    u = np.column_stack([np.cos(phi), np.sin(phi)])
    res: list[SegmentInfo] = []
    # every segment of the jaw at once: (S, n, 2) distances from / abscissae along each edge line
    all_ends = np.asarray(segs, dtype=np.float64).reshape(-1, 2, 2)  # (S, 2, 2)
    all_rel = all_ends[:, None, :, :] - vf[None, :, None, :]  # (S, n, 2, 2)
    all_dist = np.abs(
        u[None, :, None, 0] * all_rel[..., 1] - u[None, :, None, 1] * all_rel[..., 0]
    )  # (S, n, 2), cross2(u, rel)
    all_along = u[None, :, None, 0] * all_rel[..., 0] + u[None, :, None, 1] * all_rel[..., 1]
    all_worst = all_dist.max(axis=2)  # (S, n)
    all_inside = (
        (all_along >= -tol.tol_on_edge)
        & (all_along <= geom.length[None, :, None] + tol.tol_on_edge)
    ).all(axis=2)
    all_cand = np.where(all_inside, all_worst, np.inf)
    best = all_cand.argmin(axis=1)
    for idx, (p, q) in enumerate(segs):
        label = segment_label(side, idx)
        ends, along, worst = all_ends[idx], all_along[idx], all_worst[idx]
        cand = all_cand[idx]
        i = int(best[idx])
        if not np.isfinite(cand[i]) or cand[i] > tol.tol_on_edge:
            # report the nearest edge by distance to the edge segment
            s = np.clip(along, 0, geom.length[:, None])
            foot = vf[:, None, :] + s[..., None] * u[:, None, :]
            dseg = np.hypot(*(ends[None] - foot).transpose(2, 0, 1)).max(axis=1)
            j = int(np.argmin(dseg))
            out.append(
                ValidationIssue(
                    "INPUT_SEGMENT",
                    f"segment {label} does not lie on a part edge at theta_f: nearest is e{j + 1}, "
                    f"max endpoint distance {dseg[j]:.4f} mm > tol_on_edge {tol.tol_on_edge:g} mm",
                    label,
                )
            )
            res.append(
                SegmentInfo(
                    label, side, idx, -1, p.copy(), q.copy(), (math.nan, math.nan), float(dseg[j])
                )
            )
            continue
        s = np.clip(along[i], 0.0, geom.length[i])
        snapped = vf[i][None, :] + s[:, None] * u[i][None, :]
        snap = np.hypot(*(snapped - ends).T)
        sp, sq = snapped[0].copy(), snapped[1].copy()
        sp.setflags(write=False)
        sq.setflags(write=False)
        info = SegmentInfo(
            label, side, idx, i, sp, sq, (float(snap[0]), float(snap[1])), float(worst[i])
        )
        res.append(info)
        if info.length <= tol.min_segment_length:
            out.append(
                ValidationIssue(
                    "INPUT_SEGMENT",
                    f"segment {label} is degenerate (length {info.length:.3g} mm)",
                    label,
                )
            )
        elif abs(sq[1] - sp[1]) <= tol.min_segment_length:
            out.append(
                ValidationIssue(
                    "INPUT_SEGMENT",
                    f"segment {label} is horizontal (a module needs a slanted face)",
                    label,
                )
            )
    return tuple(res)


def _check_sides(
    geom: PartGeometry, segs: tuple[SegmentInfo, ...], out: list[ValidationIssue]
) -> None:
    for s in segs:
        if s.edge < 0:
            continue
        sphi = math.sin(float(geom.psi[s.edge]) + geom.theta_f)
        if (s.side == "right" and sphi <= 0) or (s.side == "left" and sphi >= 0):
            want = "+x (jaw R)" if sphi > 0 else "-x (jaw L)"
            out.append(
                ValidationIssue(
                    "WRONG_SIDE",
                    f"segment {s.label} of jaw {s.side} lies on e{s.edge + 1}, which at theta_f faces "
                    f"{want}",
                    s.label,
                )
            )


def _check_plate(
    side: Side, plate: Plate, segs: tuple[SegmentInfo, ...], out: list[ValidationIssue]
) -> None:
    where = f"jaws.{side}.plate"
    for s in segs:
        for name, pt in (("p", s.p), ("q", s.q)):
            behind = pt[0] > plate.x_front if side == "right" else pt[0] < plate.x_front
            if behind:
                out.append(
                    ValidationIssue(
                        "INPUT_PLATE",
                        f"endpoint {s.label}.{name} x = {pt[0]:.3f} lies behind the plate front "
                        f"x_front = {plate.x_front:.3f}",
                        where,
                    )
                )
    if plate.z_lo <= 0:
        out.append(
            ValidationIssue(
                "INPUT_PLATE", f"plate z_lo = {plate.z_lo:g} must be above the table", where
            )
        )
    if plate.z_hi <= plate.z_lo:
        out.append(
            ValidationIssue(
                "INPUT_PLATE",
                f"plate z_hi = {plate.z_hi:g} must exceed z_lo = {plate.z_lo:g}",
                where,
            )
        )
    if plate.thickness <= 0:
        out.append(
            ValidationIssue(
                "INPUT_PLATE", f"plate thickness {plate.thickness:g} must be positive", where
            )
        )


def validate_design(design: Design, tol: Tolerances = DEFAULT_TOL) -> ValidatedDesign:
    """MECHANICS.md §1 steps 1-6: codes, snapping, plates.

    Returns
    -------
    ValidatedDesign
        ``stopped`` is True when a stop rule fired; ``geometry`` is set once steps 1-3b passed.
    """
    issues: list[ValidationIssue] = []
    part_ok = _check_part(design, tol, issues)
    _check_com(design, part_ok, issues)
    _check_theta(design, issues)
    _check_friction(design, issues)
    if issues:
        return ValidatedDesign(design, tuple(issues), True, None)
    geom = part_geometry(
        design.part.vertices, design.part.com, math.radians(design.part.theta_f_deg)
    )
    segs = {side: _assign(geom, side, tol, issues, design) for side in SIDES}
    for side in SIDES:
        _check_sides(geom, segs[side], issues)
    if issues:
        return ValidatedDesign(design, tuple(issues), True, geom, segs, {})
    plates: dict[Side, Plate | None] = {}
    for side in SIDES:
        plate = resolve_plate(design, side)
        plates[side] = plate
        _check_plate(side, plate, segs[side], issues)
    return ValidatedDesign(design, tuple(issues), False, geom, segs, plates)
