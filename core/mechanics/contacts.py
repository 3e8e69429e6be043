"""Contact identification (MECHANICS.md §2.5) and the contact rules of §1 step 7.

At theta = 0 the part in its initial pose approaches each jaw horizontally (jaw R is met moving
+x, jaw L moving -x). The approach gap of an endpoint w is g_w = X(z_w) - x_w with X the right-
(R) or leftmost (L) part abscissa at height z_w in [0, z_top]; A = argmax over jaw R's endpoints,
A' = argmin over jaw L's. Uniqueness (tau_id) is checked on f(z) = X(z) - x_J(z) at every vertex
height of J_X and of the part: every near-extreme height must touch at one endpoint.

Implementation: n, m ~ 10, so the identification runs on Python floats (numpy calls cost more
than the arithmetic) with exactly the operations of ``core.mechanics.geometry.extreme_abscissa`` /
``jaw_extreme_abscissa`` and ``core.mechanics.design.module_polygons`` (same values, same decisions).
The jaw pieces J_X are built once per ``resolve_contacts`` call and returned in
``ContactResult.jaw_pieces`` for the trajectory clearance (§8) of the same check (built in
``core.mechanics.contacts``); nothing is memoised across calls. The part's abscissae are evaluated once
at the candidate heights of both jaws; the touched endpoint is searched only at the heights
that need it (near f* and the runner-up search in order of decreasing f).
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import chain
from typing import Any

import numpy as np

from core.mechanics.design import Plate
from core.mechanics.validation import SIDES, ValidatedDesign, ValidationIssue
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side, Vec2

__all__ = [
    "ContactResult",
    "Identification",
    "build_jaw_pieces",
    "identify_contact",
    "resolve_contacts",
]


_chain = chain.from_iterable


def _is_cw(poly: list[list[float]], bound: float) -> bool:
    """Whether ``core.mechanics.design._ccw`` reverses this 4-gon (its shoelace area2 < 0).

    The sum is taken on floats. bound (mm^2) >= 1e-13 max|x| max|z| over the vertices exceeds
    the rounding error of any summation order of the 8 products; within it (a degenerate piece,
    e.g. a zero-thickness plate) the sign depends on that order, so the decision is then taken
    with ``_ccw``'s own numpy expression.
    """
    (x0, z0), (x1, z1), (x2, z2), (x3, z3) = poly
    area2 = (x0 * z1 + x1 * z2 + x2 * z3 + x3 * z0) - (z0 * x1 + z1 * x2 + z2 * x3 + z3 * x0)
    if area2 > bound or area2 < -bound:
        return area2 < 0
    a = np.array(poly, dtype=np.float64)
    x, z = a[:, 0], a[:, 1]
    nz, nx = np.concatenate((z[1:], z[:1])), np.concatenate((x[1:], x[:1]))
    return float(np.dot(x, nz) - np.dot(z, nx)) < 0


def _pieces_xz(
    segments: Sequence[Sequence[Sequence[float]]],
    plate: Plate,
    side: Side,
    reversed_out: list[bool] | None = None,
) -> list[list[list[float]]]:
    """``core.mechanics.design.module_polygons`` on Python floats (the same vertices in the same order).

    segments : m x [p, q] (mm, W at the final grasp). Returns m + 1 polygons of 4 [x, z] vertices,
    CCW: the right trapezoid (p, q, (x_f, z_q), (x_f, z_p)) per segment, then the plate rectangle
    (MECHANICS §1.6); a polygon with negative shoelace area is reversed (as ``_ccw``).
    reversed_out : if given, receives per module whether its trapezoid was reversed.
    """
    x_f = plate.x_front
    x0, x1 = (x_f, x_f + plate.thickness) if side == "right" else (x_f - plate.thickness, x_f)
    big_x, big_z = abs(x0) + abs(x1), abs(plate.z_lo) + abs(plate.z_hi)
    for (px, pz), (qx, qz) in segments:
        big_x += abs(px) + abs(qx)
        big_z += abs(pz) + abs(qz)
    bound = 1e-13 * big_x * big_z  # sums >= maxima: one bound for every piece of this jaw
    out: list[list[list[float]]] = []
    for (px, pz), (qx, qz) in segments:
        poly = [[px, pz], [qx, qz], [x_f, qz], [x_f, pz]]
        # _is_cw(poly, bound), its float sum written out for this vertex order
        area2 = (px * qz + qx * qz + x_f * pz + x_f * pz) - (
            pz * qx + qz * x_f + qz * x_f + pz * px
        )
        rev = area2 < 0 if (area2 > bound or area2 < -bound) else _is_cw(poly, bound)
        if rev:
            poly.reverse()
        out.append(poly)
        if reversed_out is not None:
            reversed_out.append(rev)
    rect = [[x0, plate.z_lo], [x1, plate.z_lo], [x1, plate.z_hi], [x0, plate.z_hi]]
    if _is_cw(rect, bound):
        rect.reverse()
    out.append(rect)
    return out


def _pieces_arrays(*jaws: list[list[list[float]]]) -> list[tuple[Array, ...]]:
    """Per jaw, (4, 2) float64 read-only arrays of its ``_pieces_xz`` polygons: views of one
    (total, 4, 2) array built with a single ``np.array`` call from the flat coordinates."""
    flat = list(_chain(_chain(_chain(jaws))))
    arr = np.array(flat, dtype=np.float64).reshape(-1, 4, 2)
    arr.setflags(write=False)
    views = tuple(arr)
    out: list[tuple[Array, ...]] = []
    k = 0
    for pieces in jaws:
        out.append(views[k : k + len(pieces)])
        k += len(pieces)
    return out


def build_jaw_pieces(segments: Array, plate: Plate, side: Side) -> tuple[Array, ...]:
    """Convex pieces of J_X (MECHANICS §1.6): the values of ``core.mechanics.design.module_polygons``.

    segments : (m, 2, 2) mm, ``[p, q]`` per module (W, final grasp). Returns m + 1 read-only
    (4, 2) arrays, CCW. Not memoised: ``resolve_contacts`` builds them once per check and exposes
    them as ``ContactResult.jaw_pieces``.
    """
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2).tolist()
    return _pieces_arrays(_pieces_xz(segs, plate, side))[0]


#: (x_a, z_a, x_b, z_b) of one polygon edge a -> b, mm.
_Edge = tuple[float, float, float, float]


def _signed_min(edges: list[_Edge], z: float) -> float:
    """min x over the edges spanning height z (NaN if none), a flat edge at z giving its smaller
    end: ``core.mechanics.geometry._extreme_edges`` (side "left") on Python floats, same arithmetic."""
    best = math.nan
    for xa, za, xb, zb in edges:
        if za <= zb:
            if not za <= z <= zb:
                continue
        elif not zb <= z <= za:
            continue
        dz = zb - za
        x = (xa if xa <= xb else xb) if dz == 0.0 else xa + (z - za) / dz * (xb - xa)
        if best != best or x < best:
            best = x
    return best


class _Body:
    """X_R(z), X_L(z) (right-/leftmost abscissa of the part in its initial pose, P at the
    origin, §2.5) with the arithmetic of ``core.mechanics.geometry.extreme_abscissa``.

    ``fill`` evaluates a sorted list of heights in one sweep (each edge updates the heights it
    spans, found by bisection); ``table`` maps height -> (X_R, X_L) for one
    ``resolve_contacts`` call (both jaws share the part's vertex heights).
    """

    __slots__ = ("flat", "slanted", "table", "z_top", "zs")

    def __init__(self, body: list[list[float]]) -> None:
        self.slanted: list[tuple[float, float, float, float, float, float]] = []
        self.flat: list[tuple[float, float, float]] = []  # (z, larger x, smaller x)
        for (xa, za), (xb, zb) in zip(body, body[1:] + body[:1], strict=True):
            if za == zb:
                self.flat.append((za, xa, xb) if xa >= xb else (za, xb, xa))
            else:
                lo, hi = (za, zb) if za <= zb else (zb, za)
                self.slanted.append((lo, hi, xa, za, zb - za, xb - xa))
        self.zs = [v[1] for v in body]
        self.z_top = max(self.zs)
        self.table: dict[float, tuple[float, float]] = {}

    def fill(self, heights: list[float]) -> None:
        """Add (X_R(z), X_L(z)) (mm, NaN where the line misses the part) for sorted distinct z."""
        hs = [z for z in heights if z not in self.table]
        n = len(hs)
        xr = [math.nan] * n
        xl = [math.nan] * n
        for lo, hi, xa, za, dz, dx in self.slanted:
            for i in range(bisect_left(hs, lo), bisect_right(hs, hi)):
                x = xa + (hs[i] - za) / dz * dx
                r, left = xr[i], xl[i]
                if r != r or x > r:
                    xr[i] = x
                if left != left or x < left:
                    xl[i] = x
        for z, big, small in self.flat:
            i = bisect_left(hs, z)
            if i < n and hs[i] == z:
                r, left = xr[i], xl[i]
                if r != r or big > r:
                    xr[i] = big
                if left != left or small < left:
                    xl[i] = small
        self.table.update(zip(hs, zip(xr, xl, strict=True), strict=True))


class _Jaw:
    """J_X of one jaw for the §2.5 queries: pieces (``_pieces_xz``) and x_J(z) = min x (R) /
    max x (L) over the pieces, with the values of ``core.mechanics.geometry.jaw_extreme_abscissa``.

    Work is done in signed abscissae k x (k = +1 for R, -1 for L) so both jaws take a minimum
    (negation is exact). A module trapezoid spanning z contributes its segment edge at z and its
    face x_f, and at z = z_p or z_q its flat edge's ends; the plate contributes its nearer face.
    """

    __slots__ = ("flat", "generic", "k", "pieces", "plate", "traps", "xf", "zs")

    def __init__(
        self, segments: Sequence[Sequence[Sequence[float]]], plate: Plate, side: Side
    ) -> None:
        rev: list[bool] = []
        self.pieces = _pieces_xz(segments, plate, side, rev)
        k = 1.0 if side == "right" else -1.0
        self.k = k
        self.xf = k * plate.x_front
        self.traps: list[tuple[float, float, float, float, float, float]] = []
        self.flat: dict[float, float] = {}  # z -> min k x over the flat-edge ends at height z
        self.generic: list[tuple[float, float, list[_Edge]]] = []
        self.zs: list[float] = []
        for ((px, pz), (qx, qz)), poly, reverse in zip(segments, self.pieces, rev, strict=False):
            self.zs += (pz, qz)
            lo, hi = (pz, qz) if pz <= qz else (qz, pz)
            if pz == qz:  # horizontal (rejected by validation): evaluate the edges as they are
                edges = [
                    (k * a[0], a[1], k * b[0], b[1])
                    for a, b in zip(poly, poly[1:] + poly[:1], strict=True)
                ]
                self.generic.append((lo, hi, edges))
                continue
            # the segment edge runs p -> q, or q -> p in a reversed trapezoid (Fp, Fq, q, p)
            (ax, az), (bx, bz) = ((qx, qz), (px, pz)) if reverse else ((px, pz), (qx, qz))
            self.traps.append((lo, hi, k * ax, az, bz - az, k * (bx - ax)))
            for z, x in ((pz, k * px), (qz, k * qx)):
                cur = self.flat.get(z)
                if cur is None or x < cur:
                    self.flat[z] = x
        (x0, z0), _, (x1, z1), _ = self.pieces[-1]
        self.plate = (min(z0, z1), max(z0, z1), min(k * x0, k * x1))
        self.zs += (plate.z_lo, plate.z_hi)

    def signed_min(self, heights: list[float]) -> list[float]:
        """k x_J(z) (mm) at sorted heights; NaN where no piece exists."""
        out = [math.nan] * len(heights)
        for lo, hi, ax, az, dz, dx in self.traps:  # segment edges
            for i in range(bisect_left(heights, lo), bisect_right(heights, hi)):
                v = ax + (heights[i] - az) / dz * dx
                cur = out[i]
                if cur != cur or v < cur:
                    out[i] = v
        xf, flat = self.xf, self.flat
        lo, hi, v = self.plate
        for i, cur in enumerate(out):
            z = heights[i]
            if cur == cur:  # spanned by a module: its face at x_f and flat edges at this height
                if xf < cur:
                    cur = xf
                fz = flat.get(z)
                if fz is not None and fz < cur:
                    cur = fz
            if lo <= z <= hi and (cur != cur or v < cur):  # the plate's nearer face
                cur = v
            out[i] = cur
        for lo, hi, edges in self.generic:
            for i in range(bisect_left(heights, lo), bisect_right(heights, hi)):
                v = _signed_min(edges, heights[i])
                cur = out[i]
                if cur != cur or v < cur:
                    out[i] = v
        return out


ROLE = {"right": "toppling", "left": "pushing"}


@dataclass(frozen=True, slots=True, eq=False)
class Identification:
    """Result of §2.5 for one jaw.

    point : identified contact (snapped endpoint, W) or None with ``reason``.
    name : endpoint name ("R2.q"), gaps : [(name, point, gap or None)] for every endpoint.
    f_star : extreme of f; runner_up : (f, z, touch description) of the best other touch, or None.
    """

    side: Side
    point: Vec2 | None
    name: str | None
    reason: str | None
    gaps: tuple[tuple[str, Vec2, float | None], ...]
    f_star: float | None
    runner_up: tuple[float, float, str] | None

    @property
    def lead(self) -> float | None:
        """First-touch lead over the runner-up, mm (the §11 acceptance scale for §2.5)."""
        if self.f_star is None or self.runner_up is None:
            return None
        return abs(self.f_star - self.runner_up[0])

    def to_dict(self) -> dict[str, Any]:
        """``{"point", "endpoint"}`` or ``{"reason"}``, with the runner-up and lead."""
        if self.point is None:
            return {"reason": self.reason}
        out: dict[str, Any] = {"point": self.point.tolist(), "endpoint": self.name}
        if self.runner_up is not None:
            out["runner_up"] = {
                "f_mm": self.runner_up[0],
                "z_mm": self.runner_up[1],
                "touch": self.runner_up[2],
            }
            out["lead_mm"] = self.lead
        return out


def _groups(pts: list[tuple[float, float]], tol: float) -> tuple[list[list[int]], list[int]]:
    """Endpoints within ``tol`` of a group's first member are one vertex (e.g. a2 = a3).

    Returns the groups (endpoint indices, first member first) and the group id per endpoint.
    """
    groups: list[list[int]] = []
    gid: list[int] = []
    for a, (x, z) in enumerate(pts):
        for g_i, g in enumerate(groups):
            x0, z0 = pts[g[0]]
            dx, dz = x0 - x, z0 - z
            if -tol <= dx <= tol and -tol <= dz <= tol and math.hypot(dx, dz) <= tol:
                g.append(a)
                gid.append(g_i)
                break
        else:
            gid.append(len(groups))
            groups.append([a])
    return groups, gid


def identify_contact(
    vd: ValidatedDesign, side: Side, tol: Tolerances = DEFAULT_TOL
) -> Identification:
    """Identify A (side "right") or A' ("left") as MECHANICS.md §2.5 says.

    O(m) gaps per jaw plus the uniqueness check at O(n + m) candidate heights.
    """
    tol = tol.for_vertices(vd.design.part.vertices)  # lengths relative to the part (issue 10)
    geom = vd.geometry
    plate = vd.plates.get(side)
    assert geom is not None and plate is not None
    ends = vd.endpoints(side)
    pts = _xz(vd, side, ends)
    jaw = _Jaw([pts[k : k + 2] for k in range(0, len(pts), 2)], plate, side)
    body = _Body(geom.vertices.tolist())
    heights = _jaw_heights(body, jaw)
    body.fill(heights)
    return _identify(side, body, ends, pts, jaw, heights, tol)


def _xz(vd: ValidatedDesign, side: Side, ends: list[tuple[str, Vec2]]) -> list[tuple[float, float]]:
    """The snapped endpoints of jaw ``side`` as (x, z) floats (``vd.endpoint_xz`` when set)."""
    xz = vd.endpoint_xz.get(side)
    if xz is not None and len(xz) == len(ends):
        return xz
    return [(float(p[0]), float(p[1])) for _, p in ends]


def _jaw_heights(body: _Body, jaw: _Jaw) -> list[float]:
    """Sorted distinct candidate heights of §2.5 for one jaw: the vertex heights of J_X and of
    the part within [max(0, min z(J_X)), min(z_top, max z(J_X))]. They include every endpoint
    height within [0, z_top], so they are all the heights ``_identify`` looks up."""
    jzs = jaw.zs
    lo, hi = max(0.0, min(jzs)), min(body.z_top, max(jzs))
    return sorted({z for z in jzs + body.zs if lo <= z <= hi})


def _identify(
    side: Side,
    body: _Body,
    ends: list[tuple[str, Vec2]],
    pts: list[tuple[float, float]],
    jaw: _Jaw,
    heights: list[float],
    tol: Tolerances,
) -> Identification:
    """§2.5 for one jaw on Python floats (n, m ~ 10: cheaper than numpy calls).

    body : the part in its initial pose. ends, pts : the jaw's snapped endpoints (name, point)
    and the same as (x, z). heights : ``_jaw_heights(body, jaw)``. The approach gaps g_w = X(z_w) - x_w and f(z) = X(z) - x_J(z) at the
    candidate heights have the values of ``core.mechanics.geometry.extreme_abscissa`` /
    ``jaw_extreme_abscissa``.
    """
    z_top = body.z_top
    table = body.table  # filled by the caller at every vertex height of the part and of J_X
    col = 0 if side == "right" else 1  # X_R or X_L
    gaps_l: list[tuple[str, Vec2, float | None]] = []
    found = False
    for (name, p), (x, z) in zip(ends, pts, strict=True):
        if 0.0 <= z <= z_top:
            found = True
            gaps_l.append((name, p, table[z][col] - x))
        else:
            gaps_l.append((name, p, None))
    gaps = tuple(gaps_l)
    if not found:
        return Identification(
            side,
            None,
            None,
            f"no endpoint of jaw {side} lies within the part's height range [0, {z_top:g}] mm",
            gaps,
            None,
            None,
        )
    k = jaw.k
    sgn = k
    groups, gid = _groups(pts, tol.tol_on_edge)
    # touch at (x_J(z), z): the nearest endpoint (first of minimal distance) if within tau_id.
    # hypot >= |dz|, so only endpoints with z within a 2 tau_id window (found by bisection on
    # the sorted endpoint heights; the window is a superset) can touch
    tau = tol.tau_id
    tau2 = 2 * tau
    by_z = sorted(range(len(pts)), key=[z for _, z in pts].__getitem__)
    zs_sorted = [pts[a][1] for a in by_z]
    m = len(zs_sorted)

    def touch(a: int) -> int:
        """Group id of the endpoint touched at candidate a, -1 if none (computed on demand:
        only the near-extreme candidates and the runner-up search need it)."""
        z, x = cand[a], xj[a]
        t = -1
        i0 = bisect_left(zs_sorted, z - tau2)
        if i0 < m and zs_sorted[i0] <= z + tau2:
            i1 = bisect_right(zs_sorted, z + tau2)
            t_d = math.inf
            for e in by_z[i0:i1] if i1 - i0 == 1 else sorted(by_z[i0:i1]):
                px, pz = pts[e]
                dx, dz = px - x, pz - z
                if -tau <= dx <= tau and -tau <= dz <= tau:
                    dist = math.hypot(dx, dz)
                    if dist <= tau and dist < t_d:
                        t, t_d = gid[e], dist
        return t

    cand: list[float] = []  # heights where both X and x_J exist
    xj: list[float] = []
    f: list[float] = []  # sgn (X - x_J): maximised for both jaws
    for z, x_jaw in zip(heights, jaw.signed_min(heights), strict=True):
        x_part = table[z][col]
        if x_jaw != x_jaw or x_part != x_part:  # either undefined
            continue
        x = k * x_jaw
        cand.append(z)
        xj.append(x)
        f.append(sgn * (x_part - x))
    f_star_s = max(f)
    f_star = sgn * f_star_s
    touches: dict[int, int] = {}
    near = [a for a, fa in enumerate(f) if abs(fa - f_star_s) <= tau]
    for a in near:
        touches[a] = touch(a)
    winners = set(touches.values())
    # runner-up: the first best f among the other heights (not near f*, not touching a winner):
    # the candidates in order of decreasing f (equal f: first first), the first that qualifies
    b = -1
    for a in sorted(range(len(f)), key=f.__getitem__, reverse=True):
        if a in touches:
            continue
        t = touches[a] = touch(a)
        if t >= 0 and t in winners:
            continue
        b = a
        break
    ru = None
    if b >= 0:
        t = touches[b]
        desc = (
            f"endpoint {ends[groups[t][0]][0]}"
            if t >= 0
            else f"jaw face at ({xj[b]:.3f}, {cand[b]:.3f})"
        )
        ru = (sgn * f[b], cand[b], desc)
    if -1 in winners:
        a = next(a for a in near if touches[a] < 0)
        reason = (
            f"jaw {side} is first touched at ({xj[a]:.3f}, {cand[a]:.3f}), not at a segment endpoint "
            "(a part vertex meets a slanted face, a horizontal/vertical face or the plate)"
        )
        return Identification(side, None, None, reason, gaps, f_star, ru)
    if len(winners) > 1:
        names = sorted(ends[groups[g][0]][0] for g in winners)
        reason = f"endpoints {', '.join(names)} of jaw {side} touch first within tau_id = {tol.tau_id:g} mm"
        return Identification(side, None, None, reason, gaps, f_star, ru)
    name, point = ends[_group_winner(groups[winners.pop()], gaps, k)]
    return Identification(side, point, name, None, gaps, f_star, ru)


def _group_winner(
    group: list[int], gaps: tuple[tuple[str, Vec2, float | None], ...], k: float
) -> int:
    """The endpoint of a touched group that is met first: the largest approach gap k g_w
    (issue 10 item 1; k = +1 on jaw R, -1 on jaw L), the first member on an exact tie.

    A group merges endpoints within tol_on_edge (§2.5, e.g. a2 = a3), so a tip moving toward A
    along A's segment joins A's group once it is within tol_on_edge of it. The group's first
    member was returned before, i.e. the moving tip when it precedes A: the tip then displaced A,
    A was not excluded from the trajectory test against its own contact edge, and J(lambda)
    collided 0.05 mm before lambda_max. A keeps the largest gap on its own segment: the part's
    X_R (X_L) is concave (convex) in z and x is affine along the segment, so k g is concave
    along it and, the first touch of J_max being at A (not on the segment's interior), it is
    largest at A; the tip lies strictly inside, k g_tip < k g_A (docs/errata.md, issue 10).
    """
    best, best_g = group[0], -math.inf
    for e in group:
        g = gaps[e][2]
        if g is not None and k * g > best_g:
            best, best_g = e, k * g
    return best


@dataclass(frozen=True, slots=True, eq=False)
class ContactResult:
    """§1 step 7: identified, declared and used contacts, roles, codes.

    jaw_pieces : per side with a resolved plate, the convex pieces of J_X built once for the
    identification (``build_jaw_pieces(segments, plate, side)``: m + 1 read-only (4, 2) arrays, mm,
    W at the final grasp, CCW; the m module trapezoids, then the plate), for reuse by the
    trajectory clearance (§8) of the same check.
    """

    identified: dict[Side, Identification]
    declared: dict[Side, Vec2 | None]
    declared_match: dict[Side, str | None]
    used: dict[Side, Vec2 | None]
    issues: tuple[ValidationIssue, ...]
    stopped: bool
    roles: dict[str, str]
    jaw_pieces: dict[Side, tuple[Array, ...]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The §11 ``contacts`` node (issue 3 keys)."""

        def pt(p: Vec2 | None) -> list[float] | None:
            return None if p is None else [float(p[0]), float(p[1])]

        declared = None
        if any(v is not None for v in self.declared.values()):
            declared = {ROLE[s]: pt(self.declared[s]) for s in SIDES}
        source = {
            ROLE[s]: ("declared" if self.declared[s] is not None else "identified") for s in SIDES
        }
        return {
            "used": {ROLE[s]: pt(self.used[s]) for s in SIDES},
            "identified": {ROLE[s]: self.identified[s].to_dict() for s in SIDES},
            "declared": declared,
            "source": source,
            "gaps": {
                s: [
                    {"endpoint": n, "point": p.tolist(), "gap_mm": g}
                    for n, p, g in self.identified[s].gaps
                ]
                for s in SIDES
            },
            "roles": dict(self.roles),
        }


def resolve_contacts(vd: ValidatedDesign, tol: Tolerances = DEFAULT_TOL) -> ContactResult:
    """MECHANICS.md §1 step 7 on a design that passed steps 1-5.

    Declared A (A') must coincide (<= tol_on_edge) with an endpoint of a jaw-R (jaw-L) segment:
    WRONG_SIDE if it matches the other jaw, else INPUT_CONTACT; both stop. A failed identification
    is INPUT_CONTACT_AMBIGUOUS (stop unless that contact is declared). Identified != declared is
    CONTACT_MISMATCH (also alongside WRONG_SIDE / INPUT_CONTACT). Used = declared if given (the
    matched snapped endpoint), else identified.
    """
    d = vd.design
    geom = vd.geometry
    assert geom is not None
    tol = tol.for_vertices(d.part.vertices)  # lengths relative to the part (issue 10)
    body = _Body(geom.vertices.tolist())
    issues: list[ValidationIssue] = []
    stop = False
    ends: dict[Side, list[tuple[str, Vec2]]] = {}
    pts: dict[Side, list[tuple[float, float]]] = {}
    ident: dict[Side, Identification] = {}
    jaws: dict[Side, _Jaw] = {}
    for side in SIDES:
        ends[side] = vd.endpoints(side)
        pts[side] = _xz(vd, side, ends[side])
        plate = vd.plates.get(side)
        assert plate is not None
        jaws[side] = _Jaw([pts[side][k : k + 2] for k in range(0, len(pts[side]), 2)], plate, side)
    # the part's abscissae at the candidate heights of both jaws, in one sweep
    heights = {side: _jaw_heights(body, jaws[side]) for side in SIDES}
    body.fill(sorted(set(heights["right"]).union(heights["left"])))
    for side in SIDES:
        ident[side] = _identify(side, body, ends[side], pts[side], jaws[side], heights[side], tol)
    pieces = dict(zip(SIDES, _pieces_arrays(*(jaws[s].pieces for s in SIDES)), strict=True))
    declared: dict[Side, Vec2 | None] = {"right": d.toppling_vertex, "left": d.pushing_vertex}
    match: dict[Side, str | None] = {"right": None, "left": None}
    used: dict[Side, Vec2 | None] = {}
    tol_e = tol.tol_on_edge
    for side in SIDES:
        other: Side = "left" if side == "right" else "right"
        key = "toppling_vertex" if side == "right" else "pushing_vertex"
        dec = declared[side]
        idf = ident[side]
        chosen: Vec2 | None = None
        if dec is not None:
            dx, dz = dec.tolist()
            own = [
                (n, p)
                for (n, p), (x, z) in zip(ends[side], pts[side], strict=True)
                if math.hypot(x - dx, z - dz) <= tol_e
            ]
            if own:
                match[side] = own[0][0]
                chosen = own[0][1]
            else:
                stop = True
                theirs = [
                    n
                    for (n, _), (x, z) in zip(ends[other], pts[other], strict=True)
                    if math.hypot(x - dx, z - dz) <= tol_e
                ]
                if theirs:
                    issues.append(
                        ValidationIssue(
                            "WRONG_SIDE",
                            f"declared {key} ({dec[0]:g}, {dec[1]:g}) is endpoint {theirs[0]} of jaw {other}, "
                            f"not of jaw {side}",
                            key,
                        )
                    )
                else:
                    issues.append(
                        ValidationIssue(
                            "INPUT_CONTACT",
                            f"declared {key} ({dec[0]:g}, {dec[1]:g}) is not an endpoint of a jaw-{side} "
                            f"segment (within {tol.tol_on_edge:g} mm)",
                            key,
                        )
                    )
        if idf.point is None:
            issues.append(ValidationIssue("INPUT_CONTACT_AMBIGUOUS", str(idf.reason), key))
            if dec is None:
                stop = True
        elif dec is not None and math.hypot(*(idf.point - dec).tolist()) > tol_e:
            issues.append(
                ValidationIssue(
                    "CONTACT_MISMATCH",
                    f"declared {key} ({dec[0]:g}, {dec[1]:g}) differs from the identified first-touch "
                    f"vertex {idf.name} ({idf.point[0]:.3f}, {idf.point[1]:.3f})",
                    key,
                )
            )
        used[side] = chosen if dec is not None else idf.point
    roles: dict[str, str] = {}
    for side in SIDES:
        u = used.get(side)
        ux, uz = (math.nan, math.nan) if u is None else u.tolist()
        for (n, _), (x, z) in zip(ends[side], pts[side], strict=True):
            fixed = u is not None and math.hypot(x - ux, z - uz) <= tol_e
            roles[n] = ROLE[side] if fixed else "tip"
    return ContactResult(ident, declared, match, used, tuple(issues), stop, roles, pieces)
