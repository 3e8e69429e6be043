"""Alignment of a scan to the jaw frame W, with the datum fallback order (DESIGN.md §5 step 3).

``align`` puts the coarse pose (extrusion axis + 2D profile match) into W by, in this order:

1. **datum** - D1 (plate back, primary) and D2 (plate bottom, secondary) fitted on the scan
   (:func:`core.scan.registration.datum_frame`'s planes);
2. **datum+simulator** - a datum face that was not captured is replaced by its *simulator*
   (ISO 5459): a scene plane the jaw rests on (removed by :mod:`core.scan.scene`) that
   coincides with that face in the coarse pose (parallel within ``tol.simulator_angle_deg``,
   within ``tol.simulator_offset`` mm). The jaw standing on D2 on the surface plate: the plate
   *is* D2's simulator; lying on D1 likewise;
3. **fixture** - the station's calibrated fixture frame (:class:`FixtureFrame`, also
   ``jawqc inspect --fixture FILE``): the scan is taken in that frame, so W follows from it;
4. **best-fit** - point-to-line fit of the profile on the *non-functional* faces only (plate
   back, bottom, top, plate front, the horizontals through A / A'; the contact faces are
   excluded, so a deviating contact face cannot be hidden by the alignment), accepted only
   when those faces constrain x, z and the rotation (``tol.bestfit_min_info``).

When none of them constrains the pose, :class:`~core.errors.AlignmentError` names the missing
faces and what to rescan. ``alignment="fixture"`` / ``"best-fit"`` force steps 3 / 4. Every
mode returns its standard uncertainties as a :class:`~core.scan.uncertainty.DatumUncertainty`
(``u_x``, ``u_z``, in-profile ``u_rot`` about a pivot) that the measurement adds to every
vertex covariance, so the alignment enters U (docs/inspection.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from core.errors import AlignmentError
from core.scan.cloud import VoxelCloud
from core.scan.fitting import PlaneFit
from core.scan.nominal import NominalJaw
from core.scan.registration import (
    InvariantProfile,
    Pose,
    apply,
    datum_planes,
    wall_extent,
    y_datum,
)
from core.scan.scene import ScenePlane
from core.scan.uncertainty import DatumUncertainty
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import AlignmentMode, AlignmentUsed, Array, Points3D

__all__ = ["Alignment", "FixtureFrame", "align"]

#: |R^T R - I| entries, |det R - 1| and the last row's deviation allowed in a fixture transform
_RIGID_TOL = 1e-6


@dataclass(frozen=True, slots=True)
class FixtureFrame:
    """A station's calibrated fixture frame: ``scan_from_jaw`` (4, 4) rigid transform, mm,
    W -> scanner coordinates, and its standard uncertainties (mm; degrees, about W's origin)."""

    scan_from_jaw: Array
    u_translation_mm: float
    u_rotation_deg: float

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> FixtureFrame:
        """Parse and check a fixture document (the station's ``fixture``); ValueError naming
        the problem."""
        if not isinstance(doc, Mapping):
            raise ValueError("a fixture document is a JSON object with scan_from_jaw")
        for key in ("scan_from_jaw", "u_translation_mm", "u_rotation_deg"):
            if key not in doc:
                raise ValueError(f"the fixture document lacks {key!r}")
        try:
            m = np.asarray(doc["scan_from_jaw"], dtype=np.float64)
            ut, ur = float(doc["u_translation_mm"]), float(doc["u_rotation_deg"])
        except (TypeError, ValueError):
            raise ValueError("fixture: scan_from_jaw must be 4x4 numbers, u_* numbers") from None
        if m.shape != (4, 4) or not np.isfinite(m).all():
            raise ValueError(f"fixture: scan_from_jaw must be a finite 4x4 matrix, got {m.shape}")
        if np.max(np.abs(m[3] - [0.0, 0.0, 0.0, 1.0])) > _RIGID_TOL:
            raise ValueError(f"fixture: the last row must be 0 0 0 1, got {m[3].tolist()}")
        R = m[:3, :3]
        if (
            np.max(np.abs(R.T @ R - np.eye(3))) > _RIGID_TOL
            or abs(np.linalg.det(R) - 1) > _RIGID_TOL
        ):
            raise ValueError("fixture: the rotation part of scan_from_jaw is not a rotation")
        if not (np.isfinite(ut) and np.isfinite(ur) and ut >= 0 and ur >= 0):
            raise ValueError("fixture: u_translation_mm and u_rotation_deg must be >= 0")
        m.setflags(write=False)
        return cls(m, ut, ur)

    def pose(self) -> Pose:
        """Scan -> W (the inverse of ``scan_from_jaw``)."""
        R = self.scan_from_jaw[:3, :3]
        b = self.scan_from_jaw[:3, 3]
        return Pose(R.T.copy(), -(R.T @ b))

    def uncertainty(self) -> DatumUncertainty:
        """The fixture's standard uncertainties as the alignment's (rotation about W's origin)."""
        u = self.u_translation_mm
        return DatumUncertainty(
            u_x=u, u_z=u, u_rot=float(np.radians(self.u_rotation_deg)), pivot=np.zeros(2)
        )


@dataclass(frozen=True, slots=True)
class Alignment:
    """The scan -> W pose, the mode that gave it, its uncertainty (enters U), the side-wall
    y extent (y_lo, y_hi) in W, and the JSON-able ``datum`` record of the result."""

    pose: Pose
    mode: AlignmentUsed
    u: DatumUncertainty
    y_range: tuple[float, float]
    datum: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


_FACE_NAMES = {"D1": "the plate back face D1", "D2": "the plate bottom face D2"}


def _simulator(
    name: str, planes: tuple[ScenePlane, ...], coarse: Pose, nominal: NominalJaw, tol: Tolerances
) -> PlaneFit | None:
    """The removed scene plane that coincides with datum ``name`` in the coarse pose, fitted
    in the coarse W frame; None when there is none."""
    pl = nominal.plate
    axis = 0 if name == "D1" else 2
    at = np.array([nominal.x_back, 0.5 * pl.depth, 0.5 * (pl.z_lo + pl.z_hi)])
    target = nominal.x_back if name == "D1" else pl.z_lo
    if name == "D2":
        at = np.array([0.5 * (nominal.x_back + pl.x_front), 0.5 * pl.depth, pl.z_lo])
    best: tuple[float, PlaneFit] | None = None
    for sp in planes:
        n_w = coarse.R @ sp.normal
        if abs(n_w[axis]) < np.cos(np.radians(tol.simulator_angle_deg)):
            continue
        p0 = apply(coarse, (-sp.offset * sp.normal)[None, :])[0]
        # the plane's coordinate along the datum axis at the datum's centre
        rest = [i for i in range(3) if i != axis]
        val = p0[axis] - sum(n_w[i] * (at[i] - p0[i]) for i in rest) / n_w[axis]
        off = abs(val - target)
        if off > tol.simulator_offset:
            continue
        fit = PlaneFit.from_points(apply(coarse, sp.support), min_points=tol.min_face_points)
        if isinstance(fit, PlaneFit) and (best is None or off < best[0]):
            best = (off, fit)
    return None if best is None else best[1]


def _frame_from(d1: PlaneFit, d2: PlaneFit, coarse: Pose, nominal: NominalJaw) -> Pose:
    d1 = d1.orient(np.array([1.0, 0.0, 0.0]))
    d2 = d2.orient(np.array([0.0, 0.0, 1.0]))
    xh = d1.normal
    zh = d2.normal - (d2.normal @ xh) * xh
    zh /= np.linalg.norm(zh)
    yh = np.cross(zh, xh)
    Rd = np.array([xh, yh, zh])
    td = np.array([nominal.x_back - xh @ d1.centroid, 0.0, nominal.plate.z_lo - zh @ d2.centroid])
    return coarse.then(Pose(Rd, td))


def _plane_u(
    d1: PlaneFit, d2: PlaneFit, sim: set[str], nominal: NominalJaw, tol: Tolerances
) -> DatumUncertainty:
    sig = nominal.scanner_sigma

    def off_u(fit: PlaneFit, name: str) -> float:
        u = max(fit.rms, sig) / np.sqrt(fit.n_points)
        return float(np.hypot(u, tol.simulator_u) if name in sim else u)

    s1 = max(d1.rms, sig)
    u_rot = s1 / (np.sqrt(d1.n_points) * max(float(d1.spread.max()), 1e-9))
    if "D1" in sim:  # the plate's flatness over the jaw's height tilts the simulator too
        u_rot = float(np.hypot(u_rot, tol.simulator_u / (nominal.plate.z_hi - nominal.plate.z_lo)))
    piv = np.array([nominal.x_back, 0.5 * (nominal.plate.z_lo + nominal.plate.z_hi)])
    return DatumUncertainty(u_x=off_u(d1, "D1"), u_z=off_u(d2, "D2"), u_rot=float(u_rot), pivot=piv)


def _anchor_pose(anchors: dict[str, PlaneFit], coarse: Pose, nominal: NominalJaw) -> Pose:
    """The coarse pose corrected by the one datum plane at hand: D1 fixes x and the
    in-profile rotation, D2 fixes z and that rotation (the other offset stays coarse)."""
    if "D1" in anchors:
        d = anchors["D1"].orient(np.array([1.0, 0.0, 0.0]))
        xh = d.normal
        zh = np.array([0.0, 0.0, 1.0]) - xh[2] * xh
        zh /= np.linalg.norm(zh)
        t = np.array([nominal.x_back - xh @ d.centroid, 0.0, 0.0])
    else:
        d = anchors["D2"].orient(np.array([0.0, 0.0, 1.0]))
        zh = d.normal
        xh = np.array([1.0, 0.0, 0.0]) - zh[0] * zh
        xh /= np.linalg.norm(xh)
        t = np.array([0.0, 0.0, nominal.plate.z_lo - zh @ d.centroid])
    yh = np.cross(zh, xh)
    R = np.array([xh, yh, zh])
    # keep the coarse offset of the free direction: rotate about the datum's centroid
    c = d.centroid
    t_free = c - R @ c
    if "D1" in anchors:
        t[2] = t_free[2]
    else:
        t[0] = t_free[0]
    return coarse.then(Pose(R, t))


def _best_fit(
    vox: VoxelCloud,
    start: Pose,
    nominal: NominalJaw,
    tol: Tolerances,
    anchors: dict[str, PlaneFit] | None = None,
    sim: frozenset[str] = frozenset(),
) -> tuple[Pose, DatumUncertainty, dict[str, Any]] | str:
    """Best fit on the non-functional faces from ``start``; the pose, its uncertainty and a
    record, or the reason it does not constrain the pose. With one datum plane in
    ``anchors`` (fitted or simulated, ``sim``), only the offset it leaves free is fitted."""
    anchors = anchors or {}
    if anchors:
        start = _anchor_pose(anchors, start, nominal)
    free = np.array([not anchors, "D1" not in anchors, "D2" not in anchors])
    vw = apply(start, vox.points)
    nw = vox.normals @ start.R.T
    wall = np.abs(nw[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))
    xz = np.ascontiguousarray(vw[wall][:, [0, 2]])
    target = InvariantProfile(nominal, exclude=frozenset(nominal.labels()))
    lever = 50.0
    M, c = np.eye(2), np.zeros(2)
    for thr in (1.5, 0.8, 0.4, tol.refit_band):
        for _ in range(tol.icp_iterations):
            sp = xz @ M.T + c
            d, tp, tn = target.query(sp, thr)
            ok = np.isfinite(d)
            if ok.sum() < 3:
                break
            q = sp[ok] - sp[ok].mean(axis=0)
            J = np.c_[(tn[ok, 0] * -q[:, 1] + tn[ok, 1] * q[:, 0]) / lever, tn[ok]][:, free]
            r = np.einsum("ij,ij->i", sp[ok] - tp[ok], tn[ok])
            try:
                sol = np.linalg.lstsq(J, -r, rcond=None)[0]
            except np.linalg.LinAlgError:
                break
            full = np.zeros(3)
            full[free] = sol
            cen = sp[ok].mean(axis=0)
            Rr = np.array([[np.cos(full[0] / lever), -np.sin(full[0] / lever)],
                           [np.sin(full[0] / lever), np.cos(full[0] / lever)]])  # fmt: skip
            M = Rr @ M
            c = Rr @ (c - cen) + cen + full[1:]
            if np.max(np.abs(full)) < 1e-6:
                break
    s = xz @ M.T + c
    d, tp, tn = target.query(s, tol.refit_band)
    ok = np.isfinite(d)
    faces = sorted({target.names[j] for j in _nearest(target, s[ok])}) if ok.any() else []
    if ok.sum() < tol.min_face_points:
        return f"only {int(ok.sum())} points lie on the non-functional faces"
    sp, tpk, tnk = s[ok], tp[ok], tn[ok]
    cen = sp.mean(axis=0)
    q = sp - cen
    J = np.c_[(tnk[:, 0] * -q[:, 1] + tnk[:, 1] * q[:, 0]) / lever, tnk][:, free]
    info = J.T @ J
    lam_min = float(np.linalg.eigvalsh(info)[0])
    if lam_min < tol.bestfit_min_info:
        _, v = np.linalg.eigh(info)
        names = [n for n, f in zip(("the rotation", "x", "z"), free, strict=True) if f]
        what = names[int(np.argmax(np.abs(v[:, 0])))]
        return (
            f"the non-functional faces seen ({', '.join(faces) or 'none'}) leave {what} free "
            f"({lam_min:.0f} points' worth of constraint, {tol.bestfit_min_info:.0f} needed)"
        )
    r = np.einsum("ij,ij->i", sp - tpk, tnk)
    sig = max(float(np.sqrt(np.mean(r * r))), nominal.scanner_sigma)
    cov_free = sig * sig * np.linalg.inv(info)
    cov = np.zeros((3, 3))
    cov[np.ix_(free, free)] = cov_free
    u_rot, u_x, u_z = (float(np.sqrt(cov[i, i])) for i in range(3))
    u_rot /= lever
    pivot = cen
    if anchors:
        pu = _plane_u(
            anchors.get("D1", anchors.get("D2")),  # type: ignore[arg-type]
            anchors.get("D2", anchors.get("D1")),  # type: ignore[arg-type]
            set(sim), nominal, tol,
        )  # fmt: skip
        if "D1" in anchors:
            u_x, u_rot, pivot = pu.u_x, pu.u_rot, pu.pivot
        else:
            d2 = anchors["D2"]
            s2 = max(d2.rms, nominal.scanner_sigma)
            u_z = pu.u_z
            u_rot = float(s2 / (np.sqrt(d2.n_points) * max(float(d2.spread.max()), 1e-9)))
            if "D2" in sim:
                u_rot = float(np.hypot(u_rot, tol.simulator_u / 20.0))
            pivot = np.array([0.5 * (nominal.x_back + nominal.plate.x_front), nominal.plate.z_lo])
    u = DatumUncertainty(u_x=u_x, u_z=u_z, u_rot=u_rot, pivot=pivot)
    R2 = np.array([[M[0, 0], 0.0, M[0, 1]], [0.0, 1.0, 0.0], [M[1, 0], 0.0, M[1, 1]]])
    pose = start.then(Pose(R2, np.array([c[0], 0.0, c[1]])))
    rec = {"n_points": int(ok.sum()), "rms": float(np.sqrt(np.mean(r * r))), "faces": faces}
    return pose, u, rec


def _nearest(target: InvariantProfile, s: Array) -> Array:
    L = np.sqrt(target.len2)
    ex, ez = target.d[:, 0] / L, target.d[:, 1] / L
    rx = s[:, 0:1] - target.a[None, :, 0]
    rz = s[:, 1:2] - target.a[None, :, 1]
    t = np.clip(rx * ex + rz * ez, 0.0, L)
    perp = rx * ez - rz * ex
    return np.asarray(np.argmin(perp * perp + (rx * ex + rz * ez - t) ** 2, axis=1))


def _plane_doc(fit: PlaneFit, source: str) -> dict[str, Any]:
    return {"n_points": fit.n_points, "rms": fit.rms, "source": source}


def align(
    vox: VoxelCloud,
    full: Points3D,
    coarse: Pose,
    nominal: NominalJaw,
    *,
    mode: AlignmentMode = "datum",
    planes: tuple[ScenePlane, ...] = (),
    fixture: FixtureFrame | None = None,
    seed: int = 0,
    tol: Tolerances = DEFAULT_TOL,
) -> Alignment:
    """Scan -> W in the fallback order of the module docstring (``mode`` forces one).

    Raises
    ------
    AlignmentError
        Nothing constrains the pose; the message names the missing faces and what to rescan.
    ValueError
        ``mode="fixture"`` without a fixture frame.
    """
    s_wall = np.sin(np.radians(tol.axis_angle_deg))
    missing: list[str] = []
    notes: list[str] = []
    if mode == "fixture":
        if fixture is None:
            raise ValueError(
                "alignment 'fixture' needs the station's fixture frame (jawqc inspect --fixture FILE)"
            )
        return _fixture_alignment(vox, fixture, [], nominal, tol, forced=True)
    fits: dict[str, PlaneFit] = {}
    sim: set[str] = set()
    if mode == "datum":
        d1, d2 = datum_planes(vox, full, coarse, nominal, seed=seed, tol=tol)
        for name, fit in (("D1", d1), ("D2", d2)):
            if isinstance(fit, PlaneFit):
                fits[name] = fit
                continue
            simf = _simulator(name, planes, coarse, nominal, tol)
            if simf is not None:
                fits[name] = simf
                sim.add(name)
                notes.append(
                    f"datum {name} was not captured ({fit.reason}); the surface plate it rests on "
                    "is its simulator (ISO 5459)"
                )
            else:
                missing.append(f"{name} ({fit.reason})")
        if len(fits) == 2:
            pose = _frame_from(fits["D1"], fits["D2"], coarse, nominal)
            u = _plane_u(fits["D1"], fits["D2"], sim, nominal, tol)
            pose, yr = y_datum(pose, vox, tol, nominal.plate.depth)
            used: AlignmentUsed = "datum+simulator" if sim else "datum"
            return Alignment(
                pose, used, u, yr,
                _datum_doc(used, {k: _plane_doc(f, "simulator" if k in sim else "face") for k, f in fits.items()}, u, yr, []),
                tuple(notes),
            )  # fmt: skip
        if fixture is not None:
            return _fixture_alignment(vox, fixture, missing, nominal, tol, forced=False)
    anchors = fits if mode == "datum" and len(fits) == 1 else {}
    got = _best_fit(vox, coarse, nominal, tol, anchors, frozenset(sim & set(anchors)))
    if isinstance(got, str) and anchors:  # the anchor may be what disagrees: try without
        got = _best_fit(vox, coarse, nominal, tol)
        anchors = {}
    if isinstance(got, str):
        faces = (
            " and ".join(_FACE_NAMES.get(m.split(" ")[0], m) for m in missing) or "the datum faces"
        )
        names = [m.split(" ")[0] for m in missing]
        views = {"D1": "one from the plate's back (D1)", "D2": "one from below or the side (D2)"}
        how = " and ".join(views[n] for n in names if n in views) or "views of D1 and D2"
        rest = [f"put the jaw down on {n} on the surface plate" for n in names if n in views]
        plate = (
            "no surface plate under the jaw coincides with "
            + ("it" if len(missing) == 1 else "them")
            + (f" ({', '.join(f'{n} is simulated' for n in sorted(sim))})" if sim else "")
        )
        raise AlignmentError(
            f"the scan cannot be aligned: {'; '.join(missing) or 'best fit forced'}; {plate}, "
            f"no fixture frame is given, and {got}. Rescan with {faces} in view ({how}), or "
            + (" or ".join(rest) + ", or " if rest else "")
            + "give the station's fixture frame"
        )
    pose, u, rec = got
    pose, yr = y_datum(pose, vox, tol, nominal.plate.depth)
    if missing:
        notes.append(
            "datum faces not captured (" + "; ".join(missing) + "): aligned by a best fit on the "
            f"non-functional faces {', '.join(rec['faces'])} (contact faces excluded)"
        )
    if anchors:
        name = next(iter(anchors))
        notes.append(
            f"the pose's other offset comes from {name} ({'its simulator' if name in sim else 'the face'})"
        )
    doc = _datum_doc(
        "best-fit",
        {k: _plane_doc(f, "simulator" if k in sim else "face") for k, f in anchors.items()},
        u, yr, missing,
    )  # fmt: skip
    doc["best_fit"] = rec
    _ = s_wall
    return Alignment(pose, "best-fit", u, yr, doc, tuple(notes))


def _fixture_alignment(
    vox: VoxelCloud, fixture: FixtureFrame, missing: list[str], nominal: NominalJaw,
    tol: Tolerances, *, forced: bool,
) -> Alignment:  # fmt: skip
    pose = fixture.pose()
    vw = apply(pose, vox.points)
    nw = vox.normals @ pose.R.T
    wall = np.abs(nw[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))
    if wall.sum() < tol.min_face_points:
        raise AlignmentError(
            f"in the fixture frame only {int(wall.sum())} points lie on the jaw's side walls: the "
            "scan is not in the fixture's coordinates, or the fixture calibration is wrong"
        )
    y_lo, y_hi = wall_extent(vw[wall, 1], nominal.plate.depth, tol)
    u = fixture.uncertainty()
    notes = (
        []
        if forced
        else [
            "datum faces not captured ("
            + "; ".join(missing)
            + "): aligned by the station's fixture frame"
        ]
    )
    doc = _datum_doc("fixture", {}, u, (y_lo, y_hi), missing)
    _ = nominal
    return Alignment(pose, "fixture", u, (y_lo, y_hi), doc, tuple(notes))


def _datum_doc(
    mode: AlignmentUsed, planes: dict[str, dict[str, Any]], u: DatumUncertainty,
    yr: tuple[float, float], missing: list[str],
) -> dict[str, Any]:  # fmt: skip
    return {
        "mode": mode,
        "D1": planes.get("D1"),
        "D2": planes.get("D2"),
        "D3": {"method": "side-wall extent along y", "depth_measured": yr[1] - yr[0]},
        "u_x": u.u_x,
        "u_z": u.u_z,
        "u_rot_rad": u.u_rot,
        "missing": list(missing),
    }
