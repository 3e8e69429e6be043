"""Generated designs the reference admits, and the §11 conditioning filter.

The generators live in tests.support.generators (shipped with the library); the rejection step that keeps
only designs the slow reference admits lives here because core must not import tests.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from tests.reference.brute import reference_check
from tests.support.generators import build_jaws_for_part, jitter_seed_design, random_convex_part

__all__ = [
    "admitted_random_design",
    "admitted_seed_jitter",
    "reversed_segments",
    "scaled_design",
    "well_conditioned",
]


def _admits(step: float) -> Any:
    def accept(d: dict[str, Any]) -> bool:
        return bool(reference_check(d, dtheta_deg=step, lambda_search=False)["admissible"])

    return accept


def admitted_random_design(
    seed: int, *, n: int | None = None, prefilter_step: float = 0.5, max_parts: int = 200
) -> dict[str, Any]:
    """A random convex part with jaws built per MECHANICS.md that the reference admits.

    Parts are drawn from ``seed`` onward; for each part a few jaw candidates are tried
    (``build_jaws_for_part(..., accept=reference admits at prefilter_step)``).
    """
    rng = np.random.default_rng(seed)
    for _ in range(max_parts):
        part = random_convex_part(rng, n)
        try:
            return build_jaws_for_part(part, rng, accept=_admits(prefilter_step), max_tries=4)
        except Exception:  # GeometryError: no accepted candidate for this part
            continue
    raise RuntimeError(f"no admitted random design from seed {seed}")  # pragma: no cover


def admitted_seed_jitter(
    seed: int,
    *,
    scale: tuple[float, float] = (0.5, 2.0),
    jitter: float = 1.0,
    prefilter_step: float = 0.5,
    max_tries: int = 50,
) -> dict[str, Any]:
    """A scaled and jittered seed design the reference admits."""
    rng = np.random.default_rng(seed)
    for _ in range(max_tries):
        d = jitter_seed_design(rng, scale=float(rng.uniform(*scale)), jitter=jitter)
        if _admits(prefilter_step)(d):
            return d
    raise RuntimeError(f"no admitted jittered seed from seed {seed}")  # pragma: no cover


def reversed_segments(d: dict[str, Any]) -> dict[str, Any]:
    """The same jaws with the order of each jaw's segments (and of their endpoints) reversed."""
    out = copy.deepcopy(d)
    for side in ("right", "left"):
        out["jaws"][side]["segments"] = [[q, p] for p, q in out["jaws"][side]["segments"][::-1]]
    return out


def scaled_design(d: dict[str, Any], k: float) -> dict[str, Any]:
    """Every length of the design multiplied by ``k`` (part, COM, jaws, plates, contacts)."""
    out = copy.deepcopy(d)
    p = out["part"]
    p["vertices"] = [[k * x, k * z] for x, z in p["vertices"]]
    p["com"] = [k * p["com"][0], k * p["com"][1]]
    p["vertex_clearance"] = k * p.get("vertex_clearance", 0.0)
    for side in ("right", "left"):
        jw = out["jaws"][side]
        jw["segments"] = [[[k * a for a in w] for w in s] for s in jw["segments"]]
        if "plate" in jw:
            jw["plate"] = {
                key: (k * v if v is not None else None) for key, v in jw["plate"].items()
            }
    for key in ("toppling_vertex", "pushing_vertex"):
        if out.get(key) is not None:
            out[key] = [k * a for a in out[key]]
    if "min_contact_length" in out:
        out["min_contact_length"] = k * out["min_contact_length"]
    return out


def well_conditioned(ref: dict[str, Any], rho: float, rel: float = 1e-3) -> bool:
    """MECHANICS.md §11: every margin exceeds ``rel`` of its scale (in magnitude), and the
    contact-identification lead exceeds 10 tau_id.

    Scales: rho for mm and mm/rad, W (= 1) for forces, 1 otherwise.
    """
    if "contacts" not in ref:
        return True  # stopped in part validation: no margins involved
    leads = ref["contacts"].get("lead_mm", {})
    for v in leads.values():
        if v is not None and v <= 10 * 1e-3:
            return False
    vals: list[tuple[float | None, float]] = []
    if "toppling" in ref:
        m = ref["toppling"]["margins"]
        vals += [(m["u_L"], rho), (m["N_A"], 1.0), (m["N_Ap"], 1.0), (m["N_P"], 1.0)]
        if "JAM" not in ref["failures"]:  # m_jam >= 0 is exactly 0 wherever a jam is possible
            vals += [(m["wedge"], 1.0)]
        if ref["vertex_clearance"] > 0:  # with eps = 0 both eps conditions are vacuous
            vals += [(m["eps"], rho), (ref["eps_final_margin"], rho)]
        if ref["pushing"] is not None:
            vals += [(ref["pushing"]["margin_mm"], rho)]
            vals += [(ref["initiation"]["rate_mm_per_rad"], rho)]
        fc = ref["form_closure"]
        vals += [(fc["lp_t"], 1.0), (fc["margin"], 1.0)]
        if ref["trajectory"] is not None and ref["trajectory"]["knife_edge"]:
            return False
    for v, scale in vals:
        if v is None or not math.isfinite(v):
            continue
        if abs(v) <= rel * scale:
            return False
    return True
