"""Validation of a design, MECHANICS.md §1 steps 1-6 (contacts, step 7, are in core.mechanics.contacts).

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

Implementation: the per-vertex and per-segment scalar work runs on Python floats (n, m ~ 10,
where each numpy call costs more than the arithmetic); quantities that later stages consume
(PartGeometry arrays, final-pose vertices, edge directions at theta_f) keep their numpy
evaluation so their values are unchanged. Plates are resolved (``core.mechanics.validation``)
with the rules of ``core.mechanics.design.resolve_plate`` from the final-pose vertices already computed.
The snapped endpoints of both jaws are views of one array and are also kept as floats
(``ValidatedDesign.endpoint_xz``) for the identification; messages are formatted only when an
issue is reported (endpoint names are formatted once at import).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.errors import GeometryError
from core.mechanics.design import (
    DEFAULT_PLATE_DEPTH,
    DEFAULT_PLATE_MARGIN,
    DEFAULT_PLATE_THICKNESS,
    Design,
    JawSpec,
    Plate,
    PlateSpec,
)
from core.mechanics.geometry import PartGeometry, part_geometry
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side, Vec2

__all__ = [
    "SIDES",
    "SegmentInfo",
    "ValidatedDesign",
    "ValidationIssue",
    "segment_label",
    "validate_design",
]


def _edges(xs: list[float], zs: list[float]) -> tuple[list[float], list[float]]:
    """Edge vectors e_j = v_{j+1} - v_j (cyclic) of a polygon given as coordinate lists."""
    ex = [b - a for a, b in zip(xs, xs[1:] + xs[:1], strict=True)]
    ez = [b - a for a, b in zip(zs, zs[1:] + zs[:1], strict=True)]
    return ex, ez


def _point_in_polygon(x: float, z: float, xs: list[float], zs: list[float]) -> bool:
    inside = False
    n = len(xs)
    for a in range(n):
        x1, z1 = xs[a], zs[a]
        x2, z2 = xs[(a + 1) % n], zs[(a + 1) % n]
        if (z1 > z) != (z2 > z):
            xi = x1 + (z - z1) * (x2 - x1) / (z2 - z1)
            if xi > x:
                inside = not inside
    return inside


_NO_PLATE = PlateSpec()


def _plate(jaw: JawSpec, raw: list[list[list[float]]], xs_final: list[float]) -> Plate:
    """``core.mechanics.design.resolve_plate(design, jaw.side)`` (MECHANICS §1.6) with the final-pose vertex
    abscissae (``xs_final``, x of R(theta_f) v_j, the same values as ``final_part_vertices``)
    and the given endpoints (``raw``) already at hand as floats; same rules, same values.

    Defaults: x_front = extreme x (max for R, min for L) over the jaw's endpoints and the
    final-pose vertices, moved DEFAULT_PLATE_MARGIN outward; z_lo = z_min - min(margin, z_min/2),
    z_hi = z_max + margin; thickness, depth defaults. Explicit fields override one by one.
    """
    spec = jaw.plate or _NO_PLATE
    x_f, z_lo, z_hi = spec.x_front, spec.z_lo, spec.z_hi
    if x_f is None or z_lo is None or z_hi is None:
        if not raw:
            raise GeometryError(f"jaw {jaw.side} has no segments: its plate defaults are undefined")
        (px, pz), (qx, qz) = raw[0]
        x_min = x_max = px
        z_min = z_max = pz
        for (px, pz), (qx, qz) in raw:
            for x, z in ((px, pz), (qx, qz)):
                if x < x_min:
                    x_min = x
                elif x > x_max:
                    x_max = x
                if z < z_min:
                    z_min = z
                elif z > z_max:
                    z_max = z
        if x_f is None:
            if jaw.side == "right":
                x_f = max(x_max, max(xs_final)) + DEFAULT_PLATE_MARGIN
            else:
                x_f = min(x_min, min(xs_final)) - DEFAULT_PLATE_MARGIN
        if z_lo is None:
            z_lo = z_min - min(DEFAULT_PLATE_MARGIN, z_min / 2.0)
        if z_hi is None:
            z_hi = z_max + DEFAULT_PLATE_MARGIN
    return Plate(
        float(x_f),
        DEFAULT_PLATE_THICKNESS if spec.thickness is None else spec.thickness,
        float(z_lo),
        float(z_hi),
        DEFAULT_PLATE_DEPTH if spec.depth is None else spec.depth,
    )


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
    endpoint_xz : per side, when steps 1-5 passed, the snapped endpoints as (x, z) floats (mm, W),
        in the order of ``endpoints`` (p, q of every segment): the values of the arrays, for the
        scalar work of contact identification (§2.5).
    """

    design: Design
    issues: tuple[ValidationIssue, ...]
    stopped: bool
    geometry: PartGeometry | None
    segments: dict[Side, tuple[SegmentInfo, ...]] = field(default_factory=dict)
    plates: dict[Side, Plate | None] = field(default_factory=dict)
    endpoint_xz: dict[Side, list[tuple[float, float]]] = field(default_factory=dict, repr=False)

    @property
    def codes(self) -> tuple[str, ...]:
        """Sorted distinct codes."""
        return tuple(sorted({i.code for i in self.issues}))

    def endpoints(self, side: Side) -> list[tuple[str, Vec2]]:
        """[(name, point)] of the snapped endpoints of jaw ``side``: "R1.p", "R1.q", ..."""
        out: list[tuple[str, Vec2]] = []
        for s in self.segments.get(side, ()):
            label, name_p, name_q = _names(s.side, s.index)
            if label != s.label:  # not the standard label (interfaces.md): format it
                name_p, name_q = f"{s.label}.p", f"{s.label}.q"
            out.append((name_p, s.p))
            out.append((name_q, s.q))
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


