"""Problem (1): is a jaw design admissible? (MECHANICS.md §0, §11; paper Problem (1)).

admissible(J) = VALID ∧ PUSHING ∧ INITIATION ∧ TOPPLING ∧ TRAJECTORY ∧ FC ∧ EPS_FINAL ∧ LENGTH.

``check_admissible`` runs validation (§1, core.mechanics.validation), contact identification and the
contact rules (§2.5, §1.7, core.mechanics.contacts), the kinematics (§2-§3, core.mechanics.kinematics), pushing and
initiation (§7, §5.5, core.mechanics.pushing), the toppling graph conditions (§5, core.mechanics.toppling), the
trajectory clearance of both jaws (§8, core.mechanics.trajectory) and form closure with EPS_FINAL (§9,
core.mechanics.closure), plus LENGTH at lambda = 0 (§10). ``to_dict`` is the §11 diagnostics tree.

Examples
--------
>>> from pathlib import Path
>>> from core.mechanics.design import parse_design
>>> root = Path(__file__).resolve().parents[1]
>>> res = check_admissible(parse_design((root / "samples/seed/design.json").read_text()))
>>> res.admissible, res.failures
(True, ())
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from shapely.errors import GEOSException

from core.errors import GeometryError
from core.mechanics.closure import EpsFinalResult, FormClosureResult, eps_final, form_closure
from core.mechanics.contacts import ContactResult, build_jaw_pieces, resolve_contacts
from core.mechanics.design import Design, Plate, module_polygons
from core.mechanics.geometry import rotate
from core.mechanics.kinematics import (
    ContactKinematics,
    Regime,
    contact_kinematics,
    edge_abscissa,
    normal_line_height,
    vertex_functions,
)
from core.mechanics.pushing import InitiationResult, PushingResult, initiation_check, pushing_check
from core.mechanics.quasi_vertex import quasi_vertex_jaw
from core.mechanics.toppling import (
    ToppleInputs,
    ToppleResult,
    evaluate_conditions,
    regime_points,
    toppling_check,
)
from core.mechanics.trajectory import (
    JawMotion,
    TrajectoryResult,
    combine_trajectories,
    trajectory_clearances,
)
from core.mechanics.validation import SIDES, ValidatedDesign, validate_design
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side, Vec2

__all__ = [
    "STAGES",
    "AdmissibilityResult",
    "LengthResult",
    "check_admissible",
    "graph_bands",
    "motion_snapshots",
    "toppling_graph_data",
]


@dataclass(frozen=True, slots=True)
class LengthResult:
    """LENGTH at lambda = 0 (§10): L_s >= l_min (and > 0) for every segment."""

    ok: bool
    segments: dict[str, dict[str, Any]]

    def to_dict(self) -> dict[str, Any]:
        """``{"ok", "segments": {label: {"length_mm", "tips", "lambda_len_mm"}}}``."""
        return {"ok": self.ok, "segments": self.segments}


@dataclass(frozen=True, slots=True, eq=False)
class AdmissibilityResult:
    """Problem (1) verdict with every per-condition result (None = not evaluated: a stop rule
    of §1 fired earlier, or the condition's inputs do not exist, e.g. no contact at theta = 0)."""

    admissible: bool
    failures: tuple[str, ...]
    contacts_used: tuple[Vec2 | None, Vec2 | None]
    validation: ValidatedDesign
    contacts: ContactResult | None
    kinematics: ContactKinematics | None
    pushing: PushingResult | None
    initiation: InitiationResult | None
    toppling: ToppleResult | None
    trajectory: TrajectoryResult | None
    form_closure: FormClosureResult | None
    eps_final: EpsFinalResult | None
    length: LengthResult | None
    notes: tuple[str, ...] = ()
    evaluation_errors: tuple[dict[str, str], ...] = ()

    @property
    def plates(self) -> dict[Side, Plate | None]:
        """Resolved plates (§1.6)."""
        return self.validation.plates

    def to_dict(self) -> dict[str, Any]:
        """The MECHANICS.md §11 diagnostics tree (keys of issue 3; JSON-ready)."""
        fc = self.form_closure
        tree: dict[str, Any] = {
            "admissible": self.admissible,
            "failures": list(self.failures),
            "validation": self.validation.to_dict(),
            "contacts": None if self.contacts is None else self.contacts.to_dict(),
            "plates": {s: (None if p is None else asdict(p)) for s, p in self.plates.items()}
            or None,
            "pushing": None if self.pushing is None else self.pushing.to_dict(),
            "initiation": None if self.initiation is None else self.initiation.to_dict(),
            "toppling": None if self.toppling is None else self.toppling.to_dict(),
            "trajectory": None if self.trajectory is None else self._trajectory_dict(),
            "form_closure": None
            if fc is None
            else {"ok": fc.ok, "rank": fc.rank, "lp_t": fc.lp_t, "margin": fc.margin},
            "eps_final_margin": None if self.eps_final is None else self.eps_final.margin,
            "length": None if self.length is None else self.length.to_dict(),
            "notes": list(self.notes),
        }
        if self.evaluation_errors:  # only then: the tree of a clean evaluation is unchanged
            tree["evaluation_errors"] = [dict(e) for e in self.evaluation_errors]
        if self.contacts is not None:
            roles = self.contacts.roles
            for seg in tree["validation"]["segments"]:
                seg["roles"] = {e: roles.get(f"{seg['label']}.{e}") for e in ("p", "q")}
            tree["validation"]["errors"] += [i.to_dict() for i in self.contacts.issues]
            tree["validation"]["ok"] = not tree["validation"]["errors"]
            tree["validation"]["stopped"] = bool(self.validation.stopped or self.contacts.stopped)
        out: dict[str, Any] = _jsonable(tree)
        return out

    def _trajectory_dict(self) -> dict[str, Any]:
        """The §11 ``trajectory`` node plus the paper's quasi-vertex test (§8.3) per jaw.

        The quasi-vertex test is a labelled diagnostic (necessary, not sufficient; not part of
        the verdict) computed here, on request, not by ``check_admissible``.
        """
        assert self.trajectory is not None
        node = self.trajectory.to_dict()
        kin, geom = self.kinematics, self.validation.geometry
        if kin is None or geom is None:  # pragma: no cover - trajectory implies both
            return node
        qv: dict[str, Any] = {
            "diagnostic": "paper quasi-vertex test, MECHANICS.md §8.3: necessary, not "
            "sufficient for clearance; not part of the verdict"
        }
        for side in SIDES:
            segs = [(s.edge, np.array([s.p, s.q])) for s in self.validation.segments[side]]
            try:
                res = quasi_vertex_jaw(
                    geom.vertices,
                    self.validation.design.part.theta_f_deg,
                    segs,
                    kin.translation(side),
                    breakpoints_deg=[math.degrees(t) for t in kin.switch_angles_for(side)],
                )
            except GeometryError as e:  # pragma: no cover - a diagnostic never breaks the tree
                qv[side] = {"error": " ".join(str(e).split())}
            else:
                qv[side] = [r.to_dict() for r in res]
        node["quasi_vertex"] = qv
        return node


def _jsonable(x: Any) -> Any:
    """Plain JSON types; non-finite floats become None (JSON has no inf/NaN)."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, bool | np.bool_):
        return bool(x)
    if isinstance(x, int | np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def _segment_arrays(vd: ValidatedDesign, side: Side) -> Array:
    return np.array([[s.p, s.q] for s in vd.segments[side]], dtype=np.float64).reshape(-1, 2, 2)


def _final(vd: ValidatedDesign, tol: Tolerances) -> tuple[FormClosureResult, EpsFinalResult]:
    """§9 at theta_f: form closure of all segment endpoints and EPS_FINAL.

    Contacts (m, 2) mm in W: p, q of every segment (right jaw first), each pushing along the
    inward normal n_i(theta_f) = (-sin, cos)(psi_i + theta_f) of its edge e_i; EPS_FINAL
    measures each endpoint along e_i between the final-pose vertices v_i, v_{i+1}.
    """
    geom = vd.geometry
    assert geom is not None
    n = geom.n
    pts: list[Vec2] = []
    nrm: list[tuple[float, float]] = []
    ends: list[tuple[int, int]] = []  # (i, i + 1 mod n) per endpoint
    for side in SIDES:
        for s in vd.segments[side]:
            phi = float(geom.psi[s.edge]) + geom.theta_f
            u = (-math.sin(phi), math.cos(phi))
            e = (s.edge, (s.edge + 1) % n)
            pts += (s.p, s.q)
            nrm += (u, u)
            ends += (e, e)
    p_arr = np.array(pts)
    fc = form_closure(p_arr, np.array(nrm), geom.rho, tol)
    ab = geom.final_vertices()[ends]  # (m, 2, 2): v_i, v_{i+1} at theta_f
    ef = eps_final(p_arr, ab[:, 0], ab[:, 1], vd.design.part.vertex_clearance)
    return fc, ef


def _length(vd: ValidatedDesign, cr: ContactResult) -> LengthResult:
    lmin = vd.design.min_contact_length
    out: dict[str, dict[str, Any]] = {}
    ok = True
    for side in SIDES:
        for s in vd.segments[side]:
            tips = sum(cr.roles.get(f"{s.label}.{e}") == "tip" for e in ("p", "q"))
            length = s.length
            good = length >= lmin and length > 0.0
            ok &= good
            bound = (length - lmin) / tips if tips else math.inf
            out[s.label] = {"length_mm": length, "tips": int(tips), "lambda_len_mm": bound}
    return LengthResult(ok, out)


#: The stages of ``check_admissible`` guarded by issue 10 item 3 (an exception in any of them is
#: the failure code EVAL_ERROR with the stage named in ``evaluation_errors``, never a pass).
STAGES = (
    "contacts",
    "kinematics",
    "toppling",
    "pushing",
    "initiation",
    "trajectory",
    "form_closure",
    "length",
)


def check_admissible(design: Design, tol: Tolerances = DEFAULT_TOL) -> AdmissibilityResult:
    """Problem (1) on a parsed design (MECHANICS.md §0-§11).

    Validation codes are results, not errors: a design that fails §1 comes back with
    ``admissible=False`` and its codes in ``failures`` (sorted).

    Errors never become admissible (issue 10 item 3): an exception raised inside any stage after
    validation (``STAGES``) makes the design not admissible with the code ``EVAL_ERROR``; the
    stage, exception type and message are in ``evaluation_errors`` of the result and the tree.
    Stages that need the failed one's output are not evaluated (None). One exception is kept as
    before: a trajectory GeometryError/GEOSException on a design that already fails INPUT_PLATE
    (modules crossing the plate front make invalid polygons) is a note.

    Raises
    ------
    Exception
        Only what ``validate_design`` raises (there is no tree without a validated design).
    """
    tol = tol.for_vertices(design.part.vertices)  # lengths relative to the part (issue 10)
    vd = validate_design(design, tol)
    codes = {i.code for i in vd.issues}
    notes: list[str] = []
    errors: list[dict[str, str]] = []

    def done(**kw: Any) -> AdmissibilityResult:
        base: dict[str, Any] = {
            "contacts": None,
            "kinematics": None,
            "pushing": None,
            "initiation": None,
            "toppling": None,
            "trajectory": None,
            "form_closure": None,
            "eps_final": None,
            "length": None,
        }
        base.update(kw)
        cr = base["contacts"]
        used = (None, None) if cr is None else (cr.used["right"], cr.used["left"])
        return AdmissibilityResult(
            admissible=not codes,
            failures=tuple(sorted(codes)),
            contacts_used=used,
            validation=vd,
            notes=tuple(notes),
            evaluation_errors=tuple(errors),
            **base,
        )

    def failed(stage: str, exc: Exception) -> None:
        errors.append(
            {"stage": stage, "error": type(exc).__name__, "message": " ".join(str(exc).split())}
        )
        codes.add("EVAL_ERROR")

    if vd.stopped:
        return done()
    try:
        cr = resolve_contacts(vd, tol)
    except Exception as exc:  # issue 10 item 3: any failure is a verdict, never a pass
        failed("contacts", exc)
        return done()
    codes |= {i.code for i in cr.issues}
    if cr.stopped:
        return done(contacts=cr)
    geom = vd.geometry
    assert geom is not None
    a, a2 = cr.used["right"], cr.used["left"]
    assert a is not None and a2 is not None
    try:
        kin = contact_kinematics(geom, a, a2)
    except Exception as exc:
        failed("kinematics", exc)
        return done(contacts=cr)
    part = design.part
    inp = ToppleInputs(
        geom, float(a[1]), float(a2[1]), part.mu_gripper, part.mu_surface, part.vertex_clearance
    )
    top: ToppleResult | None = None
    try:
        top = toppling_check(kin, inp, tol)
    except Exception as exc:
        failed("toppling", exc)
    else:
        codes |= set(top.codes)
    r0 = kin.regimes[0]
    push: PushingResult | None = None
    init: InitiationResult | None = None
    if r0.lost:
        notes.append("pushing and initiation not evaluated: no contact at theta = 0 (CONTACT_LOST)")
    else:
        try:
            push = pushing_check(geom, r0.k, float(a2[1]), part.mu_gripper, part.mu_surface, tol)
        except Exception as exc:
            failed("pushing", exc)
        else:
            codes |= set(push.codes)
        try:
            init = initiation_check(geom, r0.i, r0.k, float(a[1]), float(a2[1]))
        except Exception as exc:
            failed("initiation", exc)
        else:
            if not init.ok:
                codes.add("INIT_AMBIGUOUS")
    traj = None
    if any(r.lost for r in kin.regimes):
        notes.append("trajectory not evaluated: t_X(theta) is undefined where a contact is lost")
    else:
        try:
            traj = _trajectory(vd, cr, kin, tol)
        except (GeometryError, GEOSException) as e:
            if "INPUT_PLATE" not in codes:
                failed("trajectory", e)
            else:  # modules crossing the plate front make invalid polygons; already negative
                notes.append(f"trajectory not evaluated: {' '.join(str(e).split())}")
        except Exception as exc:
            failed("trajectory", exc)
        else:
            if not traj.ok:
                codes.add("TRAJ_COLLISION")
    fc: FormClosureResult | None = None
    ef: EpsFinalResult | None = None
    try:
        fc, ef = _final(vd, tol)
    except Exception as exc:
        failed("form_closure", exc)
    if fc is not None and not fc.ok:
        codes.add("FORM_CLOSURE")
    if ef is not None and not ef.ok:
        codes.add("EPS_FINAL")
    length: LengthResult | None = None
    try:
        length = _length(vd, cr)
    except Exception as exc:
        failed("length", exc)
    else:
        if not length.ok:
            codes.add("LENGTH")
    return done(
        contacts=cr,
        kinematics=kin,
        pushing=push,
        initiation=init,
        toppling=top,
        trajectory=traj,
        form_closure=fc,
        eps_final=ef,
        length=length,
    )


def _trajectory(
    vd: ValidatedDesign, cr: ContactResult, kin: ContactKinematics, tol: Tolerances
) -> TrajectoryResult:
    """§8 for both jaws (the trajectory stage of ``check_admissible``)."""
    geom = vd.geometry
    assert geom is not None
    jaws = []
    for side in SIDES:
        plate = vd.plates[side]
        assert plate is not None
        jaws.append(
            JawMotion(
                side,
                cr.jaw_pieces.get(side) or build_jaw_pieces(_segment_arrays(vd, side), plate, side),
                kin.translation(side),
                [math.degrees(t) for t in kin.switch_angles_for(side)],
                [s.label for s in vd.segments[side]] + ["plate"],
            )
        )
    right, left = trajectory_clearances(geom.vertices, jaws, vd.design.part.theta_f_deg, tol=tol)
    return combine_trajectories(right, left)


# --------------------------------------------------------------------------- picture data


def _prepared(
    design: Design, tol: Tolerances
) -> tuple[ValidatedDesign, ContactResult, ContactKinematics]:
    tol = tol.for_vertices(design.part.vertices)
    vd = validate_design(design, tol)
    if vd.stopped or vd.geometry is None:
        raise GeometryError(f"design is not valid: {', '.join(vd.codes)}")
    cr = resolve_contacts(vd, tol)
    a, a2 = cr.used["right"], cr.used["left"]
    if cr.stopped or a is None or a2 is None:
        raise GeometryError(
            f"contacts are undefined: {', '.join(sorted({i.code for i in cr.issues}))}"
        )
    return vd, cr, contact_kinematics(vd.geometry, a, a2)


def toppling_graph_data(
    design: Design, tol: Tolerances = DEFAULT_TOL, *, n_theta: int = 51
) -> dict[str, Any]:
    """Data of the toppling graph (paper Fig. 5; MECHANICS §5, §13 table). No plotting.

    Returns
    -------
    dict with ``theta_deg`` (t,), ``V`` (t, n) vertex functions, ``max_V`` (t,), ``z_A``,
    ``z_A'``, ``H`` (t,) toppling function H_i of A's contact edge, ``F`` (t,) force threshold
    (lower end of the force-feasible z interval reaching the top; NaN if none), ``force_bands``
    and ``wedge_bands`` (per theta, lists of [z_lo, z_hi] on edge i's line), ``contact_edges``
    (t,) labels of A's and A''s edges, plus ``vertex_labels``.

    Raises
    ------
    GeometryError
        The design fails validation or its contacts are undefined.
    """
    tol = tol.for_vertices(design.part.vertices)
    vd, cr, kin = _prepared(design, tol)
    geom = vd.geometry
    assert geom is not None
    a, a2 = cr.used["right"], cr.used["left"]
    assert a is not None and a2 is not None
    part = design.part
    inp = ToppleInputs(
        geom, float(a[1]), float(a2[1]), part.mu_gripper, part.mu_surface, part.vertex_clearance
    )
    out = graph_bands(kin, inp, np.linspace(0.0, geom.theta_f, n_theta), tol)
    out["vertex_labels"] = [f"v{j + 1}" for j in range(geom.n)]
    return out


def motion_snapshots(
    design: Design, thetas_deg: Any, tol: Tolerances = DEFAULT_TOL
) -> list[dict[str, Any]]:
    """Part and jaw polygons at each theta (paper Fig. 6), for pictures.

    Frame: the semi-position (P at the origin, part rotated by theta); each jaw X is drawn
    shifted by -t_X(theta), which is the same relative placement as the part at t_X in the jaw
    frame (§3). Each dict: ``theta_deg``, ``part`` (n, 2) list, ``jaws`` {side: [polygons]},
    ``contacts`` {side: [x, z]}, ``t`` {side: mm}; JSON-ready. Where a contact is lost, that
    side's ``t`` and contact are None and its polygon list is empty.
    """
    vd, cr, kin = _prepared(design, tol)
    geom = vd.geometry
    assert geom is not None
    th = np.radians(np.atleast_1d(np.asarray(thetas_deg, dtype=np.float64)))
    t = {side: kin.translation(side)(th) for side in SIDES}
    pieces = {}
    for side in SIDES:
        plate = vd.plates[side]
        assert plate is not None
        pieces[side] = module_polygons(_segment_arrays(vd, side), plate, side)
    snaps = []
    for j, theta in enumerate(th):
        snap: dict[str, Any] = {
            "theta_deg": math.degrees(float(theta)),
            "part": rotate(geom.vertices, float(theta)).tolist(),
        }
        snap["t"], snap["jaws"], snap["contacts"] = {}, {}, {}
        for side in SIDES:
            ts = float(t[side][j])
            if not math.isfinite(ts):  # contact lost at this theta: the jaw position is undefined
                snap["t"][side], snap["jaws"][side], snap["contacts"][side] = None, [], None
                continue
            shift = np.array([-ts, 0.0])
            snap["t"][side] = ts
            snap["jaws"][side] = [(poly + shift).tolist() for poly in pieces[side]]
            snap["contacts"][side] = (np.asarray(cr.used[side]) + shift).tolist()
        snaps.append(snap)
    return snaps


# --------------------------------------------------------------------------- toppling graph data


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    j = 0
    n = len(mask)
    while j < n:
        if mask[j]:
            e = j
            while e + 1 < n and mask[e + 1]:
                e += 1
            out.append((j, e))
            j = e + 1
        else:
            j += 1
    return out


def graph_bands(
    kin: ContactKinematics,
    inp: ToppleInputs,
    theta: Array,
    tol: Tolerances = DEFAULT_TOL,
    z_step: float = 0.5,
) -> dict[str, Any]:
    """Toppling-graph curves on A's contact-edge line (paper Fig. 5, MECHANICS §5, §13 table).

    For each theta: H_i (§5.1), the force-feasible z set (§5.2, all friction corners) and the
    wedge-feasible z set (m_jam <= jam_margin, §5.3) of a contact at height z on edge i's line,
    z scanned in [0, 1.1 rho] with ``z_step`` and band ends refined by bisection to 1e-6 mm.
    A's own slip sign and h sign follow z; A' is the used pushing contact.
    """
    geom = inp.geom
    th = np.asarray(theta, dtype=np.float64)
    bps = kin.breakpoints
    reg_idx = np.clip(np.searchsorted(bps, th, side="right") - 1, 0, len(kin.regimes) - 1)
    regs = [kin.regimes[r] for r in reg_idx]
    vv = vertex_functions(geom, th)
    zs = np.arange(0.0, 1.1 * geom.rho + z_step, z_step)
    nz = len(zs)
    h_curve = np.full(len(th), np.nan)
    f_curve = np.full(len(th), np.nan)
    force_bands: list[list[list[float]]] = []
    wedge_bands: list[list[list[float]]] = []
    edges: list[list[str | None]] = []
    for t_j, (t, r) in enumerate(zip(th, regs, strict=True)):
        edges.append([f"e{r.i + 1}" if r.i >= 0 else None, f"e{r.k + 1}" if r.k >= 0 else None])
        if r.lost:
            force_bands.append([])
            wedge_bands.append([])
            continue
        phi_i, phi_k = geom.psi[r.i] + t, geom.psi[r.k] + t
        ha2 = float(normal_line_height(geom.d[r.k], np.array(phi_k), inp.z_a2))
        h_curve[t_j] = math.sin(phi_i) ** 2 * ha2 - geom.d[r.i] * math.cos(phi_i)

        def pred(
            z: Array, r: Regime = r, t: float = float(t), phi_i: float = float(phi_i)
        ) -> tuple[Array, Array]:
            n = len(z)
            xa = edge_abscissa(geom.d[r.i], np.full(n, phi_i), z)
            ha = normal_line_height(geom.d[r.i], np.full(n, phi_i), z)
            args = regime_points(r, np.full(n, t))
            ev = evaluate_conditions(
                inp,
                args[0],
                args[1],
                args[2],
                np.where(xa >= 0, 1.0, -1.0),
                args[4],
                np.where(ha >= 0, 1.0, -1.0),
                args[6],
                z_a=z,
                tol=tol,
            )
            force = (ev["g_SEPARATION"] > 0) & (ev["g_LIFTOFF"] > 0)
            return force.astype(np.float64), (ev["g_JAM"] <= 0).astype(np.float64)

        fz, wz = pred(zs)
        bands = []
        for mask, which in ((fz, 0), (wz, 1)):
            out: list[list[float]] = []
            for a, b in _runs(mask > 0.5):
                lo = zs[a] if a == 0 else _bisect_z(pred, which, zs[a - 1], zs[a])
                hi = zs[b] if b == nz - 1 else _bisect_z(pred, which, zs[b + 1], zs[b])
                out.append([float(lo), float(hi)])
            bands.append(out)
        force_bands.append(bands[0])
        wedge_bands.append(bands[1])
        if bands[0] and bands[0][-1][1] >= zs[-1]:
            f_curve[t_j] = bands[0][-1][0]
    return {
        "theta_deg": np.degrees(th).tolist(),
        "V": vv.tolist(),
        "max_V": vv.max(axis=1).tolist(),
        "z_A": inp.z_a,
        "z_A'": inp.z_a2,
        "H": h_curve.tolist(),
        "F": f_curve.tolist(),
        "force_bands": force_bands,
        "wedge_bands": wedge_bands,
        "contact_edges": edges,
        "z_scan_mm": [0.0, float(zs[-1]), z_step],
    }


def _bisect_z(pred: Any, which: int, outside: float, inside: float, xtol: float = 1e-6) -> float:
    """Boundary between a z where pred[which] is False (outside) and True (inside)."""
    a, b = outside, inside
    while abs(b - a) > xtol:
        m = 0.5 * (a + b)
        if bool(pred(np.array([m]))[which][0]):
            b = m
        else:
            a = m
    return b
