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
    half = math.atan(mu_g.hi)
    mus = sorted({mu_s.lo, mu_s.hi})
    for dphi, ms in itertools.product((-half, half), mus):
        ph = phi_n + dphi
        den = math.cos(ph) + ms * math.sin(ph)
        n_val = math.cos(ph) / den if den != 0 else math.nan
        x_n = x_c + ms * (z_a2 + (x_c - x_p) * math.tan(ph))
        combos.append(
            {"phi_deg": math.degrees(ph), "mu_s": ms, "den": den, "N": n_val, "x_N_mm": x_n}
        )
        if not den > 0:
            codes.add("PUSH_JAM")
        elif not n_val > 0:
            codes.add("PUSH_LIFT")
    xs = _tip_extremes(phi_n - half, phi_n + half, mus, x_c, x_p, z_a2)
    if any(not (0.0 <= x <= x2) for x in xs):
        codes.add("PUSH_TIP")
    margin = min((min(x, x2 - x) for x in xs), default=-math.inf)
    rng = (min(xs), max(xs)) if xs else (math.nan, math.nan)
    return PushingResult(not codes, tuple(sorted(codes)), float(margin), rng, combos)


def _tip_extremes(
    c_lo: float, c_hi: float, mus: list[float], x_c: float, x_p: float, z: float
) -> list[float]:
    """x_N at the vertices of the feasible set of (phi, mu_s) (issue 10 item 4, errata 10.4).

    The tip test 0 <= x_N <= x_2 (§7) applies where the push is an equilibrium: den > 0 and
    N > 0, i.e. cos phi > 0 and 1 + mu_s tan phi > 0. With t = tan phi, x_N = x_c + mu z' +
    mu t (x_c - X') is bilinear in (t, mu) and the feasible set is the box (cone x mu range)
    cut by the hyperbola mu t = -1, so the extremes of x_N lie at its vertices: the feasible box
    corners, the jam boundary at each mu end (phi = atan mu - pi/2, limit x_N = X' + mu z') and
    where the jam boundary crosses a cone edge (mu = -1 / tan c, same limit), and the lift
    boundary phi -> pi/2 (x_N unbounded unless mu (x_c - X') = 0). When every corner is an
    equilibrium these are exactly the four corners of §7. Returns the values (mm, may be inf).
    """
    half_pi = math.pi / 2.0
    # the cone (width < pi) meets at most one window cos phi > 0: shift it there
    shift = 2.0 * math.pi * round(0.5 * (c_lo + c_hi) / (2.0 * math.pi))
    c_lo, c_hi = c_lo - shift, c_hi - shift
    lo_w, hi_w = max(c_lo, -half_pi), min(c_hi, half_pi)
    if not lo_w <= hi_w:  # (a single direction when mu_g,max = 0)
        return []
    out: list[float] = []
    for mu in mus:
        if mu == 0.0:  # no table friction: x_N = x_c wherever cos phi > 0
            out.append(x_c)
            continue
        jam = math.atan(mu) - half_pi  # den = 0 there
        if jam >= hi_w:
            continue
        if jam >= lo_w:
            out.append(x_p + mu * z)  # limit at the jam boundary
        else:
            out.append(x_c + mu * (z + (x_c - x_p) * math.tan(lo_w)))
        if hi_w >= half_pi:  # the cone reaches the lift boundary N -> 0
            k = mu * (x_c - x_p)
            out.append(x_c + mu * z if k == 0 else math.copysign(math.inf, k))
        else:
            out.append(x_c + mu * (z + (x_c - x_p) * math.tan(hi_w)))
    for c in (lo_w, hi_w):
        if -half_pi < c < 0.0:
            mu_c = -1.0 / math.tan(c)
            if mus[0] < mu_c < mus[-1]:
                out.append(x_p + mu_c * z)
    return out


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
