"""Fast-vs-reference comparison per the MECHANICS.md §11 acceptance contract."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["MARGIN_KEYS", "compare", "get_margin"]

#: reference margin name -> accepted spellings in the fast ``to_dict()`` (toppling.margins)
MARGIN_KEYS: dict[str, tuple[str, ...]] = {
    "u_L": ("u_L", "u_l"),
    "N_A": ("N_A",),
    "N_Ap": ("N_A'", "N_Ap", "N_A2"),
    "N_P": ("N_P",),
    "wedge": ("wedge", "m_jam"),
    "eps": ("eps", "eps_moving"),
}


def _num(x: Any) -> float | None:
    if isinstance(x, bool) or x is None:
        return None
    if isinstance(x, int | float):
        return float(x)
    if isinstance(x, dict):
        for k in ("value", "min", "margin"):
            if k in x:
                return _num(x[k])
    return None


def get_margin(fast: dict[str, Any], name: str) -> float | None:
    m = (fast.get("toppling") or {}).get("margins") or {}
    for k in MARGIN_KEYS[name]:
        if k in m:
            return _num(m[k])
    return None


def _first(d: dict[str, Any], *keys: str) -> float | None:
    for k in keys:
        if k in d:
            v = _num(d[k])
            if v is not None:
                return v
    return None


def _pt(x: Any) -> tuple[float, float] | None:
    if isinstance(x, list | tuple) and len(x) == 2 and all(isinstance(a, int | float) for a in x):
        return float(x[0]), float(x[1])
    if isinstance(x, dict) and "point" in x:
        return _pt(x["point"])
    return None


def compare(fast: dict[str, Any], ref: dict[str, Any]) -> dict[str, Any]:
    """Differences of one design: verdict, codes, identified contacts, fail_theta, margins."""
    out: dict[str, Any] = {
        "verdict_equal": bool(fast["admissible"]) == bool(ref["admissible"]),
        "codes_equal": sorted(fast["failures"]) == ref["failures"],
        "fast_codes": sorted(fast["failures"]),
        "ref_codes": ref["failures"],
    }
    # identified contacts
    if ref.get("contacts") and fast.get("contacts"):
        same = True
        for role in ("toppling", "pushing"):
            a = _pt(fast["contacts"].get("identified", {}).get(role))
            b = _pt(ref["contacts"]["identified"][role])
            if (a is None) != (b is None) or (
                a is not None and b is not None and math.dist(a, b) > 1e-6
            ):
                same = False
        out["contacts_equal"] = same
    # fail theta: the reference's is the first failing sample, the true onset is in (b - step, b]
    d_theta: list[float] = []
    for sec in ("toppling", "trajectory"):
        if ref.get(sec) and fast.get(sec):
            a, b = fast[sec].get("fail_theta_deg"), ref[sec]["fail_theta_deg"]
            if a is not None and b is not None:
                d_theta.append(abs(float(a) - float(b)))
            elif (a is None) != (b is None):
                d_theta.append(math.inf)
    out["d_fail_theta"] = max(d_theta) if d_theta else None
    # trajectory depth proxy per jaw (§8.1 diagnostic, not a §11 margin)
    ft, rt = fast.get("trajectory") or {}, ref.get("trajectory") or {}
    fd, rd = ft.get("max_depth_mm"), rt.get("max_depth_by_jaw")
    if isinstance(fd, dict) and isinstance(rd, dict):
        out["d_depth"] = max(abs(float(fd.get(k) or 0.0) - float(rd[k])) for k in rd)
    else:
        out["d_depth"] = None
    # margins
    dm: dict[str, float] = {}
    if ref.get("toppling") and fast.get("toppling"):
        for name in MARGIN_KEYS:
            a = get_margin(fast, name)
            b = ref["toppling"]["margins"][name]
            if a is not None and b is not None and math.isfinite(b) and math.isfinite(a):
                dm[name] = abs(a - b)
        rp = ref.get("pushing") or {"margin_mm": None}
        ri = ref.get("initiation") or {"rate_mm_per_rad": None}
        pairs = [
            (
                _first(fast.get("pushing") or {}, "margin_mm", "margin"),
                rp["margin_mm"],
                "pushing",
            ),
            (
                _first(fast.get("initiation") or {}, "rate_mm_per_rad", "rate", "margin"),
                ri["rate_mm_per_rad"],
                "initiation",
            ),
            (
                _first(fast.get("form_closure") or {}, "lp_t"),
                ref["form_closure"]["lp_t"],
                "fc_lp_t",
            ),
            (
                _first(fast.get("form_closure") or {}, "margin"),
                ref["form_closure"]["margin"],
                "fc_eps",
            ),
            (_num(fast.get("eps_final_margin")), ref.get("eps_final_margin"), "eps_final"),
        ]
        for a, b, name in pairs:
            if a is not None and b is not None and math.isfinite(a) and math.isfinite(b):
                dm[name] = abs(a - b)
    out["d_margins"] = dm
    return out
