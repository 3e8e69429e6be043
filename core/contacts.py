"""Contact identification (MECHANICS.md §2.5) and the contact rules of §1 step 7.

At theta = 0 the part in its initial pose approaches each jaw horizontally (jaw R is met moving
+x, jaw L moving -x). The approach gap of an endpoint w is g_w = X(z_w) - x_w with X the right-
(R) or leftmost (L) part abscissa at height z_w in [0, z_top]; A = argmax over jaw R's endpoints,
A' = argmin over jaw L's. Uniqueness (tau_id) is checked on f(z) = X(z) - x_J(z) at every vertex
height of J_X and of the part: every near-extreme height must touch at one endpoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.design import Plate, module_polygons
from core.geometry import _sorted_unique, extreme_abscissa, jaw_extreme_abscissa
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side, Vec2
from core.validation import SIDES, ValidatedDesign, ValidationIssue

__all__ = ["ContactResult", "Identification", "identify_contact", "resolve_contacts"]

_PIECES_CACHE: dict[tuple[bytes, bytes, str], tuple[Array, ...]] = {}
_PIECES_CACHE_MAX = 16


def _jaw_pieces(segments: Array, plate: Plate, side: Side) -> tuple[Array, ...]:
    """``core.design.module_polygons`` memoised on the exact segment and plate bytes.

    Contact identification (§2.5) and the trajectory clearance (§8) of one check build the
    same pieces; the cached arrays are read-only (identical values to a fresh call).
    """
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    key = (
        segs.tobytes(),
        np.array([plate.x_front, plate.thickness, plate.z_lo, plate.z_hi]).tobytes(),
        side,
    )
    hit = _PIECES_CACHE.get(key)
    if hit is not None:
        return hit
    out = tuple(module_polygons(segs, plate, side))
    for a in out:
        a.setflags(write=False)
    if len(_PIECES_CACHE) >= _PIECES_CACHE_MAX:
        _PIECES_CACHE.clear()
    _PIECES_CACHE[key] = out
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


def _groups(names_pts: list[tuple[str, Vec2]], tol: float) -> list[list[int]]:
    groups: list[list[int]] = []
    for a, (_, p) in enumerate(names_pts):
        for g in groups:
            if np.hypot(*(names_pts[g[0]][1] - p)) <= tol:
                g.append(a)
                break
        else:
            groups.append([a])
    return groups


def identify_contact(
    vd: ValidatedDesign, side: Side, tol: Tolerances = DEFAULT_TOL
) -> Identification:
    """Identify A (side "right") or A' ("left") as MECHANICS.md §2.5 says.

    O(m) gaps per jaw plus the uniqueness check at O(n + m) candidate heights.
    """
    geom = vd.geometry
    plate = vd.plates.get(side)
    assert geom is not None and plate is not None
    body = geom.vertices
    z_top = float(body[:, 1].max())
    ends = vd.endpoints(side)
    pts = np.array([p for _, p in ends]).reshape(-1, 2)
    zs = pts[:, 1]
    in_range = (zs >= 0.0) & (zs <= z_top)
    if not in_range.any():
        none_gaps = tuple((name, p, None) for name, p in ends)
        return Identification(
            side,
            None,
            None,
            f"no endpoint of jaw {side} lies within the part's height range [0, {z_top:g}] mm",
            none_gaps,
            None,
            None,
        )
    segs = np.array([[s.p, s.q] for s in vd.segments[side]]).reshape(-1, 2, 2)
    pieces = _jaw_pieces(segs, plate, side)
    cand = np.concatenate([p[:, 1] for p in pieces] + [body[:, 1]])
    zlo = min(float(p[:, 1].min()) for p in pieces)
    zhi = max(float(p[:, 1].max()) for p in pieces)
    cand = _sorted_unique(cand[(cand >= max(0.0, zlo)) & (cand <= min(z_top, zhi))])
    # part abscissae at the endpoint heights and at the candidate heights in one call
    x_all = extreme_abscissa(body, np.concatenate([zs, cand]), side)
    xpart, xp = x_all[: len(zs)], x_all[len(zs) :]
    gap = np.where(in_range, xpart - pts[:, 0], np.nan)
    gaps = tuple(
        (name, p, None if not in_range[a] else float(gap[a])) for a, (name, p) in enumerate(ends)
    )

    def fail(
        reason: str, f_star: float | None = None, ru: tuple[float, float, str] | None = None
    ) -> Identification:
        return Identification(side, None, None, reason, gaps, f_star, ru)

    xj = jaw_extreme_abscissa(pieces, cand, side)
    ok = ~(np.isnan(xj) | np.isnan(xp))
    cand, xj, xp = cand[ok], xj[ok], xp[ok]
    sgn = 1.0 if side == "right" else -1.0
    f = sgn * (xp - xj)  # maximise in both cases
    groups = _groups(ends, tol.tol_on_edge)
    gid = np.empty(len(ends), dtype=np.intp)
    for g_i, g in enumerate(groups):
        gid[g] = g_i

    dist = np.hypot(pts[None, :, 0] - xj[:, None], pts[None, :, 1] - cand[:, None])  # (K, m)
    nearest = dist.argmin(axis=1)
    hit = dist[np.arange(len(cand)), nearest] <= tol.tau_id
    touches = np.where(hit, gid[nearest], -1).tolist()
    f_star_s = float(f.max())
    f_star = sgn * f_star_s
    near = np.nonzero(np.abs(f - f_star_s) <= tol.tau_id)[0]
    winners = {touches[a] for a in near}

    def describe(a: int) -> str:
        t = touches[a]
        if t >= 0:
            return f"endpoint {ends[groups[t][0]][0]}"
        return f"jaw face at ({xj[a]:.3f}, {cand[a]:.3f})"

    others = [a for a in range(len(cand)) if touches[a] not in winners or touches[a] < 0]
    others = [a for a in others if a not in set(near.tolist())]
    ru = None
    if others:
        b = max(others, key=lambda a: f[a])
        ru = (float(sgn * f[b]), float(cand[b]), describe(b))
    if -1 in winners:
        a = next(a for a in near if touches[a] < 0)
        return fail(
            f"jaw {side} is first touched at ({xj[a]:.3f}, {cand[a]:.3f}), not at a segment endpoint "
            "(a part vertex meets a slanted face, a horizontal/vertical face or the plate)",
            f_star,
            ru,
        )
    if len(winners) > 1:
        names = sorted(ends[groups[g][0]][0] for g in winners)
        return fail(
            f"endpoints {', '.join(names)} of jaw {side} touch first within tau_id = {tol.tau_id:g} mm",
            f_star,
            ru,
        )
    g0 = groups[winners.pop()]
    name, point = ends[g0[0]]
    return Identification(side, point, name, None, gaps, f_star, ru)


@dataclass(frozen=True, slots=True, eq=False)
class ContactResult:
    """§1 step 7: identified, declared and used contacts, roles, codes."""

    identified: dict[Side, Identification]
    declared: dict[Side, Vec2 | None]
    declared_match: dict[Side, str | None]
    used: dict[Side, Vec2 | None]
    issues: tuple[ValidationIssue, ...]
    stopped: bool
    roles: dict[str, str]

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
    issues: list[ValidationIssue] = []
    stop = False
    ident = {s: identify_contact(vd, s, tol) for s in SIDES}
    declared: dict[Side, Vec2 | None] = {"right": d.toppling_vertex, "left": d.pushing_vertex}
    match: dict[Side, str | None] = {"right": None, "left": None}
    used: dict[Side, Vec2 | None] = {}
    for side in SIDES:
        other: Side = "left" if side == "right" else "right"
        key = "toppling_vertex" if side == "right" else "pushing_vertex"
        dec = declared[side]
        idf = ident[side]
        chosen: Vec2 | None = None
        if dec is not None:
            own = [(n, p) for n, p in vd.endpoints(side) if np.hypot(*(p - dec)) <= tol.tol_on_edge]
            if own:
                match[side] = own[0][0]
                chosen = own[0][1]
            else:
                stop = True
                theirs = [
                    n for n, p in vd.endpoints(other) if np.hypot(*(p - dec)) <= tol.tol_on_edge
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
        elif dec is not None and np.hypot(*(idf.point - dec)) > tol.tol_on_edge:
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
        for n, p in vd.endpoints(side):
            fixed = u is not None and math.hypot(*(p - u)) <= tol.tol_on_edge
            roles[n] = ROLE[side] if fixed else "tip"
    return ContactResult(ident, declared, match, used, tuple(issues), stop, roles)
