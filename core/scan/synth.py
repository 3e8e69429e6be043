"""Synthetic scans of a jaw with a known truth (DESIGN.md §5, issue 4; STYLE.md §15).

:func:`synth_jaw` builds the solid of one jaw in any state - J(lambda) inside or outside the
class, plus per-face offsets (mm along the outward normal) and tilts (degrees about the
segment's midpoint) - and :func:`sample_scan` samples its surface like a scanner: Gaussian
noise along the surface normal, outliers (uniform and spikes), unseen faces, a support plane
under the end face y = 0 (which is then not visible), a random rigid pose and a unit scale.
The truth holds the vertices a perfect measurement would report (DESIGN.md §5 step 4: tip =
contact line ∩ the horizontal through it; a closed shared corner = the two contact lines).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from scipy.spatial.transform import Rotation
from shapely.geometry import Polygon

from core.scan.fitting import LineFit, intersect_lines
from core.scan.formats import SCAN_FORMATS, WriteKind, write_mesh, write_scan
from core.scan.nominal import NominalJaw, endpoint_label, profile_polygon
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Points2D, Points3D

__all__ = [
    "SAMPLE_FORMATS",
    "SampleOptions",
    "SynthJaw",
    "jaw_mesh",
    "sample_scan",
    "synth_jaw",
    "write_sample",
]


@dataclass(frozen=True, slots=True)
class SynthJaw:
    """A jaw solid with its truth: profile ``polygon`` (k, 2) W mm, edge ``labels``,
    true ``segments`` (m, 2, 2), ``vertices`` {label: (2,)} by the measurement rule,
    ``lambdas`` {tip label: lambda_i mm}, the state ``lam`` and the face perturbations."""

    nominal: NominalJaw
    lam: float
    segments: Array
    polygon: Points2D
    labels: tuple[str, ...]
    vertices: dict[str, Array]
    lambdas: dict[str, float]
    offsets: dict[str, tuple[float, float]]

    def truth(self) -> dict[str, Any]:
        """JSON-able truth (W, mm)."""
        return {
            "side": self.nominal.side,
            "lambda": self.lam,
            "segments": self.segments.tolist(),
            "vertices": {k: v.tolist() for k, v in self.vertices.items()},
            "lambda_i": dict(self.lambdas),
            "face_offsets": {
                k: {"offset_mm": o, "tilt_deg": t} for k, (o, t) in self.offsets.items()
            },
            "polygon": self.polygon.tolist(),
        }


def _line_of(p: Array, q: Array) -> LineFit:
    d = q - p
    e = d / np.hypot(d[0], d[1])
    if e[0] < 0 or (e[0] == 0 and e[1] < 0):
        e = -e
    c = 0.5 * (p + q)
    half = float(np.hypot(d[0], d[1])) / 2
    return LineFit(
        centroid=c,
        direction=e,
        normal=np.array([-e[1], e[0]]),
        n_points=1000,
        rms=0.0,
        t_min=-half,
        t_max=half,
        spread=half / np.sqrt(3),
        peak=0.0,
    )


def synth_jaw(
    nominal: NominalJaw,
    lam: float,
    offsets: dict[str, tuple[float, float]] | None = None,
    tol: Tolerances = DEFAULT_TOL,
) -> SynthJaw:
    """The solid of J(lam) with contact-face ``offsets`` {"R1": (offset mm, tilt deg)}.

    An offset moves the face along its outward normal (+ = more material); a tilt turns it
    about its midpoint (counter-clockwise in W). The horizontals keep their heights, so each
    perturbed endpoint slides along its horizontal.
    """
    offs = dict(offsets or {})
    segs = nominal.state(lam).copy()
    labels = nominal.labels()
    for k, lab in enumerate(labels):
        if lab not in offs:
            continue
        off, tilt = offs[lab]
        p, q = segs[k]
        n = nominal.outward_normal(k)
        mid = 0.5 * (p + q) + off * n
        e = nominal.direction(k)
        e = np.array([[np.cos(np.radians(tilt)), -np.sin(np.radians(tilt))],
                      [np.sin(np.radians(tilt)), np.cos(np.radians(tilt))]]) @ e  # fmt: skip
        for end, w in ((0, p), (1, q)):
            t = (w[1] - mid[1]) / e[1]
            segs[k, end] = mid + t * e
    poly = profile_polygon(segs, nominal.plate, nominal.side)
    lines = [_line_of(segs[k, 0], segs[k, 1]) for k in range(nominal.m)]
    shared = {a: b for a, b in nominal.shared_corners(tol)} | {
        b: a for a, b in nominal.shared_corners(tol)
    }
    verts: dict[str, Array] = {}
    lambdas: dict[str, float] = {}
    for k in range(nominal.m):
        for end in (0, 1):
            lab = endpoint_label(nominal.side, k, end)
            w = segs[k, end]
            if (k, end) in shared:
                k2, e2 = shared[(k, end)]
                if np.hypot(*(segs[k2, e2] - w)) <= tol.tol_on_edge:
                    x = intersect_lines(lines[k], lines[k2])
                    w = w if x is None else x
            verts[lab] = np.asarray(w, dtype=np.float64)
            if not nominal.fixed[k, end]:
                into = nominal.direction(k) * (1.0 if end == 0 else -1.0)
                lambdas[lab] = float((w - nominal.segments[k, end]) @ into)
    return SynthJaw(
        nominal=nominal,
        lam=float(lam),
        segments=segs,
        polygon=poly,
        labels=_edge_labels(poly, nominal, segs),
        vertices=verts,
        lambdas=lambdas,
        offsets=offs,
    )


def _edge_labels(poly: Points2D, nominal: NominalJaw, segs: Array) -> tuple[str, ...]:
    pl, out = nominal.plate, []
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        mid = 0.5 * (a + b)
        lab = "other"
        for k, seg_lab in enumerate(nominal.labels()):
            p, q = segs[k]
            d = q - p
            cr = abs(d[0] * (mid[1] - p[1]) - d[1] * (mid[0] - p[0])) / np.hypot(*d)
            if cr < 1e-6 and abs(b[1] - a[1]) > 1e-9:
                lab = seg_lab
        if lab == "other":
            if abs(a[0] - b[0]) < 1e-9:
                lab = "D1" if abs(a[0] - nominal.x_back) < 1e-6 else "front"
            elif abs(a[1] - b[1]) < 1e-9:
                lab = (
                    "D2"
                    if abs(a[1] - pl.z_lo) < 1e-6
                    else "top"
                    if abs(a[1] - pl.z_hi) < 1e-6
                    else "horizontal"
                )
        out.append(lab)
    return tuple(out)


@dataclass(frozen=True, slots=True)
class SampleOptions:
    """How to sample a synthetic scan.

    n_points : surface points (before outliers and support plane). sigma : mm, noise along
    the normal. outlier_fraction : of n_points (half uniform in the box, half spikes 0.5-3 mm
    off the surface). unseen : edge labels not sampled (``R1``, ``D1``, ``front``,
    ``horizontal``, ...) and/or ``end0``/``end1`` (end faces y = 0 / y = D).
    support_plane : a plane under y = 0 (the end face y = 0 is then unseen).
    pose : random rigid pose (else W). scale : unit factor (0.001 = metres).
    """

    n_points: int = 50_000
    sigma: float = 0.02
    outlier_fraction: float = 0.0
    unseen: tuple[str, ...] = ()
    support_plane: bool = False
    pose: bool = True
    scale: float = 1.0
    extra: dict[str, Any] = field(default_factory=dict)


def sample_scan(
    jaw: SynthJaw,
    options: SampleOptions | None = None,
    rng: np.random.Generator | int | None = None,
) -> tuple[Points3D, dict[str, Any]]:
    """Sample (n, 3) scan points of ``jaw`` and return them with the truth dict."""
    opt = options or SampleOptions()
    gen = np.random.default_rng(rng)
    poly, labels, depth = jaw.polygon, jaw.labels, jaw.nominal.plate.depth
    unseen = set(opt.unseen) | ({"end0"} if opt.support_plane else set())
    edges = [(poly[i], poly[(i + 1) % len(poly)], labels[i]) for i in range(len(poly))]
    lens = np.array([np.hypot(*(b - a)) for a, b, _ in edges])
    area = float(Polygon(poly).area)
    w_side = np.where([lab not in unseen for *_, lab in edges], lens * depth, 0.0)
    w_caps = np.array([0.0 if "end0" in unseen else area, 0.0 if "end1" in unseen else area])
    weights = np.r_[w_side, w_caps]
    counts = gen.multinomial(opt.n_points, weights / weights.sum())
    pts, nrm = [], []
    for (a, b, _), c in zip(edges, counts[: len(edges)], strict=True):
        if c == 0:
            continue
        t = gen.random(c)[:, None]
        xz = a + t * (b - a)
        y = gen.random(c) * depth
        d = (b - a) / np.hypot(*(b - a))
        n2 = np.array([d[1], -d[0]])  # CCW polygon: outward = direction rotated -90°
        pts.append(np.c_[xz[:, 0], y, xz[:, 1]])
        nrm.append(np.tile([n2[0], 0.0, n2[1]], (c, 1)))
    shp = Polygon(poly)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    for cap, c in enumerate(counts[len(edges) :]):
        xz = _in_polygon(shp, lo, hi, int(c), gen)
        y = np.full(len(xz), 0.0 if cap == 0 else depth)
        pts.append(np.c_[xz[:, 0], y, xz[:, 1]])
        nrm.append(np.tile([0.0, -1.0 if cap == 0 else 1.0, 0.0], (len(xz), 1)))
    P = np.vstack(pts)
    N = np.vstack(nrm)
    P = P + N * gen.normal(0.0, opt.sigma, (len(P), 1))
    extra = []
    if opt.support_plane:
        m = 15.0
        k = int(opt.n_points * 0.3)
        xz = gen.uniform(lo - m, hi + m, (k, 2))
        xz = xz[~shapely.contains_xy(shp, xz[:, 0], xz[:, 1])]
        extra.append(np.c_[xz[:, 0], gen.normal(0.0, opt.sigma, len(xz)), xz[:, 1]])
    n_out = round(opt.outlier_fraction * opt.n_points)
    if n_out:
        box_lo = np.r_[lo[0] - 5, -5.0, lo[1] - 5]
        box_hi = np.r_[hi[0] + 5, depth + 5, hi[1] + 5]
        u = gen.uniform(box_lo, box_hi, (n_out // 2, 3))
        idx = gen.integers(0, len(P), n_out - n_out // 2)
        spikes = P[idx] + N[idx] * gen.uniform(0.5, 3.0, (len(idx), 1)) * gen.choice(
            [-1.0, 1.0], (len(idx), 1)
        )
        extra += [u, spikes]
    W = np.vstack([P, *extra]) if extra else P
    W = W[gen.permutation(len(W))]
    if opt.pose:
        R = Rotation.random(random_state=gen).as_matrix()
        t = gen.uniform(-100.0, 100.0, 3)
    else:
        R, t = np.eye(3), np.zeros(3)
    scan = (W @ R.T + t) * opt.scale
    truth = jaw.truth() | {
        "format": "jawqc.scan-truth/1",
        "n_points": len(scan),
        "sigma": opt.sigma,
        "outlier_fraction": opt.outlier_fraction,
        "unseen": sorted(unseen),
        "support_plane": opt.support_plane,
        "scale": opt.scale,
        "pose": {"R": R.tolist(), "t": t.tolist(), "maps": "scan = scale * (R w + t), w in W"},
    }
    return scan, truth


def _in_polygon(shp: Polygon, lo: Array, hi: Array, n: int, gen: np.random.Generator) -> Points2D:
    out: list[Points2D] = [np.zeros((0, 2))]
    got = 0
    frac = max(shp.area / float(np.prod(hi - lo)), 0.05)
    while got < n:
        xz = gen.uniform(lo, hi, (int((n - got) / frac * 1.2) + 16, 2))
        xz = xz[shapely.contains_xy(shp, xz[:, 0], xz[:, 1])]
        out.append(xz)
        got += len(xz)
    return np.vstack(out)[:n]


def jaw_mesh(jaw: SynthJaw, pose: tuple[Array, Array] | None = None) -> tuple[Points3D, Array]:
    """Triangle mesh (vertices (v, 3), triangles (f, 3)) of the extruded jaw solid (CAD-like)."""
    poly, depth = jaw.polygon, jaw.nominal.plate.depth
    k = len(poly)
    verts = np.vstack(
        [
            np.c_[poly[:, 0], np.zeros(k), poly[:, 1]],
            np.c_[poly[:, 0], np.full(k, depth), poly[:, 1]],
        ]
    )
    tris: list[list[int]] = []
    index = {(round(x, 9), round(z, 9)): i for i, (x, z) in enumerate(poly)}
    for tri in shapely.constrained_delaunay_triangles(Polygon(poly)).geoms:
        ids = [index[(round(x, 9), round(z, 9))] for x, z in np.asarray(tri.exterior.coords)[:3]]
        a, b, c = (poly[i] for i in ids)
        ccw = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0
        i0, i1, i2 = ids if ccw else ids[::-1]
        # (x, z) CCW seen from -y... outward of the y = 0 cap is -y: x × z = -y, so CCW is outward.
        tris.append([i0, i1, i2])
        tris.append([i0 + k, i2 + k, i1 + k])
    for i in range(k):
        j = (i + 1) % k
        tris.append([i, j, j + k])
        tris.append([i, j + k, i + k])
    V = verts
    if pose is not None:
        R, t = pose
        V = verts @ np.asarray(R).T + np.asarray(t)
    return V, np.asarray(tris, dtype=np.int64)


def _sample_formats() -> dict[str, tuple[str, WriteKind]]:
    """``jawqc sample --formats`` variants, derived from the registry: each format's writer
    kinds (:attr:`~core.scan.formats.ScanFormat.writes`); the first is named after the format
    and written as ``<name><ext>``, the others ``<format>-<kind>`` as ``<name>.<kind><ext>``
    (``ply-ascii`` -> ``.ascii.ply``, ``ply-mesh`` -> ``.mesh.ply``)."""
    out: dict[str, tuple[str, WriteKind]] = {}
    for f in SCAN_FORMATS:
        ext = f.extensions[0]
        for i, kind in enumerate(f.writes):
            out[f.name if i == 0 else f"{f.name}-{kind}"] = (
                ext if i == 0 else f".{kind}{ext}",
                kind,
            )
    return out


#: sample format variant -> (file suffix, writer kind); derived from ``SCAN_FORMATS``
SAMPLE_FORMATS: dict[str, tuple[str, WriteKind]] = _sample_formats()


def write_sample(
    jaw: SynthJaw,
    points: Points3D,
    truth: dict[str, Any],
    out_dir: Any,
    name: str,
    formats: tuple[str, ...],
) -> list[Any]:
    """Write ``points`` in the point formats and the (noise-free, posed) solid in the mesh
    formats of ``formats`` (``SAMPLE_FORMATS``) plus ``<name>.truth.json``; returns the paths."""
    import json
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths: list[Any] = []
    pose = truth["pose"]
    scale = float(truth.get("scale", 1.0))
    for f in formats:
        if f not in SAMPLE_FORMATS:
            raise ValueError(f"unknown sample format {f!r} (known: {', '.join(SAMPLE_FORMATS)})")
        suffix, kind = SAMPLE_FORMATS[f]
        p = out / f"{name}{suffix}"
        if kind == "mesh":
            V, T = jaw_mesh(jaw, (np.asarray(pose["R"]), np.asarray(pose["t"])))
            write_mesh(V * scale, T, p)
        else:
            write_scan(points, p, ascii=kind == "ascii")
        paths.append(p)
    tp = out / f"{name}.truth.json"
    tp.write_text(json.dumps(truth | {"files": [p.name for p in paths]}, indent=1) + "\n")
    paths.append(tp)
    return paths
