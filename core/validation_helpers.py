"""Float helpers of the validation (MECHANICS.md §1): polygon edge vectors, point in polygon,
and the plate resolution of §1.6 on values already at hand. Split from ``core.validation``
(size); private to it.
"""

from __future__ import annotations

from core.design import (
    DEFAULT_PLATE_DEPTH,
    DEFAULT_PLATE_MARGIN,
    DEFAULT_PLATE_THICKNESS,
    JawSpec,
    Plate,
    PlateSpec,
)
from core.errors import GeometryError

__all__: list[str] = []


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
    """``core.design.resolve_plate(design, jaw.side)`` (MECHANICS §1.6) with the final-pose vertex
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
