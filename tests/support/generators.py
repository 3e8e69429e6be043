"""Design generators (and assertions) for the tests and the benchmarks (STYLE.md §17).

The generators return design documents in the JSON format of docs/formats.md (plain dicts,
``parse_design``-ready), so that the fast implementation and the brute-force reference in
``tests/reference`` consume exactly the same input.

* :func:`random_convex_part` - a random strictly convex part resting stably on e1 with a valid
  theta_f (MECHANICS.md §1 steps 1-3);
* :func:`jitter_seed_design` - the canonical seed (MECHANICS.md §13) scaled and jittered, its
  jaws rebuilt at the same along-edge fractions of the jittered edges;
* :func:`build_jaws_for_part` - jaws for any part following MECHANICS.md's rules (segments on
  visible edges at theta_f, jaw R on the right chain near the top, jaw L on the left chain near
  P, no declared contacts so they are identified, §2.5); an optional ``accept`` predicate (e.g.
  "the slow reference admits it") turns it into a rejection sampler.

Examples
--------
>>> part = random_convex_part(7)
>>> part["vertices"][0], part["vertices"][1][1]
([0.0, 0.0], 0.0)
>>> d = build_jaws_for_part(part, 7)
>>> sorted(d["jaws"])
['left', 'right']
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from core.errors import GeometryError
from core.typed import Points2D

__all__ = [
    "SEED_DESIGN",
    "assert_jaw_close",
    "build_jaws_for_part",
    "jitter_seed_design",
    "random_convex_part",
]

RngLike = np.random.Generator | int | None

#: The canonical seed J_max with identified contacts (MECHANICS.md §13 (a), samples/seed).
SEED_DESIGN: dict[str, Any] = {
    "part": {
        "vertices": [[0.0, 0.0], [51.2, 0.0], [64.1, 57.2], [37.5, 96.2], [-32.2, 44.6]],
        "com": [21.9, 42.3],
        "theta_f_deg": 25.0,
        "mu_gripper": 0.0875,
        "mu_surface": 0.0875,
        "vertex_clearance": 0.0,
    },
    "jaws": {
        "right": {
            "segments": [
                [[46.403, 21.638], [33.921, 78.931]],
                [[33.921, 78.931], [5.905, 95.568]],
            ]
        },
        "left": {
            "segments": [
                [[-6.669, 103.035], [-39.767, 42.044]],
                [[-48.032, 26.813], [-6.641, 3.707]],
            ]
        },
    },
}


def _rot(theta: float) -> Points2D:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]], dtype=np.float64)


def _centroid(v: Points2D) -> Points2D:
    x, z = v[:, 0], v[:, 1]
    xn, zn = np.roll(x, -1), np.roll(z, -1)
    cr = x * zn - xn * z
    a = cr.sum() / 2.0
    return np.array([((x + xn) * cr).sum() / (6 * a), ((z + zn) * cr).sum() / (6 * a)])


def _theta_land(v: Points2D) -> float:
    """pi - max_{j>=2} atan2(z_j, x_j), radians (MECHANICS.md §1 step 3)."""
    return math.pi - float(np.max(np.arctan2(v[1:, 1], v[1:, 0])))


def _strictly_convex_ccw(v: Points2D, tol: float = 1e-9) -> bool:
    d = np.roll(v, -1, axis=0) - v
    cr = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
    turn = np.arctan2(cr, (d * np.roll(d, -1, axis=0)).sum(axis=1)).sum()
    return bool(np.all(cr > tol) and abs(turn - 2 * math.pi) < 1e-6)


def random_convex_part(
    rng: RngLike = None,
    n: int | None = None,
    *,
    size: float = 100.0,
    mu: tuple[float, float] = (0.02, 0.15),
    theta_frac: tuple[float, float] = (0.3, 0.7),
    shape: str = "ellipse",
) -> dict[str, Any]:
    """A random strictly convex part section ("part" of the design JSON), MECHANICS.md §1.

    Parameters
    ----------
    rng : seed or Generator (``np.random.default_rng(rng)`` once).
    n : number of vertices (default: uniform in 4..8).
    size : mm, approximate diameter.
    mu : range from which mu_gripper and mu_surface are drawn (each a single number).
    theta_frac : theta_f is drawn as this fraction range of theta_land.
    shape : "ellipse" (vertices on a random tilted ellipse, any edge may be the base) or "dome"
        (a flat base e1 and n - 2 vertices on a sheared half-ellipse above it: theta_land stays
        near 90 deg for any n, which the scaling benchmark needs; a fine "ellipse" polygon
        rolls, theta_land -> 0).

    Returns
    -------
    dict with ``vertices`` ((n, 2) list, CCW, v1 = (0, 0), v2 = (x2 > 0, 0), z_j > 0 for j >= 3),
    ``com`` (the area centroid, strictly above e1 with 10 % margin), ``theta_f_deg``,
    ``mu_gripper``, ``mu_surface``, ``vertex_clearance`` (0).

    The vertices lie on a random ellipse at stratified angles (strictly convex by
    construction); the base e1 is a random edge on which the centroid rests stably.
    """
    g = np.random.default_rng(rng)
    nv = int(g.integers(4, 9)) if n is None else int(n)
    if nv < 3:
        raise GeometryError(f"a part needs at least 3 vertices, got {nv}")
    if shape not in ("ellipse", "dome"):
        raise ValueError(f"shape must be 'ellipse' or 'dome', got {shape!r}")
    for _ in range(1000):
        if shape == "dome":
            w, h = size * g.uniform(0.6, 1.0), size * g.uniform(0.5, 1.0)
            t = (np.arange(nv - 2) + g.uniform(0.15, 0.85, nv - 2)) * (math.pi / (nv - 2))
            arc = np.stack([w / 2 + w / 2 * np.cos(t), h * np.sin(t)], axis=1)
            pts = np.vstack([[[0.0, 0.0], [w, 0.0]], arc])
            pts[:, 0] += g.uniform(-0.3, 0.3) * pts[:, 1]
            pts = pts @ _rot(g.uniform(0.0, 2 * math.pi)).T  # the base edge is found again below
        else:
            ang = (np.arange(nv) + g.uniform(0.15, 0.85, nv)) * (2 * math.pi / nv)
            a, b = size / 2.0, size / 2.0 * g.uniform(0.55, 1.0)
            tilt = g.uniform(0.0, math.pi)
            pts = np.stack([a * np.cos(ang), b * np.sin(ang)], axis=1) @ _rot(tilt).T
        c = _centroid(pts)
        cands = []
        for i in range(nv):
            p, q = pts[i], pts[(i + 1) % nv]
            u = (q - p) / np.linalg.norm(q - p)
            s = float(np.dot(c - p, u)) / float(np.linalg.norm(q - p))
            if 0.15 < s < 0.85:
                cands.append(i)
        if not cands:
            continue
        i = 0 if shape == "dome" and 0 in cands else int(g.choice(cands))
        if shape == "dome" and i != 0:
            continue
        p, q = pts[i], pts[(i + 1) % nv]
        phi = math.atan2(q[1] - p[1], q[0] - p[0])
        v = (np.roll(pts, -i, axis=0) - p) @ _rot(-phi).T
        v[0] = 0.0
        v[1, 1] = 0.0
        com = (c - p) @ _rot(-phi).T
        if not (_strictly_convex_ccw(v) and np.all(v[2:, 1] > 1e-6)):
            continue
        th_land = _theta_land(v)
        th_f = math.degrees(th_land * g.uniform(*theta_frac))
        if not 1.0 < th_f < 80.0:
            continue
        return {
            "vertices": v.tolist(),
            "com": com.tolist(),
            "theta_f_deg": th_f,
            "mu_gripper": float(g.uniform(*mu)),
            "mu_surface": float(g.uniform(*mu)),
            "vertex_clearance": 0.0,
        }
    raise GeometryError(
        "random_convex_part: no stable part found in 1000 draws"
    )  # pragma: no cover


def _final(part: dict[str, Any]) -> Points2D:
    v = np.asarray(part["vertices"], dtype=np.float64)
    return v @ _rot(math.radians(float(part["theta_f_deg"]))).T


def _edge_point(vf: Points2D, i: int, f: float) -> list[float]:
    p, q = vf[i], vf[(i + 1) % len(vf)]
    return [float(x) for x in p + f * (q - p)]


def _seed_fractions() -> list[tuple[str, int, float, float]]:
    """(side, edge index, fraction of p, fraction of q) of the seed segments on their edges."""
    vf = _final(SEED_DESIGN["part"])
    out = []
    for side in ("right", "left"):
        for p, q in SEED_DESIGN["jaws"][side]["segments"]:
            best: tuple[float, int, float, float] | None = None
            for i in range(len(vf)):
                a, b = vf[i], vf[(i + 1) % len(vf)]
                d = b - a
                ln2 = float(d @ d)
                fs = [float((np.asarray(w) - a) @ d) / ln2 for w in (p, q)]
                dist = max(
                    abs(float(d[0] * (w[1] - a[1]) - d[1] * (w[0] - a[0]))) / math.sqrt(ln2)
                    for w in (p, q)
                )
                if best is None or dist < best[0]:
                    best = (dist, i, fs[0], fs[1])
            assert best is not None
            out.append((side, best[1], min(max(best[2], 0.0), 1.0), min(max(best[3], 0.0), 1.0)))
    return out


def jitter_seed_design(
    rng: RngLike = None, scale: float = 1.0, jitter: float = 0.0, *, inset: float = 0.0
) -> dict[str, Any]:
    """The seed design (MECHANICS.md §13) scaled by ``scale`` and jittered by ``jitter`` mm.

    Parameters
    ----------
    rng : seed or Generator.
    scale : factor applied to every length (part, COM, jaws).
    jitter : mm, standard deviation of the Gaussian displacement of v_3..v_n, of x_2 and of the
        COM (half of it); redrawn until the part stays strictly convex and stable.
    inset : fraction (of the edge length) by which every segment endpoint is moved off the part
        vertices it sits on, toward the segment interior (0 keeps the seed's tips on vertices).

    Returns
    -------
    design dict; the jaws are rebuilt at the seed's along-edge fractions of the jittered edges at
    theta_f = 25 deg, contacts not declared.
    """
    g = np.random.default_rng(rng)
    base = np.asarray(SEED_DESIGN["part"]["vertices"], dtype=np.float64) * scale
    com0 = np.asarray(SEED_DESIGN["part"]["com"], dtype=np.float64) * scale
    for _ in range(1000):
        v = base.copy()
        if jitter > 0:
            v[2:] += g.normal(0.0, jitter, v[2:].shape)
            v[1, 0] += g.normal(0.0, jitter)
        com = com0 + (g.normal(0.0, jitter / 2.0, 2) if jitter > 0 else 0.0)
        if not (_strictly_convex_ccw(v) and 0 < com[0] < v[1, 0] and np.all(v[2:, 1] > 0)):
            continue
        if math.degrees(_theta_land(v)) <= 25.0:
            continue
        part = dict(SEED_DESIGN["part"])
        part["vertices"] = v.tolist()
        part["com"] = com.tolist()
        vf = _final(part)
        jaws: dict[str, Any] = {"right": {"segments": []}, "left": {"segments": []}}
        for side, i, fp, fq in _seed_fractions():
            lo, hi = (fp, fq) if fp <= fq else (fq, fp)
            lo2, hi2 = lo + inset, hi - inset
            fp2, fq2 = (lo2, hi2) if fp <= fq else (hi2, lo2)
            jaws[side]["segments"].append([_edge_point(vf, i, fp2), _edge_point(vf, i, fq2)])
        return {"part": part, "jaws": jaws}
    raise GeometryError("jitter_seed_design: jitter too large for a convex stable part")


def build_jaws_for_part(
    part: dict[str, Any],
    rng: RngLike = None,
    *,
    accept: Callable[[dict[str, Any]], bool] | None = None,
    max_tries: int = 50,
    modules: int | None = None,
) -> dict[str, Any]:
    """A design with jaws on ``part`` following MECHANICS.md's rules (§1 steps 4-6, §2.5).

    Jaw R gets 1-3 modules on the right chain at theta_f (sin phi > 0, excluding e1), starting
    with the edge that ends at the top vertex; jaw L gets 1-3 modules on the left chain
    (sin phi < 0), starting with e_n (ending at P). The module on the top (bottom) edge reaches
    far along it so that its free end is the vertex that first touches the part at theta = 0,
    as in the seed; endpoints stay 2 % of the edge length off the vertices. Plates default and
    contacts are not declared (identified, §2.5).

    Parameters
    ----------
    part : the "part" section (e.g. from :func:`random_convex_part`).
    rng : seed or Generator.
    accept : predicate on the design; candidates are redrawn until it holds.
    max_tries : candidates drawn before giving up.
    modules : modules per jaw (capped by the chain length); default uniform in 1..3. Used by
        the scaling benchmark for module counts proportionate to n.

    Raises
    ------
    GeometryError
        The part has no usable right or left chain edge, or no candidate was accepted.
    """
    g = np.random.default_rng(rng)
    vf = _final(part)
    nv = len(vf)
    top = int(np.argmax(vf[:, 1]))
    right = list(range(top - 1, 0, -1))  # edges ending at the top vertex first, e1 excluded
    left = list(range(nv - 1, top - 1, -1))  # e_n (into P) first
    right = [i for i in right if vf[(i + 1) % nv, 1] - vf[i, 1] > 1e-6]
    left = [i for i in left if vf[(i + 1) % nv, 1] - vf[i, 1] < -1e-6]
    if not right or not left:
        raise GeometryError("part has no visible right or left chain edge at theta_f")
    for _ in range(max_tries):
        jaws: dict[str, Any] = {}
        for side, chain in (("right", right), ("left", left)):
            if modules is None:
                k = int(g.integers(1, min(3, len(chain)) + 1))
            else:
                k = max(1, min(int(modules), len(chain)))
            segs = []
            for j, i in enumerate(chain[:k]):
                if j == 0:
                    # first module: from near the lower (R) / upper (L) vertex, far along the edge
                    f0, f1 = float(g.uniform(0.02, 0.35)), float(g.uniform(0.6, 0.98))
                else:
                    f0 = float(g.uniform(0.02, 0.5))
                    f1 = float(g.uniform(f0 + 0.2, 1.0)) if f0 + 0.2 < 0.98 else 0.98
                    f1 = min(f1, 0.98)
                segs.append([_edge_point(vf, i, f0), _edge_point(vf, i, f1)])
            jaws[side] = {"segments": segs[::-1]}
        design = {"part": dict(part), "jaws": jaws}
        if accept is None or accept(design):
            return design
    raise GeometryError(f"build_jaws_for_part: no accepted design in {max_tries} tries")


def assert_jaw_close(actual: Any, desired: Any, tol: float = 1e-9) -> None:
    """Assert two jaws (``JawSpec``, ``Design`` = both jaws, or (m, 2, 2) arrays) are equal to tol mm.

    Compares the segment endpoints in order (labels R1, R2, ... / L1, ...) and, for JawSpec,
    the side; the error names the worst segment endpoint and its deviation.

    Raises
    ------
    AssertionError
        Different segment counts, sides, or an endpoint farther apart than ``tol`` (mm).
    """
    from core.mechanics.design import Design, JawSpec

    if isinstance(actual, Design) and isinstance(desired, Design):
        assert_jaw_close(actual.right, desired.right, tol)
        assert_jaw_close(actual.left, desired.left, tol)
        return
    prefix = "S"
    if isinstance(actual, JawSpec) and isinstance(desired, JawSpec):
        if actual.side != desired.side:
            raise AssertionError(f"jaw sides differ: {actual.side} != {desired.side}")
        prefix = "R" if actual.side == "right" else "L"
    a = np.asarray(getattr(actual, "segments", actual), dtype=np.float64).reshape(-1, 2, 2)
    b = np.asarray(getattr(desired, "segments", desired), dtype=np.float64).reshape(-1, 2, 2)
    if a.shape != b.shape:
        raise AssertionError(f"segment counts differ: {a.shape[0]} != {b.shape[0]}")
    if a.size == 0:
        return
    dev = np.hypot(*(a - b).transpose(2, 0, 1))  # (m, 2)
    k, e = np.unravel_index(int(np.argmax(dev)), dev.shape)
    if dev[k, e] > tol:
        raise AssertionError(
            f"endpoint {prefix}{k + 1}.{'pq'[e]} differs by {dev[k, e]:.3g} mm > {tol:g} mm: "
            f"{a[k, e].tolist()} vs {b[k, e].tolist()}"
        )