#: (label, "label.p", "label.q") of the first segments of each jaw, formatted once at import
_NAMES: dict[str, list[tuple[str, str, str]]] = {
    side: [(lab, f"{lab}.p", f"{lab}.q") for lab in (segment_label(side, i) for i in range(32))]
    for side in SIDES
}


def _names(side: Side, index: int) -> tuple[str, str, str]:
    """(label, endpoint name of p, of q) of segment ``index`` of jaw ``side``."""
    names = _NAMES.get(side, ())
    if 0 <= index < len(names):
        return names[index]
    lab = segment_label(side, index)
    return lab, f"{lab}.p", f"{lab}.q"


def _check_part(
    xs: list[float], zs: list[float], tol: Tolerances, out: list[ValidationIssue]
) -> tuple[bool, tuple[list[float], list[float]] | None]:
    """§1.1 on the vertex coordinates; returns (ok, edge vectors when computed)."""
    n = len(xs)
    ok = True

    def bad(msg: str) -> None:
        nonlocal ok
        ok = False
        out.append(ValidationIssue("INPUT_PART", msg, "part.vertices"))

    if n < 3:
        bad(f"the part needs at least 3 vertices, got {n}")
        return False, None
    if math.hypot(xs[0], zs[0]) > tol.origin_tol:
        bad(f"v1 must be the pivot P at (0, 0), got ({xs[0]:g}, {zs[0]:g})")
    if abs(zs[1]) > tol.origin_tol or xs[1] <= 0:
        bad(f"v2 must be (x2 > 0, 0) so that e1 lies on the table, got ({xs[1]:g}, {zs[1]:g})")
    ex, ez = _edges(xs, zs)
    ln = list(map(math.hypot, ex, ez))
    ln_min = min(ln)
    if ln_min <= tol.min_segment_length:
        j = ln.index(ln_min)
        bad(f"repeated vertex: v{j + 1} and v{(j + 1) % n + 1} coincide")
        return False, None
    ex1, ez1 = ex[1:] + ex[:1], ez[1:] + ez[:1]
    turn = [a * d - b * c for a, b, c, d in zip(ex, ez, ex1, ez1, strict=True)]
    t_min = min(turn)
    if t_min <= tol.convex_tol:
        j = turn.index(t_min)
        kind = "collinear" if abs(turn[j]) <= tol.convex_tol else "a reflex (clockwise) turn"
        bad(f"the part must be strictly convex and counter-clockwise: {kind} at v{(j + 1) % n + 1}")
    else:
        # all left turns: CCW and convex iff the edge directions wind once
        dots = [a * c + b * d for a, b, c, d in zip(ex, ez, ex1, ez1, strict=True)]
        if abs(sum(map(math.atan2, turn, dots)) - 2 * math.pi) > 1e-6:
            bad("the part polygon is self-intersecting (its edges wind more than once)")
    z_rest = zs[2:]
    if min(z_rest) <= 0:
        j = z_rest.index(min(z_rest)) + 3
        bad(f"v{j} must lie above the table (z > 0), got z = {zs[j - 1]:g}")
    return ok, (ex, ez)


