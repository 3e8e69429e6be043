"""Convex pieces of the jaw polygon J_X (MECHANICS.md §1.6) on Python floats.

The values of ``core.design.module_polygons`` (same vertices, same order, same CCW decision),
built with a single ``np.array`` call per check. Split from ``core.contacts`` (size); that module
re-exports ``_jaw_pieces`` (``core.admissibility`` imports it from there).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import chain

import numpy as np

from core.design import Plate
from core.typed import Array, Side

__all__: list[str] = []

_chain = chain.from_iterable


def _is_cw(poly: list[list[float]], bound: float) -> bool:
    """Whether ``core.design._ccw`` reverses this 4-gon (its shoelace area2 < 0).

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
    """``core.design.module_polygons`` on Python floats (the same vertices in the same order).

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


def _jaw_pieces(segments: Array, plate: Plate, side: Side) -> tuple[Array, ...]:
    """Convex pieces of J_X (MECHANICS §1.6): the values of ``core.design.module_polygons``.

    segments : (m, 2, 2) mm, ``[p, q]`` per module (W, final grasp). Returns m + 1 read-only
    (4, 2) arrays, CCW. Not memoised: ``resolve_contacts`` builds them once per check and exposes
    them as ``ContactResult.jaw_pieces``.
    """
    segs = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2).tolist()
    return _pieces_arrays(_pieces_xz(segs, plate, side))[0]
