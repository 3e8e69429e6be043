"""A virtual structured-light scanner for scenes with a jaw in them (issue 12; DESIGN.md §5).

Where :func:`core.scan.synth.sample_scan` samples the jaw's faces directly, :func:`scan_scene`
builds what a QC station actually sees and scans it the way a fringe-projection scanner does:

* **scene** (table frame T: table top z = 0, z up, mm): the jaw of a :class:`~core.scan.synth.SynthJaw`
  placed in a *setup* - standing on its end face y = 0 (``end``), on its bottom face D2
  (``bottom``, the table then replaces D2), lying on its back face D1 (``back``) or floating
  (``free``) - plus optional objects: a ``table`` (support plate), a ``vise`` (two jaws clamping
  the end faces), a toe ``clamp`` (a bar over the plate, 25 mm past D1, on a stud; an edge clamp
  at the end face when the jaw lies on D1) and ``clutter`` (a block and a cylinder beside it);
* **views**: a pinhole camera and a projector ``baseline`` mm beside it, both aimed at the jaw.
  A pixel gives a point only where the camera ray hits the scene *and* the projector sees that
  point (projector occlusion, ray cast back from the projector), both at less than
  ``max_incidence_deg`` to the surface normal (grazing dropout, with a probability rising from
  ``dropout_start_deg``);
* **errors**: Gaussian noise along the camera ray (``sigma / sqrt(cos incidence)``), mixed pixels at
  depth edges (a pixel beside a depth jump of more than ``edge_jump`` mm is, with probability
  ``mixed_pixel_fraction``, a blend of the two depths: a point in the air between surfaces),
  and per view a rigid registration error (``registration_error`` mm, 1 sigma, translation and
  rotation at the jaw's radius) when the views are merged.

Randomness comes only from the injected ``rng``. Ray casting is Open3D's
``o3d.t.geometry.RaycastingScene`` (float32 inside; hit points are rebuilt in float64 from the
ray parameter). The truth returned with the points is the jaw's (``SynthJaw.truth``: vertices,
λ per segment) plus the pose W -> scan, the setup, the views and their registration errors,
and a per-point label of what was hit (``R1``, ``D1``, ``end0``, ``table``, ``vise``, ...).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from core.scan.synth import SynthJaw, jaw_mesh
from core.typed import Array, Points3D

#: (f, 3) triangle vertex indices
Tris = NDArray[Any]

__all__ = [
    "DEFAULT_VIEWS",
    "OBJECTS",
    "SETUPS",
    "VIEWS",
    "SceneOptions",
    "SceneScan",
    "jaw_to_table",
    "scan_scene",
]

#: how the jaw is put down: on its end face y = 0, on D2, on D1, or held in the air
SETUPS = ("end", "bottom", "back", "free")
#: scene objects besides the jaw
OBJECTS = ("table", "vise", "clamp", "clutter")
#: named viewpoints, relative to the jaw (W frame directions, lifted by the elevation)
VIEWS = ("front", "back", "above", "end0", "end1", "front-left", "front-right")
#: the views taken when none are given, per setup
DEFAULT_VIEWS: dict[str, tuple[str, ...]] = {
    "end": ("front-left", "front-right", "back"),
    "bottom": ("front-left", "front-right", "back"),
    "back": ("front-left", "front-right"),
    "free": ("front-left", "front-right", "back"),
}


@dataclass(frozen=True, slots=True)
class SceneOptions:
    """How the scene is built and scanned (mm, degrees).

    setup : one of :data:`SETUPS`. objects : subset of :data:`OBJECTS`. views : names of
    :data:`VIEWS` or ``(azimuth_deg, elevation_deg)`` pairs in the table frame (azimuth from
    T x toward T y); empty: :data:`DEFAULT_VIEWS` of the setup (what an operator takes to see
    every face the setup leaves visible). pixels : camera image width (height = 3/4 of it); the field of view
    covers the jaw with ``fov_margin``. distance : camera to jaw centre. elevation_deg : lift
    of the named views above the table plane. baseline : camera-projector distance (along
    the image x axis). sigma : noise along the ray (1 sigma at normal incidence).
    registration_error : per-view rigid merge error (1 sigma). pose : random rigid pose of
    the scanner frame (else the table frame T). yaw : random rotation of the setup about T z.
    """

    setup: str = "end"
    objects: tuple[str, ...] = ("table",)
    views: tuple[str | tuple[float, float], ...] = ()
    pixels: int = 320
    fov_margin: float = 1.25
    distance: float = 350.0
    elevation_deg: float = 30.0
    baseline: float = 80.0
    sigma: float = 0.02
    registration_error: float = 0.005
    max_incidence_deg: float = 80.0
    dropout_start_deg: float = 65.0
    mixed_pixel_fraction: float = 0.5
    edge_jump: float = 2.0
    pose: bool = True
    yaw: bool = True
    table_size: float = 400.0
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class SceneScan:
    """A scanned scene: ``points`` (n, 3) mm in the scanner frame, ``labels`` (n,) int
    indices into ``names`` (what each point's camera ray hit), and the ``truth`` dict."""

    points: Points3D
    labels: np.ndarray
    names: tuple[str, ...]
    truth: dict[str, Any]

    def count(self, name: str) -> int:
        """Points whose ray hit ``name`` (a face label of the jaw or an object)."""
        if name not in self.names:
            return 0
        return int(np.count_nonzero(self.labels == self.names.index(name)))


# --------------------------------------------------------------------------- geometry


def _box(lo: Array, hi: Array) -> tuple[Points3D, Tris]:
    """Axis-aligned box mesh (8 vertices, 12 outward triangles)."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array(
        [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
         [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], dtype=np.float64
    )  # fmt: skip
    t = np.array(
        [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
         [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]], dtype=np.int64
    )  # fmt: skip
    return v, t


def _cylinder(c: Array, r: float, h: float, k: int = 24) -> tuple[Points3D, Tris]:
    """Closed vertical cylinder mesh, base centre ``c``, radius r, height h."""
    a = np.linspace(0.0, 2 * np.pi, k, endpoint=False)
    ring = np.c_[c[0] + r * np.cos(a), c[1] + r * np.sin(a)]
    v = np.vstack([np.c_[ring, np.full(k, c[2])], np.c_[ring, np.full(k, c[2] + h)],
                   [[c[0], c[1], c[2]], [c[0], c[1], c[2] + h]]])  # fmt: skip
    tris = []
    for i in range(k):
        j = (i + 1) % k
        tris += [[i, j, j + k], [i, j + k, i + k], [2 * k, j, i], [2 * k + 1, i + k, j + k]]
    return v, np.asarray(tris, dtype=np.int64)


def _rigid(R: Array, t: Array, v: Points3D) -> Points3D:
    return np.asarray(v @ R.T + t, dtype=np.float64)


def jaw_to_table(jaw: SynthJaw, setup: str, yaw_rad: float = 0.0) -> tuple[Array, Array]:
    """Rigid map W -> T (R, t) that puts the jaw down in ``setup`` (table top z = 0).

    ``end``: the end face y = 0 on the table (W y up); ``bottom``: D2 (z = z_lo) on the table
    (W z up); ``back``: D1 on the table (W ±x up, the plate back down); ``free``: as
    ``bottom`` but lifted 30 mm (nothing under it). Then turned by ``yaw_rad`` about T z and
    centred on the T z axis.
    """
    if setup not in SETUPS:
        raise ValueError(f"unknown setup {setup!r} (known: {', '.join(SETUPS)})")
    s = jaw.nominal.sign
    if setup == "end":  # x -> x, y -> z, z -> -y
        R0 = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    elif setup == "back":  # outward D1 normal (s x) -> -z
        R0 = np.array([[0.0, 0, s], [0, 1, 0], [-s, 0, 0]])
    else:
        R0 = np.eye(3)
    c, sn = np.cos(yaw_rad), np.sin(yaw_rad)
    Rz = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1.0]])
    R = Rz @ R0
    V, _ = jaw_mesh(jaw)
    p = V @ R.T
    lo, hi = p.min(axis=0), p.max(axis=0)
    lift = 30.0 if setup == "free" else 0.0
    t = np.array([-0.5 * (lo[0] + hi[0]), -0.5 * (lo[1] + hi[1]), lift - lo[2]])
    return R, t


def _jaw_face_labels(jaw: SynthJaw, n_tris: int) -> list[str]:
    """Label of each jaw_mesh triangle: caps (end0 / end1 alternating), then 2 per edge."""
    k = len(jaw.polygon)
    n_cap = n_tris - 2 * k
    out = ["end0" if i % 2 == 0 else "end1" for i in range(n_cap)]
    for i in range(k):
        out += [jaw.labels[i]] * 2
    return out


def _objects(
    jaw: SynthJaw, setup: str, objects: tuple[str, ...], R: Array, t: Array, size: float,
    gen: np.random.Generator,
) -> list[tuple[str, Points3D, Tris]]:  # fmt: skip
    """Meshes (name, vertices T, triangles) of the scene objects around the placed jaw."""
    for o in objects:
        if o not in OBJECTS:
            raise ValueError(f"unknown scene object {o!r} (known: {', '.join(OBJECTS)})")
    nom, pl = jaw.nominal, jaw.nominal.plate
    s, xb, xf, D = nom.sign, nom.x_back, pl.x_front, pl.depth
    V, _ = jaw_mesh(jaw)
    pT = _rigid(R, t, V)
    lo, hi = pT.min(axis=0), pT.max(axis=0)
    out: list[tuple[str, Points3D, Tris]] = []
    if "table" in objects:
        h = size / 2
        out.append(("table", *_box(np.array([-h, -h, -25.0]), np.array([h, h, 0.0]))))
    if "vise" in objects:
        if setup == "end":
            raise ValueError("a vise clamps the end faces: use the setup bottom or back")
        # two jaws of 160 x 30 x 45 mm pressing the end faces y = 0 and y = D (W)
        for y0, y1 in ((-30.0, 0.0), (D, D + 30.0)):
            a = np.array([min(xf, xb) - 80.0, y0, pl.z_lo - 1.0])
            b = np.array([max(xf, xb) + 80.0, y1, pl.z_lo + 45.0])
            if setup == "back":  # W x is vertical: the vise jaws rise 45 mm from D1
                zc = 0.5 * (pl.z_lo + pl.z_hi)
                xs = sorted((xb + s * 1.0, xb - s * 45.0))
                a = np.array([xs[0], y0, zc - 80.0])
                b = np.array([xs[1], y1, zc + 80.0])
            v, tr = _box(a, b)
            vT = _rigid(R, t, v)
            vT[:, 2] = np.maximum(vT[:, 2], 0.0)
            out.append(("vise", vT, tr))
    if "clamp" in objects:
        if setup in ("end", "bottom"):
            # toe clamp: a bar over the plate reaching 25 mm past D1, on a stud to the table
            xa, xo = (xf + 1.0, xb + 35.0) if s > 0 else (xb - 35.0, xf - 1.0)
            if setup == "bottom":
                bar = _box(np.array([xa, 4.0, pl.z_hi]), np.array([xo, D - 4.0, pl.z_hi + 8.0]))
            else:
                zc = 0.5 * (pl.z_lo + pl.z_hi)
                bar = _box(np.array([xa, D, zc - 8.0]), np.array([xo, D + 8.0, zc + 8.0]))
            v = _rigid(R, t, bar[0])
            out.append(("clamp", v, bar[1]))
            x_stud = xb + s * 28.0
            zc = 0.5 * (pl.z_lo + pl.z_hi)
            foot = _rigid(R, t, np.array([[x_stud, 0.5 * D, pl.z_hi], [x_stud, D, zc]]))
            cxy = foot[0, :2] if setup == "bottom" else foot[1, :2]
            top = float(v[:, 2].min())
            out.append(("clamp", *_cylinder(np.array([cxy[0], cxy[1], 0.0]), 5.0, top)))
        else:
            # edge clamp pushing the end face y = 0 at the table
            zc = 0.5 * (pl.z_lo + pl.z_hi)
            v, tr = _box(
                np.array([xb - 15.0, -14.0, zc - 15.0]), np.array([xb + 15.0, 0.0, zc + 15.0])
            )
            vT = _rigid(R, t, v)
            vT[:, 2] = np.clip(vT[:, 2], 0.0, 12.0)
            out.append(("clamp", vT, tr))
    if "clutter" in objects:
        ang = gen.uniform(0, 2 * np.pi)
        r = 0.5 * float(np.hypot(*(hi - lo)[:2])) + 45.0
        c = np.array([r * np.cos(ang), r * np.sin(ang)])
        w = gen.uniform(20.0, 40.0, 3)
        out.append(("clutter", *_box(np.r_[c - w[:2] / 2, 0.0], np.r_[c + w[:2] / 2, w[2]])))
        c2 = -c * gen.uniform(0.9, 1.1)
        out.append(
            ("clutter", *_cylinder(np.r_[c2, 0.0], gen.uniform(8.0, 15.0), gen.uniform(20.0, 50.0)))
        )
    return out


# --------------------------------------------------------------------------- scanning


def _view_dirs(
    views: tuple[str | tuple[float, float], ...], jaw: SynthJaw, R: Array, elev: float
) -> list[tuple[str, Array]]:
    """Unit directions (T) from the jaw centre toward each camera.

    ``front`` looks at the contact faces (from the side the part is on, W -sign x), ``back``
    at D1, ``end0`` / ``end1`` at the end faces; each is laid horizontal in T and lifted by
    ``elev``. ``front-left`` / ``front-right`` are ``front`` turned by ±45° about the table
    normal (when the front faces up, tilted 45° from the vertical toward W ±z); ``above``
    looks down. A W direction that is vertical in the setup (``end0`` of a
    jaw standing on it) is refused.
    """
    s = jaw.nominal.sign
    w_dirs = {
        "front": np.array([-s, 0.0, 0.0]),
        "back": np.array([s, 0.0, 0.0]),
        "end0": np.array([0.0, -1.0, 0.0]),
        "end1": np.array([0.0, 1.0, 0.0]),
    }
    turn = {"front-left": 45.0, "front-right": -45.0}
    out: list[tuple[str, Array]] = []
    for v in views:
        if isinstance(v, str):
            name = v
            if v == "above":
                d = np.array([0.05, 0.02, 1.0])
            elif v in w_dirs or v in turn:
                base = R @ w_dirs["front" if v in turn else v]
                h = float(np.hypot(base[0], base[1]))
                if h < 1e-6:
                    if base[2] < 0:
                        raise ValueError(f"view {v!r} would look from under the table here")
                    d = np.array([0.05, 0.02, 1.0])
                    if v in turn:  # the front faces up: tilt 45° toward W ±z instead
                        side = R @ np.array([0.0, 0.0, 1.0 if turn[v] > 0 else -1.0])
                        d = side / max(float(np.hypot(side[0], side[1])), 1e-9)
                        d = np.array([d[0], d[1], 1.0])
                else:
                    az = np.arctan2(base[1], base[0]) + np.radians(turn.get(v, 0.0))
                    el = np.radians(elev)
                    d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
            else:
                raise ValueError(f"unknown view {v!r} (known: {', '.join(VIEWS)} or AZ:EL)")
        else:
            az, el = np.radians(float(v[0])), np.radians(float(v[1]))
            d = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
            name = f"{float(v[0]):g}:{float(v[1]):g}"
        out.append((name, d / np.linalg.norm(d)))
    return out


def _camera(eye: Array, target: Array) -> tuple[Array, Array, Array]:
    """Forward, right, up unit vectors of a camera at ``eye`` looking at ``target``."""
    f = target - eye
    f /= np.linalg.norm(f)
    up0 = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    r = np.cross(f, up0)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    return f, r, u


def _cast(scene: Any, o: Array, d: Array) -> tuple[Array, Array, Array, Array]:
    """t_hit, geometry id, primitive id, primitive normal (float64) per ray."""
    import open3d as o3d

    rays = o3d.core.Tensor.from_numpy(np.ascontiguousarray(np.c_[o, d], dtype=np.float32))
    ans = scene.cast_rays(rays)
    t = ans["t_hit"].numpy().astype(np.float64)
    g = ans["geometry_ids"].numpy().astype(np.int64)
    p = ans["primitive_ids"].numpy().astype(np.int64)
    n = ans["primitive_normals"].numpy().astype(np.float64)
    return t, g, p, n


def scan_scene(
    jaw: SynthJaw,
    options: SceneOptions | None = None,
    rng: np.random.Generator | int | None = None,
) -> SceneScan:
    """Scan ``jaw`` in a scene (module docstring); returns points in the scanner frame + truth.

    The truth's ``pose`` maps W to the scanner frame (``scan = R w + t``), as the truth files
    of :func:`core.scan.synth.sample_scan` do; ``scanner`` records the set-up, the views (eye,
    registration error applied) and the counts per hit label.
    """
    import open3d as o3d

    opt = options or SceneOptions()
    gen = np.random.default_rng(rng)
    yaw = float(gen.uniform(0.0, 2 * np.pi)) if opt.yaw else 0.0
    R, t = jaw_to_table(jaw, opt.setup, yaw)
    Vj, Tj = jaw_mesh(jaw, (R, t))
    meshes: list[tuple[str, Points3D, Array, list[str]]] = [
        ("jaw", Vj, Tj, _jaw_face_labels(jaw, len(Tj)))
    ]
    for name, v, tr in _objects(jaw, opt.setup, tuple(opt.objects), R, t, opt.table_size, gen):
        meshes.append((name, v, tr, [name] * len(tr)))
    names: list[str] = []
    tri_label: list[np.ndarray] = []
    tri_normals: list[np.ndarray] = []
    scene = o3d.t.geometry.RaycastingScene()
    for _, v, tr, labs in meshes:
        scene.add_triangles(
            o3d.core.Tensor.from_numpy(np.ascontiguousarray(v, dtype=np.float32)),
            o3d.core.Tensor.from_numpy(np.ascontiguousarray(tr, dtype=np.uint32)),
        )
        ids = []
        for face in labs:
            if face not in names:
                names.append(face)
            ids.append(names.index(face))
        tri_label.append(np.asarray(ids, dtype=np.int64))
        nn = np.cross(v[tr[:, 1]] - v[tr[:, 0]], v[tr[:, 2]] - v[tr[:, 0]])
        tri_normals.append(nn / np.maximum(np.linalg.norm(nn, axis=1, keepdims=True), 1e-300))
    centre = Vj.mean(axis=0)
    radius = float(np.max(np.linalg.norm(Vj - centre, axis=1)))
    W = int(opt.pixels)
    H = max(2, (3 * W) // 4)
    half = np.arctan(opt.fov_margin * radius / opt.distance)
    ax = np.tan(half) * ((np.arange(W) + 0.5) / W * 2 - 1)
    ay = np.tan(half) * (H / W) * ((np.arange(H) + 0.5) / H * 2 - 1)
    gx, gy = np.meshgrid(ax, -ay)
    cos_max = np.cos(np.radians(opt.max_incidence_deg))
    cos_start = np.cos(np.radians(opt.dropout_start_deg))
    all_pts, all_lab, views_doc = [], [], []
    views = tuple(opt.views) or DEFAULT_VIEWS[opt.setup]
    for vname, vd in _view_dirs(views, jaw, R, opt.elevation_deg):
        eye = centre + opt.distance * vd
        f, r, u = _camera(eye, centre)
        d = f[None, :] + gx.reshape(-1, 1) * r + gy.reshape(-1, 1) * u
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        o = np.broadcast_to(eye, d.shape)
        th, gid, pid, _ = _cast(scene, o, d)
        hit = np.isfinite(th)
        th = np.where(hit, th, 0.0)
        p = eye + th[:, None] * d
        nrm = np.zeros_like(p)
        lab = np.full(len(p), -1, dtype=np.int64)
        for gi in range(len(meshes)):
            m = hit & (gid == gi)
            nrm[m] = tri_normals[gi][pid[m]]
            lab[m] = tri_label[gi][pid[m]]
        cos_c = np.abs(np.einsum("ij,ij->i", nrm, d))
        # projector: beside the camera along the image x axis, aimed at the jaw centre
        proj = eye + opt.baseline * r
        to_p = p - proj
        dist_p = np.linalg.norm(to_p, axis=1)
        dp = to_p / np.maximum(dist_p, 1e-12)[:, None]
        ok = hit.copy()
        idx = np.flatnonzero(ok)
        tp, _, _, _ = _cast(scene, np.broadcast_to(proj, (len(idx), 3)), dp[idx])
        lit = tp >= dist_p[idx] - (0.05 + 1e-4 * dist_p[idx])
        ok[idx[~lit]] = False
        cos_p = np.abs(np.einsum("ij,ij->i", nrm, dp))
        cmin = np.minimum(cos_c, cos_p)
        # grazing dropout: certain beyond max_incidence, linear in cos from dropout_start
        keep_p = np.clip((cmin - cos_max) / max(cos_start - cos_max, 1e-9), 0.0, 1.0)
        ok &= gen.random(len(p)) < keep_p
        # mixed pixels: beside a depth jump, a blend of the two depths (in the air)
        img = th.reshape(H, W)
        seen = hit.reshape(H, W)
        mixed = np.zeros((H, W), dtype=bool)
        tnew = img.copy()
        for sh in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            nb = np.roll(img, sh, axis=(0, 1))
            jump = seen & np.roll(seen, sh, axis=(0, 1)) & (np.abs(nb - img) > opt.edge_jump)
            jump &= ~mixed
            pick = jump & (gen.random((H, W)) < opt.mixed_pixel_fraction / 4)
            w = gen.uniform(0.2, 0.8, (H, W))
            tnew = np.where(pick, (1 - w) * img + w * nb, tnew)
            mixed |= pick
        mixed = mixed.reshape(-1) & hit
        ok |= mixed & hit
        tt = tnew.reshape(-1)
        noise = gen.normal(0.0, 1.0, len(p)) * opt.sigma / np.sqrt(np.maximum(cos_c, 0.05))
        pts = eye + (tt + noise)[:, None] * d
        pts, lab = pts[ok], lab[ok]
        lab = np.where(mixed[ok], -2, lab)
        # per-view registration error: a small rigid motion about the jaw centre
        e_t = gen.normal(0.0, opt.registration_error, 3)
        e_r = gen.normal(0.0, opt.registration_error / max(radius, 1e-9), 3)
        Re = Rotation.from_rotvec(e_r).as_matrix()
        pts = (pts - centre) @ Re.T + centre + e_t
        all_pts.append(pts)
        all_lab.append(lab)
        views_doc.append(
            {
                "name": vname,
                "eye": eye.tolist(),
                "projector": proj.tolist(),
                "registration": {"rotvec_rad": e_r.tolist(), "translation_mm": e_t.tolist()},
                "points": len(pts),
            }
        )
    P = np.vstack(all_pts) if all_pts else np.zeros((0, 3))
    L = np.concatenate(all_lab) if all_lab else np.zeros(0, dtype=np.int64)
    names_all = (*names, "mixed")
    L = np.where(L == -2, len(names), L)
    if opt.pose:
        Rs = Rotation.random(random_state=gen).as_matrix()
        ts = gen.uniform(-200.0, 200.0, 3)
    else:
        Rs, ts = np.eye(3), np.zeros(3)
    P = P @ Rs.T + ts
    R_total, t_total = Rs @ R, Rs @ t + ts
    counts = {n: int(np.count_nonzero(i == L)) for i, n in enumerate(names_all)}
    truth = jaw.truth() | {
        "format": "jawqc.scan-truth/1",
        "n_points": len(P),
        "sigma": opt.sigma,
        "outlier_fraction": 0.0,
        "unseen": sorted(k for k in (*jaw.labels, "end0", "end1") if counts.get(k, 0) == 0),
        "support_plane": "table" in opt.objects,
        "scale": 1.0,
        "pose": {"R": R_total.tolist(), "t": t_total.tolist(), "maps": "scan = scale * (R w + t), w in W"},
        "scanner": {
            "kind": "virtual structured light (core.scan.scanner)",
            "setup": opt.setup,
            "objects": list(opt.objects),
            "pixels": [W, H],
            "baseline_mm": opt.baseline,
            "registration_error_mm": opt.registration_error,
            "max_incidence_deg": opt.max_incidence_deg,
            "mixed_pixel_fraction": opt.mixed_pixel_fraction,
            "views": views_doc,
            "table_from_scan": {"R": Rs.T.tolist(), "t": (-(Rs.T @ ts)).tolist()},
            "points_per_label": counts,
        },
    }  # fmt: skip
    L.setflags(write=False)
    P.setflags(write=False)
    return SceneScan(points=P, labels=L, names=names_all, truth=truth)