def _check_com(
    xs: list[float],
    zs: list[float],
    c: tuple[float, float],
    edges: tuple[list[float], list[float]] | None,
    out: list[ValidationIssue],
) -> bool:
    """§1.2; ``edges`` (from a part that passed §1.1) selects the half-plane test."""
    if len(xs) < 3:
        return True  # undefined: skipped
    ok = True
    cx, cz = c
    if edges is not None:
        ex, ez = edges
        strictly = all(
            a * (cz - z) - b * (cx - x) > 0 for a, b, x, z in zip(ex, ez, xs, zs, strict=True)
        )
    else:
        strictly = _point_in_polygon(cx, cz, xs, zs)
    if not strictly:
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_COM",
                f"the COM ({cx:g}, {cz:g}) must lie strictly inside the part",
                "part.com",
            )
        )
    if not (0 < cx < xs[1]):
        ok = False
        out.append(
            ValidationIssue(
                "INPUT_COM",
                f"the initial pose is not stable on e1: need 0 < x_c < x2 = {xs[1]:g}, got x_c = {cx:g}",
                "part.com",
            )
        )
    return ok


def _check_theta(
    design: Design, xs: list[float], zs: list[float], out: list[ValidationIssue]
) -> bool:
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
    # math.atan2 and numpy's vectorised arctan2 may differ in the last bit: decide with the
    # former unless theta_f is within 1e-9 deg of it, then (and for the message) use the latter
    land = 180.0 - math.degrees(max(map(math.atan2, zs[1:], xs[1:])))
    if abs(th - land) <= 1e-9 or th >= land:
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


def _unassigned(
    geom: PartGeometry, side: Side, idx: int, ends: Array, tol: Tolerances
) -> tuple[SegmentInfo, ValidationIssue]:
    """INPUT_SEGMENT for a segment on no edge: name the nearest edge by distance to the edge
    segment (not the line). ends : (2, 2) the given p, q (mm, W). Rare path, vectorised."""
    label = segment_label(side, idx)
    vf = geom.final_vertices()
    phi = geom.psi + geom.theta_f
    u = np.column_stack([np.cos(phi), np.sin(phi)])
    rel = ends[None, :, :] - vf[:, None, :]  # (n, 2, 2)
    along = u[:, None, 0] * rel[..., 0] + u[:, None, 1] * rel[..., 1]
    s = np.clip(along, 0, geom.length[:, None])
    foot = vf[:, None, :] + s[..., None] * u[:, None, :]
    dseg = np.hypot(*(ends[None] - foot).transpose(2, 0, 1)).max(axis=1)
    j = int(np.argmin(dseg))
    issue = ValidationIssue(
        "INPUT_SEGMENT",
        f"segment {label} does not lie on a part edge at theta_f: nearest is e{j + 1}, "
        f"max endpoint distance {dseg[j]:.4f} mm > tol_on_edge {tol.tol_on_edge:g} mm",
        label,
    )
    info = SegmentInfo(
        label, side, idx, -1, ends[0].copy(), ends[1].copy(), (math.nan, math.nan), float(dseg[j])
    )
    return info, issue


#: per segment: (edge, max endpoint distance, snap of p, snap of q), or None (on no edge)
_Fit = tuple[int, float, float, float] | None


