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
    "friction_from_zero",
    "refined_design",
    "reversed_segments",
    "scaled_design",
    "single_tip_seed",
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


# ----------------------------------------------------------------------------- issue 10 item 7

#: the seed's contacts (MECHANICS.md §13(a)): A = a4 ends R2, A' = a8 ends L2
SEED_A = (5.905, 95.568)
SEED_AP = (-6.641, 3.707)


def single_tip_seed(seed_doc: dict[str, Any], side: str, length_mm: float) -> dict[str, Any]:
    """The seed with the segment that ends at A (jaw R: R2) or A' (jaw L: L2) cut to its last
    ``length_mm`` (measured from A / A' along the segment): that segment keeps one tip, its
    other end is the contact, so LENGTH of it binds λ_max once it is the shortest (issue 10
    item 1: R2 cut to 10 mm). With ``length_mm`` below 0.1 mm the tip ends within 0.1 mm of the
    contact (around tol_on_edge = 0.05 mm: the endpoint grouping of §2.5)."""
    out = copy.deepcopy(seed_doc)
    c = np.asarray(SEED_A if side == "right" else SEED_AP, dtype=float)
    segs = out["jaws"][side]["segments"]
    k = next(i for i, (p, q) in enumerate(segs) if min(math.dist(p, c), math.dist(q, c)) < 1e-6)
    p, q = (np.asarray(w, dtype=float) for w in segs[k])
    far = p if math.dist(p, c) > math.dist(q, c) else q
    u = (far - c) / float(np.hypot(*(far - c)))
    tip = (c + length_mm * u).tolist()
    segs[k] = [tip, c.tolist()] if far is p else [c.tolist(), tip]
    return out


def friction_from_zero(
    d: dict[str, Any], gripper: float | None, surface: float | None
) -> dict[str, Any]:
    """``d`` with the friction ranges [0, gripper] and/or [0, surface] (None: unchanged), so the
    friction box contains 0 (sticking limits, §5.2, §7)."""
    out = copy.deepcopy(d)
    if gripper is not None:
        out["part"]["mu_gripper"] = [0.0, gripper]
    if surface is not None:
        out["part"]["mu_surface"] = [0.0, surface]
    return out


def _arc(p: Any, q: Any, k: int, sag: float) -> list[list[float]]:
    """k points strictly between p and q on a circular arc bulging outward (to the right of
    p -> q, outside a CCW polygon) by ``sag`` at its middle."""
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    d = q - p
    ln = float(np.hypot(*d))
    nrm = np.array([d[1], -d[0]]) / ln
    r = (ln * ln / 4 + sag * sag) / (2 * sag)
    c = (p + q) / 2 - nrm * (r - sag)
    a0 = math.atan2(p[1] - c[1], p[0] - c[0])
    a1 = math.atan2(q[1] - c[1], q[0] - c[0])
    if a1 < a0:  # counter-clockwise about the centre, which lies inside the part
        a1 += 2 * math.pi
    return [
        [float(c[0] + r * math.cos(a)), float(c[1] + r * math.sin(a))]
        for a in np.linspace(a0, a1, k + 2)[1:-1]
    ]


def refined_design(d: dict[str, Any], n: int, rel_sag: float = 1e-3) -> dict[str, Any] | None:
    """``d`` with its free part edges (neither the base e1 nor an edge carrying a segment, by the
    reference's own segment assignment at θ_f) refined into outward circular arcs of sagitta
    ``rel_sag`` x the edge length until the part has ``n`` vertices (a strictly convex
    n-gon with the same jaws); None when ``d`` has no free edge or more than n vertices.
    Vertices are shared out in proportion to the free edges' lengths."""
    from core.mechanics.design import parse_design  # parsing only, as the reference does

    design = parse_design(d)
    v = np.asarray(design.part.vertices, dtype=float)
    m = len(v)
    th = math.radians(design.part.theta_f_deg)
    rot = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    vf = v @ rot  # vertices at theta_f (W frame)
    used = {0}
    for side in ("right", "left"):
        for seg in d["jaws"][side]["segments"]:
            mid = (np.asarray(seg[0], dtype=float) + np.asarray(seg[1], dtype=float)) / 2
            dist = []
            for i in range(m):
                a, b = vf[i], vf[(i + 1) % m]
                e = b - a
                t = float(np.clip(np.dot(mid - a, e) / np.dot(e, e), 0.0, 1.0))
                dist.append(float(np.hypot(*(a + t * e - mid))))
            used.add(int(np.argmin(dist)))
    free = [i for i in range(m) if i not in used]
    extra = n - m
    if extra < 0 or (extra and not free):
        return None
    lens = np.array([float(np.hypot(*(v[(i + 1) % m] - v[i]))) for i in free])
    share = np.floor(extra * lens / lens.sum()).astype(int)
    share[np.argsort(-lens)[: extra - int(share.sum())]] += 1
    verts: list[list[float]] = []
    for i in range(m):
        verts.append([float(x) for x in v[i]])
        if i in free and share[free.index(i)]:
            p, q = v[i], v[(i + 1) % m]
            verts += _arc(p, q, int(share[free.index(i)]), rel_sag * float(np.hypot(*(q - p))))
    out = copy.deepcopy(d)
    out["part"]["vertices"] = verts
    return out
