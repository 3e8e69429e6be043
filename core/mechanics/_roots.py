"""Vectorised root machinery on theta grids (MECHANICS.md §5.6, §8.2).

Private helpers of ``core.mechanics.trajectory`` and ``core.mechanics.quasi_vertex``: sign-change brackets of many
functions sampled on one grid, the dip test (two roots inside a grid cell), a vectorised
golden-section extremum search and a vectorised modified regula falsi (Anderson-Björck) that
refines every bracket at once. Angles are radians; the functions are given as callables
theta (k,) -> f (k,) for a fixed set of brackets.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from core.typed import Array

__all__ = [
    "GOLDEN_ITERS",
    "dip_brackets",
    "golden_extremum",
    "illinois",
    "live_functions",
    "sign_brackets",
]

_BISECT_MAX = 60
GOLDEN_ITERS = 40  # 0.618^40 ~ 4e-9 of two grid cells


def illinois(
    f: Callable[[Array], Array], lo: Array, hi: Array, f_lo: Array, f_hi: Array, xtol: float
) -> Array:
    """Vectorised modified regula falsi (Anderson-Björck) on brackets with a sign change.

    Each step takes the secant point of the bracket; when the same end is replaced twice in a
    row the stale end's value is scaled by m = 1 - f(x) / f(replaced end) (0.5 if m <= 0: the
    Illinois step), which keeps the convergence superlinear. Stops when every iterate moved by
    at most ``xtol``, every bracket is narrower than ``xtol``, or every |f(x)| is below
    0.01 xtol times the bracket's secant slope (the Newton estimate of the remaining error;
    saves the confirming evaluation). Bracket updates are done in place. A bracket end may be an
    exact zero; the two ends never have the same sign, so f_hi - f_lo != 0 (a bisection step
    covers underflow).
    """
    lo, hi, f_lo, f_hi = lo.copy(), hi.copy(), f_lo.copy(), f_hi.copy()
    x = lo.copy()
    # which end the previous iterate replaced (neither before the first step)
    prev_left = np.zeros(len(lo), dtype=bool)
    prev_right = prev_left
    for _ in range(_BISECT_MAX):
        den = f_hi - f_lo
        if den.all():
            x_new = hi - f_hi * (hi - lo) / den
        else:  # pragma: no cover - only after underflow of a scaled end value
            nz = den != 0.0
            x_new = np.where(nz, hi - f_hi * (hi - lo) / np.where(nz, den, 1.0), 0.5 * (lo + hi))
        np.minimum(np.maximum(x_new, lo, out=x_new), hi, out=x_new)  # = np.clip, cheaper
        fx = f(x_new)
        step = np.abs(x_new - x)
        x = x_new
        if step.max(initial=0.0) <= xtol:
            break
        if (np.abs(fx) * (hi - lo) <= 0.01 * xtol * np.abs(den)).all():
            break
        left = np.sign(fx) == np.sign(f_lo)
        right = ~left
        # replace lo where fx has the sign of f_lo, else hi; scale the stale end
        stale_hi, stale_lo = left & prev_left, right & prev_right
        if stale_hi.any():
            np.multiply(f_hi, _ab_factor(fx, f_lo), out=f_hi, where=stale_hi)
        if stale_lo.any():
            np.multiply(f_lo, _ab_factor(fx, f_hi), out=f_lo, where=stale_lo)
        np.copyto(lo, x, where=left)
        np.copyto(f_lo, fx, where=left)
        np.copyto(hi, x, where=right)
        np.copyto(f_hi, fx, where=right)
        prev_left, prev_right = left, right
        if (hi - lo).max(initial=0.0) <= xtol:
            break
    return x


def _ab_factor(f_new: Array, f_replaced: Array) -> Array:
    """Anderson-Björck scaling 1 - f_new / f_replaced of the stale end, elementwise; 0.5 where
    it is not positive (the Illinois step), 1 where the replaced end is an exact zero."""
    m = np.zeros_like(f_new)
    np.divide(f_new, f_replaced, out=m, where=f_replaced != 0.0)
    np.subtract(1.0, m, out=m)
    out: Array = np.where(m > 0.0, m, 0.5)
    return out


def live_functions(f: Array, zero: float) -> NDArray[np.bool_]:
    """(P,) True for the event functions that are not identically zero on the grid (§8.2)."""
    out: NDArray[np.bool_] = np.abs(f).max(axis=0) > zero
    return out


def sign_brackets(
    f: Array, zero: float, live: NDArray[np.bool_] | None = None
) -> tuple[NDArray[np.intp], ...]:
    """Grid cells (cell, *index) with a sign change of a not-identically-zero function."""
    if live is None:
        live = live_functions(f, zero)
    sg = np.sign(f)
    change = (sg[:-1] != sg[1:]) & live[None, ...]
    return tuple(np.nonzero(change))


def dip_brackets(
    f: Array, zero: float, live: NDArray[np.bool_] | None = None
) -> tuple[NDArray[np.intp], ...]:
    """Interior grid points (j, *index) where f may touch zero without a sign change on the grid.

    A discrete extremum of f toward zero at grid point j (same sign at j - 1, j, j + 1, |f_j|
    within one grid step's change) may hide two roots in [theta_{j-1}, theta_{j+1}]: a vertex
    that dips into a jaw and leaves again between two samples.

    The closeness test |f_j| <= max(|f_j - f_{j-1}|, |f_{j+1} - f_j|) is applied first (it
    rejects almost every point); the sign and extremum conditions only on what passes.
    """
    if live is None:
        live = live_functions(f, zero)
    d = np.diff(f, axis=0)
    ad = np.abs(d)
    mid = f[1:-1]
    near = np.abs(mid) <= np.maximum(ad[:-1], ad[1:])
    j, *rest = np.nonzero(near)
    if len(j) == 0:
        return (j, *rest)
    idx = (j, *rest)
    m = mid[idx]
    dp, dn = d[:-1][idx], d[1:][idx]
    lo_v, hi_v = f[:-2][idx], f[2:][idx]
    sg = np.sign(m)
    keep = (
        (dp * dn < 0.0)
        & (np.sign(dn) == sg)
        & (sg != 0.0)
        & (np.sign(lo_v) == sg)
        & (np.sign(hi_v) == sg)
        & live[tuple(rest)]
    )
    return (j[keep] + 1, *(r[keep] for r in rest))


def golden_extremum(
    f: Callable[[Array], Array], lo: Array, hi: Array, sign: Array, iters: int
) -> tuple[Array, Array]:
    """Vectorised golden-section search of min sign * f on [lo, hi]: (theta, f(theta))."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.copy(), hi.copy()
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = sign * f(c), sign * f(d)
    for _ in range(iters):
        left = fc < fd  # the minimum is in [a, d]
        a = np.where(left, a, c)
        b = np.where(left, d, b)
        x = np.where(left, b - g * (b - a), a + g * (b - a))
        fx = sign * f(x)
        c, d, fc, fd = (
            np.where(left, x, d),
            np.where(left, c, x),
            np.where(left, fx, fd),
            np.where(left, fc, fx),
        )
    best = np.where(fc < fd, c, d)
    return best, sign * np.minimum(fc, fd)