def _fit(
    raw: list[list[list[float]]],
    frame: list[tuple[float, float, float, float, float]],
    tol: Tolerances,
    xz: list[tuple[float, float]],
) -> list[_Fit]:
    """§1 step 4 for one jaw: assign every segment to the closest edge line at theta_f, snap it.

    raw : the jaw's segments as given, m x [p, q] (mm, W). frame : per edge i, (x, z) of
    R(theta_f) v_i, u_i(theta_f) = (cos, sin) phi_i(theta_f) and the edge length (mm), as Python
    floats, shared by both jaws. Per segment and edge the distance of p from the edge line is
    tested first: an edge where it exceeds tol_on_edge cannot be the assigned one (its max
    endpoint distance does too), so only near edges are evaluated in full. The first edge of
    minimal max endpoint distance among those with both endpoints within the edge +- tol_on_edge
    wins (as ``argmin``); snapping clamps the projection to the edge. xz : receives the snapped
    (x, z) of p and q of every assigned segment, in order (floats).
    """
    tol_e = tol.tol_on_edge
    lo_e = -tol_e
    fits: list[_Fit] = []
    for (px, pz), (qx, qz) in raw:
        best, best_d, ap, aq = -1, math.inf, 0.0, 0.0
        for i, (ax, az, ux, uz, ln) in enumerate(frame):
            rpx, rpz = px - ax, pz - az
            dp = abs(ux * rpz - uz * rpx)
            if dp > tol_e:
                continue
            rqx, rqz = qx - ax, qz - az
            worst = max(dp, abs(ux * rqz - uz * rqx))
            if worst >= best_d:
                continue
            alp, alq = ux * rpx + uz * rpz, ux * rqx + uz * rqz
            hi_e = ln + tol_e
            if lo_e <= alp <= hi_e and lo_e <= alq <= hi_e:
                best, best_d, ap, aq = i, worst, alp, alq
        if best < 0 or best_d > tol_e:
            fits.append(None)
            continue
        ax, az, ux, uz, ln = frame[best]
        sp, sq = min(max(ap, 0.0), ln), min(max(aq, 0.0), ln)  # np.clip
        spx, spz, sqx, sqz = ax + sp * ux, az + sp * uz, ax + sq * ux, az + sq * uz
        xz.append((spx, spz))
        xz.append((sqx, sqz))
        fits.append((best, best_d, math.hypot(spx - px, spz - pz), math.hypot(sqx - qx, sqz - qz)))
    return fits


def _assign(
    geom: PartGeometry,
    side: Side,
    tol: Tolerances,
    out: list[ValidationIssue],
    segs: Array,
    fits: list[_Fit],
    xz: list[tuple[float, float]],
    views: tuple[Vec2, ...],
) -> tuple[SegmentInfo, ...]:
    """The SegmentInfo of one jaw from its ``_fit`` and the codes of §1 step 4 (no segments,
    on no edge, degenerate, horizontal), in segment order.

    segs : the jaw's (m, 2, 2) segments as given (mm, W). xz, views : the snapped endpoints of
    the assigned segments as floats and as read-only (2,) views of one array (SegmentInfo p, q).
    """
    if len(fits) == 0:
        out.append(ValidationIssue("INPUT_SEGMENT", f"jaw {side} has no segments", side))
        return ()
    res: list[SegmentInfo] = []
    k = 0
    min_len = tol.min_segment_length
    for idx, fit in enumerate(fits):
        if fit is None:
            info, issue = _unassigned(geom, side, idx, segs[idx], tol)
            res.append(info)
            out.append(issue)
            continue
        label = _names(side, idx)[0]
        edge, worst, snap_p, snap_q = fit
        (spx, spz), (sqx, sqz) = xz[k], xz[k + 1]
        info = SegmentInfo(label, side, idx, edge, views[k], views[k + 1], (snap_p, snap_q), worst)
        res.append(info)
        k += 2
        if math.hypot(sqx - spx, sqz - spz) <= min_len:
            out.append(
                ValidationIssue(
                    "INPUT_SEGMENT",
                    f"segment {label} is degenerate (length {info.length:.3g} mm)",
                    label,
                )
            )
        elif abs(sqz - spz) <= min_len:
            out.append(
                ValidationIssue(
                    "INPUT_SEGMENT",
                    f"segment {label} is horizontal (a module needs a slanted face)",
                    label,
                )
            )
    return tuple(res)


