"""The part's translation in a jaw's frame, t_X(theta), as data (MECHANICS.md §3).

While the part topples, the contact point c = (x, z) of jaw X stays on one part edge e per
regime, so in jaw X's frame the part is R(theta) Part + (t_X(theta), 0) with

    t_X(theta) = x - X_e(theta, z),   X_e(theta, z) = (d_e + z cos(theta + psi_e)) / sin(theta + psi_e)

(d_e, psi_e: the edge's line parameters of ``core.geometry.PartGeometry``). The edge changes at
the contact-edge switches. :class:`EdgeTranslation` holds x, z and the per-regime (d_e, psi_e);
it is callable like any translation (``theta -> t``), and it also evaluates from precomputed
cos/sin of theta and a regime index, which lets the trajectory sweep (``core.trajectory``) share
the trigonometry of its event functions instead of calling back per jaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from core.typed import Array

__all__ = ["EdgeTranslation", "translation_at"]


@dataclass(frozen=True, slots=True, eq=False)
class EdgeTranslation:
    """t_X(theta) of one contact sliding on part edges (MECHANICS.md §3), vectorised.

    Attributes
    ----------
    x, z : float, mm
        The contact point in jaw X's frame (= W at the final grasp).
    starts : (r,) float, rad
        Start angle of each regime (ascending, ``starts[0]`` = 0); regime k covers
        [starts[k], starts[k + 1]) and the last one extends to theta_f and beyond.
    edges : (r,) int
        Contact edge of each regime (0-based), -1 where the contact is lost (t is NaN there).
    d, psi : (r,) float, mm and rad
        Line parameters of each regime's edge (0 where the edge is -1).
    """

    x: float
    z: float
    starts: Array
    edges: NDArray[np.intp]
    d: Array
    psi: Array
    _table: Array = field(init=False, repr=False)  # (5, r) rows of coefficients()

    def __post_init__(self) -> None:
        # a handful of regimes: the rows are built from Python floats in one array call
        r = len(self.edges)
        psi = self.psi.tolist()
        table = np.array(
            [
                [self.x] * r,
                self.d.tolist(),
                [self.z] * r,
                [math.cos(p) for p in psi],
                [math.sin(p) for p in psi],
            ]
        )
        if min(self.edges.tolist()) < 0:
            table[:, self.edges < 0] = np.nan
        object.__setattr__(self, "_table", table)

    def regime(self, theta: Array) -> NDArray[np.intp]:
        """(k,) regime index of each theta (rad); below 0 -> regime 0."""
        if len(self.starts) == 1:
            return np.zeros(np.shape(theta), dtype=np.intp)
        reg = np.searchsorted(self.starts, theta, side="right") - 1
        out: NDArray[np.intp] = np.clip(reg, 0, len(self.starts) - 1)
        return out

    def __call__(self, theta: Array) -> Array:
        """t_X(theta): (k,) rad -> (k,) mm; NaN where the contact is lost."""
        th = np.asarray(theta, dtype=np.float64)
        if len(self.edges) == 1 and self.edges[0] >= 0:
            phi = th + float(self.psi[0])
            return np.asarray(self.x - (float(self.d[0]) + self.z * np.cos(phi)) / np.sin(phi))
        reg = self.regime(th)
        phi = self.psi[reg] + th
        with np.errstate(divide="ignore", invalid="ignore"):  # lost regimes are masked
            x = (self.d[reg] + self.z * np.cos(phi)) / np.sin(phi)
        return np.asarray(np.where(self.edges[reg] >= 0, self.x - x, np.nan))

    def coefficients(self, reg: NDArray[np.intp]) -> Array:
        """(5, k) rows (x, d, z, cos psi, sin psi) of regimes ``reg`` for :func:`translation_at`
        (NaN columns where the contact is lost)."""
        out: Array = self._table[:, reg]
        return out


def translation_at(coef: Array, c: Array, s: Array) -> Array:
    """t = x - (d + z cos phi) / sin phi from cos/sin of theta (phi = theta + psi by the angle sum).

    Parameters
    ----------
    coef : (5, ...) rows (x, d, z, cos psi, sin psi) (``EdgeTranslation.coefficients``), each
        broadcastable with ``c``.
    c, s : arrays, cos and sin of theta.

    Returns
    -------
    t, mm, the broadcast shape.
    """
    cp, sp = coef[3], coef[4]
    out: Array = coef[0] - (coef[1] + coef[2] * (c * cp - s * sp)) / (s * cp + c * sp)
    return out
