"""Scan inspection: file -> verdict (DESIGN.md §5; the single entry for CLI and jobs).

``inspect_scan(scan, tclass, side)`` reads (``core.scan.formats``), cleans (``core.scan.cloud``),
aligns (``core.scan.registration``), fits (``core.scan.measurement``), judges (``core.scan.judgement``)
and runs Problem (1) on the measured jaw (``core.mechanics.admissibility``). Errors are raised only
when the scan cannot be read or aligned at all; every other shortfall is an inconclusive
characteristic with its reason.

Functional admissibility (DESIGN.md §4): the measured endpoints are projected onto their
nominal part edges (= the J_max segment lines), the jaw not scanned is the class's nominal
J_max, plates are the class's, contacts are undeclared; the characteristic fails unless the
design is admissible *and* the identified A, A' are the measured counterparts of the class's.
How normal deviations of the faces would shift the final pose is not modelled yet.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from core.errors import AlignmentError, ScanExtentError, ScanSideError
from core.mechanics.design import Design, JawSpec, PlateSpec
from core.scan.alignment import FixtureFrame, align
from core.scan.cloud import VoxelCloud, subset, voxel_cloud
from core.scan.disposition import dispose
from core.scan.fitting import LineFit
from core.scan.formats import ScanCloud, check_scan_extent, read_scan
from core.scan.judgement import (
    Characteristic,
    CharacteristicKind,
    Decision,
    InspectionVerdict,
    SegmentFinding,
    judge_measurement,
    verdict_of,
)
from core.scan.measurement import MeasuredJaw, measure_jaw
from core.scan.nominal import NominalJaw, nominal_from_class
from core.scan.registration import (
    InvariantProfile,
    Pose,
    apply,
    coarse_pose,
    extrusion_axis,
    match_profile,
    profile_basis,
)
from core.scan.scene import (
    SceneSplit,
    check_scene_size,
    extrusion_component,
    find_jaw,
    full_density_mask,
)
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import AlignmentMode, AlignmentUsed, Side

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = [
    "InspectOptions",
    "InspectionResult",
    "Measurement",
    "inspect_scan",
    "measure_scan",
    "read_scan",
]

Progress = Callable[[float, str], None]


@dataclass(frozen=True, slots=True)
class InspectOptions:
    """alignment: "datum" (default, DESIGN.md §5.3: datum faces, then a support-plane
    simulator, the fixture frame, a best fit on the non-functional faces;
    core.scan.alignment), "best-fit" or "fixture" (forced); fmt: scan format override;
    check_side: compare the match with the other jaw's nominal and reject a scan of the
    other side; scanner_sigma: mm (1 sigma), replaces the class's scanner sigma when given
    (a station's scanner, issue 12); scan_index: one scan of a multi-scan file (E57,
    0-based), None: all scans merged with their poses (``core.scan.formats.read_scan``);
    fixture: the station's calibrated fixture frame; registration_error: mm, the scanner's
    multi-view registration error (1 sigma per view; a station's), a systematic term of every
    position's budget."""

    alignment: AlignmentMode = "datum"
    fmt: str | None = None
    check_side: bool = True
    scanner_sigma: float | None = None
    scan_index: int | None = None
    fixture: FixtureFrame | None = None
    registration_error: float | None = None


@dataclass(frozen=True, slots=True)
class Measurement:
    """An aligned, fitted scan: pose scan -> W, fits, points used, timings."""

    pose: Pose
    measured: MeasuredJaw
    points_used: int
    n_points: int
    match_fraction: float
    alignment: AlignmentUsed
    datum: dict[str, Any]
    profile_xz: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()


def _side_of(other: Side) -> Side:
    return "left" if other == "right" else "right"


def measure_scan(
    cloud: ScanCloud,
    nominal: NominalJaw,
    *,
    other: NominalJaw | None = None,
    options: InspectOptions | None = None,
    seed: int = 0,
    tol: Tolerances = DEFAULT_TOL,
    progress: Progress | None = None,
) -> Measurement:
    """Steps 2-5 of DESIGN.md §5 on a read scan.

    Raises
    ------
    ScanUnitsError, ScanExtentError
        The scan's size is not this jaw's (metres/inches named).
    ScanSideError
        The profile matches the other jaw (``other``) clearly better.
    AlignmentError
        No acceptable match or a datum face is missing.
    """
    opt = options or InspectOptions()
    tm: dict[str, float] = {}
    t0 = time.perf_counter()
    say = progress or (lambda f, s: None)
    pts = cloud.points
    ext = nominal.extent()
    ratio = check_scene_size(pts, ext, tol)
    say(0.1, "clean")
    split: SceneSplit | None = None
    if ratio > tol.scene_plane_factor:  # larger than the jaw: a scene (issue 12)
        pts, split = find_jaw(
            pts, ext, seed=seed, score=lambda p: _component_score(p, nominal, tol), tol=tol
        )
    vox = voxel_cloud(pts, tol)
    try:
        check_scan_extent(pts, ext, tol)
    except ScanExtentError as exc:
        if split is None:
            raise
        raise ScanExtentError(
            f"no part of the scene is this jaw: after removing {len(split.planes)} plane(s) "
            f"larger than the jaw and splitting the rest into {split.components} component(s), "
            f"the one kept does not fit ({exc})"
        ) from None
    tm["clean"] = time.perf_counter() - t0
    axis, _ = extrusion_axis(vox.normals, tol, points=vox.points, depth=nominal.plate.depth)
    u, v = profile_basis(axis)
    wall = np.abs(vox.normals @ axis) < np.sin(np.radians(tol.axis_angle_deg))
    if split is not None and split.isolated:
        # clutter attached beyond an end face: cut at the jaw's depth, where that matches better
        cut = extrusion_component(vox.points, vox.points @ axis, wall, nominal.plate.depth, tol)
        if cut is not None:
            # only when it leaves the jaw's own walls (those in its depth slab) nearly whole:
            # a jaw seen in pieces must not lose one, and a piece alone matches well too
            slab = wall & _depth_slab(vox.points @ axis, wall, nominal.plate.depth, tol)
            kept = np.count_nonzero(slab & cut) / float(max(int(np.count_nonzero(slab)), 1))
            if kept >= tol.scene_cut_keep:
                vc = subset(vox, cut)
                before = _wall_match(vox, axis, wall, nominal, tol)
                after = _wall_match(vc, axis, wall[cut], nominal, tol)
                if after > before:
                    vox, wall = vc, wall[cut]
                    pts = pts[full_density_mask(pts, vox.points, tol.voxel_size)]
    wall &= _depth_slab(vox.points @ axis, wall, nominal.plate.depth, tol)
    prof = np.c_[vox.points[wall] @ u, vox.points[wall] @ v]
    say(0.3, "match")
    match = match_profile(prof, nominal, tol)
    if opt.check_side and other is not None:
        mine = match.coarse_fraction
        alt = match_profile(prof, other, tol, coarse_only=True)
        if alt.inlier_fraction > mine + tol.side_margin:
            alt = match_profile(prof, other, tol)
        # the other side only when it fits well in itself: a partial view (a jaw lying on a
        # face, one view) fits a mirrored other jaw about as badly as its own
        if alt.inlier_fraction > max(
            match.inlier_fraction + tol.side_margin, tol.align_min_inliers, tol.side_min_fraction
        ):
            raise ScanSideError(
                f"the scan matches the {other.side} jaw ({alt.inlier_fraction:.0%} of its profile on the "
                f"nominal) better than the requested {nominal.side} jaw ({match.inlier_fraction:.0%}): "
                f"inspect it with --side {other.side}"
            )
    if match.inlier_fraction < tol.align_min_inliers and opt.alignment != "fixture":
        raise AlignmentError(
            f"the scan's profile does not match the nominal {nominal.side} jaw: only "
            f"{match.inlier_fraction:.0%} of it lies within {tol.align_inlier_dist} mm "
            f"(need {tol.align_min_inliers:.0%})"
        )
    tm["match"] = time.perf_counter() - t0
    coarse = coarse_pose(axis, match)
    say(0.5, "datum")
    al = align(
        vox, pts, coarse, nominal, mode=opt.alignment, planes=() if split is None else split.planes,
        fixture=opt.fixture, seed=seed, tol=tol,
    )  # fmt: skip
    pose, (y_lo, y_hi) = al.pose, al.y_range
    tm["datum"] = time.perf_counter() - t0
    # W y first (end faces out), then x, z of the kept points only: column arithmetic
    px, py, pz = pts[:, 0], pts[:, 1], pts[:, 2]
    R, t = pose.R, pose.t
    yw = px * R[1, 0] + py * R[1, 1] + pz * R[1, 2] + t[1]
    keep = (yw > y_lo + tol.end_trim) & (yw < y_hi - tol.end_trim)
    kx, ky, kz = px[keep], py[keep], pz[keep]
    full_xz = np.empty((len(kx), 2))
    full_xz[:, 0] = kx * R[0, 0] + ky * R[0, 1] + kz * R[0, 2] + t[0]
    full_xz[:, 1] = kx * R[2, 0] + ky * R[2, 1] + kz * R[2, 2] + t[2]
    full_y = np.ascontiguousarray(yw[keep])
    vox_w = apply(pose, vox.points)
    vox_n = vox.normals @ pose.R.T
    wall_w = vox_w[np.abs(vox_n[:, 1]) < np.sin(np.radians(tol.axis_angle_deg))][:, [0, 2]]
    d_chk, _, _ = InvariantProfile(nominal).query(
        wall_w[:: max(1, len(wall_w) // 3000)], tol.align_inlier_dist
    )
    frac_datum = float(np.mean(np.isfinite(d_chk))) if len(d_chk) else 0.0
    if frac_datum < tol.align_min_inliers:
        raise AlignmentError(
            f"the {al.mode} alignment disagrees with the profile: only {frac_datum:.0%} of the "
            f"profile lies within {tol.align_inlier_dist} mm of the nominal after it"
        )
    du = replace(al.u, source=str(al.mode))  # the budgets name the alignment that was used
    alignment: AlignmentUsed = al.mode
    say(0.7, "fit")
    meas = measure_jaw(full_xz, vox_w, vox_n, nominal, du, seed=seed, tol=tol, full_y=full_y)
    # aligned when a contact face was found, or a vanished face's neighbours placed its ends
    placed = any(v.point is not None for pair in meas.vertices for v in pair)
    if all(not isinstance(c, LineFit) for c in meas.contacts) and not placed:
        raise AlignmentError(
            "no contact face lies where the aligned nominal expects one: the scan could not be "
            "aligned to this jaw ("
            + "; ".join(str(getattr(c, "reason", "")) for c in meas.contacts)
            + ")"
        )
    tm["fit"] = time.perf_counter() - t0
    datum = dict(al.datum)
    datum["scene"] = (
        split.to_dict()
        if split is not None
        else {"planes_removed": 0, "plane_extents_mm": [], "components": 1,
              "component_voxels": len(vox.points), "isolated": False}
    )  # fmt: skip
    return Measurement(
        pose=pose,
        measured=meas,
        points_used=len(full_xz),
        n_points=cloud.n_points,
        match_fraction=match.inlier_fraction,
        alignment=alignment,
        datum=datum,
        profile_xz=full_xz,
        timings=tm,
        notes=al.notes,
    )


def _component_score(pts: np.ndarray, nominal: NominalJaw, tol: Tolerances) -> float:
    """How well a scene component's profile matches the nominal (coarse fraction)."""
    if len(pts) < 4 * tol.min_face_points:
        return 0.0
    try:
        sub = voxel_cloud(pts, tol)
        axis, _ = extrusion_axis(sub.normals, tol, points=sub.points, depth=nominal.plate.depth)
    except Exception:
        return 0.0
    u, v = profile_basis(axis)
    wall = np.abs(sub.normals @ axis) < np.sin(np.radians(tol.axis_angle_deg))
    if wall.sum() < tol.min_face_points:
        return 0.0
    prof = np.c_[sub.points[wall] @ u, sub.points[wall] @ v]
    return match_profile(prof, nominal, tol, coarse_only=True).inlier_fraction


def _wall_match(
    vox: VoxelCloud, axis: np.ndarray, wall: np.ndarray, nominal: NominalJaw, tol: Tolerances
) -> float:
    """Coarse match fraction of the wall points (within the depth slab) to the nominal."""
    w = wall & _depth_slab(vox.points @ axis, wall, nominal.plate.depth, tol)
    if w.sum() < tol.min_face_points:
        return 0.0
    u, v = profile_basis(axis)
    prof = np.c_[vox.points[w] @ u, vox.points[w] @ v]
    return match_profile(prof, nominal, tol, coarse_only=True).inlier_fraction


def _depth_slab(s: np.ndarray, wall: np.ndarray, depth: float, tol: Tolerances) -> np.ndarray:
    """The side-wall points within the densest slab of the jaw's depth along the axis (+ the
    normal radius each side): clutter beyond the end faces (a clamp on the top end face)
    never enters the profile. All True when the walls span no more than that."""
    sw = np.sort(s[wall])
    width = depth + 2 * tol.normal_radius
    if len(sw) < 2 or sw[-1] - sw[0] <= width:
        return np.ones(len(s), dtype=bool)
    ends = np.searchsorted(sw, sw + width, side="right")
    i = int(np.argmax(ends - np.arange(len(sw))))
    return np.asarray((s >= sw[i]) & (s <= sw[i] + width))


@dataclass(frozen=True, slots=True)
class InspectionResult:
    """Outcome of one inspection (issue 4 JSON via :meth:`to_dict`)."""

    verdict: Literal["pass", "fail", "inconclusive"]
    side: Side
    segments: tuple[SegmentFinding, ...]
    characteristics: tuple[Characteristic, ...]
    admissible: bool | None
    admissibility: dict[str, Any] | None
    alignment: AlignmentUsed
    points_used: int
    n_points: int
    class_revision: str
    datum: dict[str, Any]
    notes: tuple[str, ...]
    timings: dict[str, float]
    nominal: NominalJaw
    measured: MeasuredJaw
    profile_xz: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        """The JSON of issue 4 (W frame, mm), plus provenance; ``disposition`` on a FAIL."""
        out: dict[str, Any] = {
            "verdict": self.verdict,
            "side": self.side,
            "segments": [s.to_dict() for s in self.segments],
            "characteristics": [c.to_dict() for c in self.characteristics],
            "admissible": self.admissible,
            "admissibility": self.admissibility,
            "alignment": self.alignment,
            "points_used": self.points_used,
            "n_points": self.n_points,
            "class_revision": self.class_revision,
            "datum": self.datum,
            "notes": list(self.notes),
        }
        disposition = dispose(out, self.nominal) if self.verdict == "fail" else None
        if disposition is not None:
            out["disposition"] = disposition.to_dict()
        return out

    def overlay_data(
        self, tclass: ToleranceClass | None = None, max_points: int = 4000
    ) -> dict[str, Any]:
        """Data for the overlay picture (no plotting in core): nominal J_max and J_min
        outlines, tolerance zones of the contact faces, the measured profile points with
        their signed residuals, the measured vertices and the failing features."""
        nom = self.nominal
        out: dict[str, Any] = {"side": self.side, "verdict": self.verdict}
        out["j_max"] = nom.polygon().tolist()
        if nom.lambda_max is not None:
            try:
                out["j_min"] = nom.polygon(nom.state(nom.lambda_max)).tolist()
            except Exception:
                out["j_min"] = None
        zones = []
        half = nom.t_profile / 2
        for k, lab in enumerate(nom.labels()):
            p, q = nom.segments[k]
            n = nom.outward_normal(k)
            zones.append(
                {
                    "label": lab,
                    "polygon": [
                        (p + half * n).tolist(),
                        (q + half * n).tolist(),
                        (q - half * n).tolist(),
                        (p - half * n).tolist(),
                    ],
                }
            )
        out["zones"] = zones
        xz = self.profile_xz
        step = max(1, len(xz) // max_points)
        sub = xz[::step]
        res = np.full(len(sub), np.nan)
        for k in range(nom.m):
            fit = self.measured.contacts[k]
            p0, n0, e0 = nom.segments[k, 0], nom.outward_normal(k), nom.direction(k)
            d = (sub - p0) @ n0
            t = (sub - p0) @ e0
            L = float(np.hypot(*(nom.segments[k, 1] - p0)))
            sel = (np.abs(d) < 0.5) & (t > 0) & (t < L)
            if fit is not None:
                res[sel] = d[sel]
        out["points"] = sub.tolist()
        out["residuals"] = [None if not np.isfinite(r) else float(r) for r in res]
        out["vertices"] = [
            {"label": v.label, "point": None if v.point is None else v.point.tolist()}
            for pair in self.measured.vertices
            for v in pair
        ]
        out["failing"] = [
            c.feature for c in self.characteristics if c.decision == Decision.NONCONFORM
        ]
        out["inconclusive"] = [
            c.feature for c in self.characteristics if c.decision == Decision.INCONCLUSIVE
        ]
        out["t_profile"] = nom.t_profile
        return out


def _measured_design(
    tclass: ToleranceClass, nominal: NominalJaw, meas: MeasuredJaw
) -> tuple[Design | None, str]:
    """Design with the measured jaw (endpoints projected on the nominal lines), or a reason."""
    segs = np.array(nominal.segments, dtype=np.float64)
    for k in range(nominal.m):
        p0, e = nominal.segments[k, 0], nominal.direction(k)
        for end in (0, 1):
            mv = meas.vertices[k][end]
            if mv.point is None:
                return None, f"{mv.label} unmeasured: {mv.reason}"
            segs[k, end] = p0 + float((mv.point - p0) @ e) * e
    from core.mechanics.design import resolve_plate

    base: Design = tclass.design
    jaws: dict[str, JawSpec] = {}
    for s in ("right", "left"):
        pl = resolve_plate(base, s)
        spec = PlateSpec(
            x_front=pl.x_front, thickness=pl.thickness, z_lo=pl.z_lo, z_hi=pl.z_hi, depth=pl.depth
        )
        src = segs if s == nominal.side else np.asarray(getattr(base, s).segments)
        jaws[s] = JawSpec(side=s, segments=src, plate=spec)
    d = Design(
        part=base.part,
        right=jaws["right"],
        left=jaws["left"],
        toppling_vertex=None,
        pushing_vertex=None,
        min_contact_length=base.min_contact_length,
    )
    return d, ""


def _admissibility(
    tclass: ToleranceClass, nominal: NominalJaw, meas: MeasuredJaw, tol: Tolerances
) -> tuple[Characteristic, bool | None, dict[str, Any] | None]:
    name = "admissibility"
    design, why = _measured_design(tclass, nominal, meas)
    if design is None:
        return (
            Characteristic(
                name=name,
                kind=CharacteristicKind.ADMISSIBILITY,
                feature="jaw",
                value=None,
                lower=1.0,
                upper=None,
                U=0.0,
                decision=Decision.INCONCLUSIVE,
                reason=why,
            ),
            None,
            None,
        )
    from core.mechanics.admissibility import check_admissible

    res = check_admissible(design, tol)
    doc = res.to_dict()
    ok = bool(res.admissible)
    reason = "" if ok else "not admissible: " + ", ".join(res.failures)
    # identified contacts must be the measured counterparts of the class's A, A'
    used = res.contacts_used
    for idx, (cls_pt, lab) in enumerate(
        ((tclass.toppling_vertex, "A"), (tclass.pushing_vertex, "A'"))
    ):
        side = "right" if idx == 0 else "left"
        if cls_pt is None:
            continue
        if side == nominal.side:
            k_e = np.argwhere(nominal.fixed)
            if len(k_e) == 0:
                continue
            k, e = (int(i) for i in k_e[0])
            target = np.asarray(getattr(design, side).segments)[k, e]
        else:
            target = np.asarray(cls_pt, dtype=np.float64)
        got = used[idx]
        if not res.admissible:
            break
        if got is None or float(np.hypot(*(np.asarray(got) - target))) > tol.tol_on_edge:
            ok = False
            reason = (reason + "; " if reason else "") + (
                f"identified {lab} {None if got is None else np.round(np.asarray(got), 3).tolist()} is not the "
                f"measured counterpart {np.round(target, 3).tolist()} of the class's {lab}"
            )
    dec = Decision.CONFORM if ok else Decision.NONCONFORM
    return (
        Characteristic(
            name=name,
            kind=CharacteristicKind.ADMISSIBILITY,
            feature="jaw",
            value=1.0 if ok else 0.0,
            lower=1.0,
            upper=None,
            U=0.0,
            decision=dec,
            reason=reason,
        ),
        ok,
        doc,
    )


def inspect_scan(
    scan: str | Path | ScanCloud,
    tclass: ToleranceClass,
    side: Side,
    *,
    options: InspectOptions | None = None,
    rng: np.random.Generator | int | None = None,
    tol: Tolerances = DEFAULT_TOL,
    progress: Progress | None = None,
) -> InspectionResult:
    """Inspect one scan of jaw ``side`` against tolerance class ``tclass`` (DESIGN.md §4-§5).

    ``rng`` seeds Open3D's RANSAC (default seed 0: the same scan gives the same result).
    Raises only ``ScanError`` / ``AlignmentError`` (the scan cannot be read or aligned).
    """
    opt = options or InspectOptions()
    # the mechanics lengths (tol_on_edge, ...) relative to the class's part, as the class itself
    # was computed (issue 10 item 5); the scan-pipeline lengths are not scaled
    tol = tol.for_vertices(tclass.design.part.vertices)
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    seed = int(np.random.default_rng(0 if rng is None else rng).integers(0, 2**31 - 1))
    t0 = time.perf_counter()
    cloud = (
        scan
        if isinstance(scan, ScanCloud)
        else read_scan(scan, opt.fmt, tol, scan_index=opt.scan_index)
    )
    t_read = time.perf_counter() - t0
    nominal = nominal_from_class(tclass, side, tol)
    other = nominal_from_class(tclass, _side_of(side), tol)
    if opt.scanner_sigma is not None:
        sigma = float(opt.scanner_sigma)
        if not (np.isfinite(sigma) and sigma > 0):
            raise ValueError(f"scanner_sigma must be a positive number of mm, got {sigma!r}")
        nominal = replace(nominal, scanner_sigma=sigma)
        other = replace(other, scanner_sigma=sigma)
    if opt.registration_error is not None:
        reg = float(opt.registration_error)
        if not (np.isfinite(reg) and reg >= 0):
            raise ValueError(f"registration_error must be a number of mm >= 0, got {reg!r}")
        nominal = replace(nominal, registration_error=reg)
    meas = measure_scan(
        cloud, nominal, other=other, options=opt, seed=seed, tol=tol, progress=progress
    )
    segs, chars = judge_measurement(meas.measured, nominal, tol)
    notes = [
        "functional admissibility uses the measured endpoints projected onto their nominal part "
        "edges; how face normal deviations would shift the final pose is not modelled",
        f"alignment: {meas.alignment}",
        *meas.notes,
    ]
    if nominal.lambda_max is None:
        notes.append("the tolerance class is empty (J_max not admissible): lambda cannot be judged")
    adm_char, admissible, adm_doc = _admissibility(tclass, nominal, meas.measured, tol)
    chars.append(adm_char)
    verdict: InspectionVerdict = verdict_of(chars)
    tm = dict(meas.timings)
    tm["read"] = t_read
    tm["total"] = time.perf_counter() - t0
    return InspectionResult(
        verdict=verdict.value,
        side=side,
        segments=tuple(segs),
        characteristics=tuple(chars),
        admissible=admissible,
        admissibility=adm_doc,
        alignment=meas.alignment,
        points_used=meas.points_used,
        n_points=meas.n_points,
        class_revision=str(tclass.revision),
        datum=meas.datum,
        notes=tuple(notes),
        timings=tm,
        nominal=nominal,
        measured=meas.measured,
        profile_xz=meas.profile_xz,
    )