def _check_sides(
    segs: tuple[SegmentInfo, ...],
    frame: list[tuple[float, float, float, float, float]],
    out: list[ValidationIssue],
) -> None:
    """§1.5: sin phi_i(theta_f) (``frame``, see ``_assign``) > 0 for jaw R, < 0 for jaw L."""
    for s in segs:
        if s.edge < 0:
            continue
        sphi = frame[s.edge][3]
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
    side: Side,
    plate: Plate,
    segs: tuple[SegmentInfo, ...],
    xz: list[tuple[float, float]],
    out: list[ValidationIssue],
) -> None:
    """INPUT_PLATE (§1.6) on the snapped endpoints ``xz`` ((x, z) of p, q per segment, floats)."""
    where = f"jaws.{side}.plate"
    x_f = plate.x_front
    right = side == "right"
    for k, (x, _) in enumerate(xz):
        if (x > x_f) if right else (x < x_f):
            s = segs[k // 2]
            name = "q" if k % 2 else "p"
            out.append(
                ValidationIssue(
                    "INPUT_PLATE",
                    f"endpoint {s.label}.{name} x = {x:.3f} lies behind the plate front "
                    f"x_front = {x_f:.3f}",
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
    # steps 1-3 on Python floats (n ~ 10: per-vertex scalar work is cheaper than numpy calls)
    v = design.part.vertices
    xs, zs = v[:, 0].tolist(), v[:, 1].tolist()
    tol = tol.for_vertices(zip(xs, zs, strict=True))  # lengths relative to the part (issue 10)
    cx, cz = design.part.com.tolist()
    part_ok, edges = _check_part(xs, zs, tol, issues)
    _check_com(xs, zs, (cx, cz), edges if part_ok else None, issues)
    _check_theta(design, xs, zs, issues)
    _check_friction(design, issues)
    if issues:
        return ValidatedDesign(design, tuple(issues), True, None)
    geom = part_geometry(v, design.part.com, math.radians(design.part.theta_f_deg))
    vf = geom.final_vertices().T.tolist()
    phi = geom.psi + geom.theta_f
    frame = list(
        zip(*vf, np.cos(phi).tolist(), np.sin(phi).tolist(), geom.length.tolist(), strict=True)
    )
    jaws = {"right": design.right, "left": design.left}
    raw = {side: jaws[side].segments.tolist() for side in SIDES}
    xz: dict[Side, list[tuple[float, float]]] = {"right": [], "left": []}
    fits = {side: _fit(raw[side], frame, tol, xz[side]) for side in SIDES}
    # the snapped endpoints p, q of both jaws are read-only views of one array
    n_r = len(xz["right"])
    views: tuple[Vec2, ...] = ()
    if n_r or xz["left"]:
        pts = np.array(xz["right"] + xz["left"], dtype=np.float64)
        pts.setflags(write=False)
        views = tuple(pts)
    segs = {
        side: _assign(
            geom,
            side,
            tol,
            issues,
            jaws[side].segments,
            fits[side],
            xz[side],
            views[:n_r] if side == "right" else views[n_r:],
        )
        for side in SIDES
    }
    for side in SIDES:
        _check_sides(segs[side], frame, issues)
    if issues:
        return ValidatedDesign(design, tuple(issues), True, geom, segs, {})
    plates: dict[Side, Plate | None] = {}
    for side in SIDES:
        plate = _plate(jaws[side], raw[side], vf[0])
        plates[side] = plate
        _check_plate(side, plate, segs[side], xz[side], issues)
    return ValidatedDesign(design, tuple(issues), False, geom, segs, plates, xz)
