"""Pushing phase (MECHANICS.md §7) and initiation of toppling (§5.5), both at theta = 0.

Pushing: A' touches left-chain edge k at (X', z') (relative to P). The contact sticks, so its
force may point anywhere in the cone phi in [phi_n - atan mu_g,max, phi_n + atan mu_g,max]; the base
slides (friction mu_s N to the left). Balance gives

    den = cos phi + mu_s sin phi,   N = W cos phi / den,   x_N = x_c + mu_s [z' + (x_c - X') tan phi]

checked at the two cone edges x {mu_s,min, mu_s,max} (§6: linear / linear-fractional in tan phi
and mu_s, so the extremes suffice).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

from core.mechanics.design import FrictionRange
from core.mechanics.geometry import PartGeometry
from core.tolerances import DEFAULT_TOL, Tolerances

__all__ = ["InitiationResult", "PushingResult", "initiation_check", "pushing_check"]


@dataclass(frozen=True, slots=True)
class PushingResult:
    """§7 verdict. margin_mm = min over combinations of min(x_N, x_2 - x_N)."""

    ok: bool
    codes: tuple[str, ...]
    margin_mm: float
    x_n_range: tuple[float, float]
    combos: list[dict[str, float]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """The §11 ``pushing`` node."""
        return {
            "ok": self.ok,
            "fail_codes": list(self.codes),
            "margin_mm": self.margin_mm,
            "x_N_range_mm": list(self.x_n_range),
            "combinations": list(self.combos),
        }


def pushing_check(
    geom: PartGeometry,
    k: int,
    z_a2: float,
    mu_g: FrictionRange,
    mu_s: FrictionRange,
    tol: Tolerances = DEFAULT_TOL,
) -> PushingResult:
    """MECHANICS §7 with A' at height z_a2 on left-chain edge k (at theta = 0)."""
    _ = tol
    phi_k = float(geom.psi[k])
    x_p = (float(geom.d[k]) + z_a2 * math.cos(phi_k)) / math.sin(phi_k)  # X' = X_k(0, z'), §3
    phi_n = phi_k + math.pi / 2.0
    x_c = float(geom.com[0])
    x2 = geom.x2
    codes: set[str] = set()
    combos: list[dict[str, float]] = []
    xs: list[float] = []
    half = math.atan(mu_g.hi)
    for dphi, ms in itertools.product((-half, half), sorted({mu_s.lo, mu_s.hi})):
        ph = phi_n + dphi
        den = math.cos(ph) + ms * math.sin(ph)
        n_val = math.cos(ph) / den if den != 0 else math.nan
        x_n = x_c + ms * (z_a2 + (x_c - x_p) * math.tan(ph))
        combos.append(
            {"phi_deg": math.degrees(ph), "mu_s": ms, "den": den, "N": n_val, "x_N_mm": x_n}
        )
        if not den > 0:
            codes.add("PUSH_JAM")
            continue
        if not n_val > 0:
            codes.add("PUSH_LIFT")
            continue
        xs.append(x_n)
        if not (0.0 <= x_n <= x2):
            codes.add("PUSH_TIP")
    margin = min((min(x, x2 - x) for x in xs), default=-math.inf)
    rng = (min(xs), max(xs)) if xs else (math.nan, math.nan)
    return PushingResult(not codes, tuple(sorted(codes)), float(margin), rng, combos)


@dataclass(frozen=True, slots=True)
class InitiationResult:
    """§5.5: rate = (h_A - h_A') - x_2 (cot phi_i - cot phi_k) at theta = 0, mm/rad (> 0 passes)."""

    ok: bool
    rate: float

    def to_dict(self) -> dict[str, Any]:
        """The §11 ``initiation`` node."""
        return {"ok": self.ok, "rate_mm_per_rad": self.rate}


def initiation_check(
    geom: PartGeometry, i: int, k: int, z_a: float, z_a2: float
) -> InitiationResult:
    """MECHANICS §5.5 (CW tipping about v_2 must open the jaws) with A on edge i, A' on edge k."""
    phi_i, phi_k = float(geom.psi[i]), float(geom.psi[k])
    si, sk = math.sin(phi_i), math.sin(phi_k)
    ha = (z_a + float(geom.d[i]) * math.cos(phi_i)) / (si * si)  # h = (z + d cos phi)/sin^2 phi
    ha2 = (z_a2 + float(geom.d[k]) * math.cos(phi_k)) / (sk * sk)
    rate = (ha - ha2) - geom.x2 * (1.0 / math.tan(phi_i) - 1.0 / math.tan(phi_k))
    return InitiationResult(rate > 0, rate)
