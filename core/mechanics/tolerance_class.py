"""Problem (2): the tolerance class [J_min, J_max] (MECHANICS.md §10, DESIGN.md §4).

Tip motion: every tip (endpoint not coinciding with the used A on jaw R / A' on jaw L)
moves by one common lambda along its segment toward the other endpoint; A, A' and the
plates (J_max's resolved plates) stay.

Nesting lemma (§10): J(lambda) ⊆ J(lambda') for lambda >= lambda', so toppling, pushing
and initiation are independent of lambda, trajectory clearance and EPS_FINAL are monotone
non-decreasing and form closure monotone non-increasing. Hence, if J_max is admissible,

    admissible(J(lambda))  <=>  FC(lambda) and LENGTH(lambda),
    lambda_len = min_s (L_s - l_min) / n_s,   lambda_max = min(lambda_FC, lambda_len).

Algorithm: test FC at lambda_len - tau_lambda; if it holds, lambda_max = lambda_len
(binding ``LENGTH(<label>)``), else bisect FC on [0, lambda_len] to tau_lambda (binding
``FORM_CLOSURE``; lambda_max is the upper end of the final bracket, a supremum never
attained). J_min = J(lambda_max - tau_lambda) is re-checked as a standalone design (its
segments, J_max's plates explicit, contacts undeclared): it must be admissible and
identify the same A, A'. If J_max is not admissible the class is empty: lambda_max is
None and the FC + length bound is reported as ``lambda_fc_length_diagnostic`` only.

The class file (``to_dict``) is format ``jawqc.tolerance-class/1``; its ``revision`` is
the sha256 of the canonical JSON (sorted keys, no whitespace, UTF-8, no NaN) of every
other field except the optional labels ``part_name`` and ``design_name``: they name the class
for reports, are not inputs of Problem (2) and do not change what an inspection is judged
against, so labelling or renaming keeps the revision (docs/decisions.md). ``from_dict``
verifies the revision; files without the labels read as before.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from core.errors import ClassFileError, DesignError, GeometryError
from core.mechanics._recheck import RecheckOutcome, recheck_class
from core.mechanics.admissibility import AdmissibilityResult, check_admissible
from core.mechanics.closure import FormClosureResult, form_closure
from core.mechanics.design import Design, JawSpec, Plate, PlateSpec, design_to_dict, parse_design
from core.mechanics.geometry import PartGeometry
from core.mechanics.validation import SIDES, ValidatedDesign, validate_design
from core.tolerances import DEFAULT_MEASURAND, DEFAULT_TOL, MeasurandParams, Tolerances
from core.typed import Side, Vec2, readonly

__all__ = [
    "CLASS_FORMAT",
    "LABEL_KEYS",
    "BindingKind",
    "ClassSegment",
    "ToleranceClass",
    "canonical_json",
    "class_revision",
    "jaw_at_lambda",
    "tolerance_class",
]

CLASS_FORMAT = "jawqc.tolerance-class/1"


class BindingKind(StrEnum):
    """What bounds lambda_max (MECHANICS.md §10 as amended by issue 10, docs/errata.md 10.2).

    ``binding`` is ``"LENGTH(<segment>)"``, ``"FORM_CLOSURE"`` or ``"RECHECK"`` (the dense
    re-check of the class's promise found a failing J(lambda) below min(lambda_FC, lambda_len)).
    """

    LENGTH = "LENGTH"
    FORM_CLOSURE = "FORM_CLOSURE"
    RECHECK = "RECHECK"

    @classmethod
    def of(cls, binding: str) -> BindingKind:
        """The kind of a binding string (``"LENGTH(R1)"`` -> LENGTH); ValueError otherwise."""
        if binding.startswith("LENGTH(") and binding.endswith(")") and len(binding) > 8:
            return cls.LENGTH
        return cls(binding)


_ROLE_OF_SIDE = {"right": "toppling", "left": "pushing"}


@dataclass(frozen=True, slots=True, eq=False)
class ClassSegment:
    """One accessible segment of the class (J_max, snapped onto its edge, §1.4).

    label : "R1", "L2", ... side : jaw. edge : 0-based part edge index.
    p, q : (2,) J_max endpoints in W at the final grasp, mm.
    roles : roles of p and q, each "toppling", "pushing" or "tip".
    normal : (2,) inward unit normal n_i(theta_f) of the edge.
    """

    label: str
    side: Side
    edge: int
    p: Vec2
    q: Vec2
    roles: tuple[str, str]
    normal: Vec2

    @property
    def length(self) -> float:
        """L_s, mm."""
        return float(np.hypot(*(self.q - self.p)))

    @property
    def n_tips(self) -> int:
        """n_s: number of tips (0, 1 or 2)."""
        return sum(r == "tip" for r in self.roles)

    def at(self, lam: float) -> tuple[Vec2, Vec2]:
        """Endpoints of J(lam): each tip moved by lam toward the other endpoint (mm)."""
        u = (self.q - self.p) / self.length
        p = self.p + lam * u if self.roles[0] == "tip" else self.p
        q = self.q - lam * u if self.roles[1] == "tip" else self.q
        return p, q

    def length_bound(self, min_length: float) -> float:
        """(L_s - l_min) / n_s (inf without tips), mm."""
        return math.inf if self.n_tips == 0 else (self.length - min_length) / self.n_tips

    def to_dict(self) -> dict[str, Any]:
        return {
            "label": self.label,
            "side": self.side,
            "edge": f"e{self.edge + 1}",
            "p": self.p.tolist(),
            "q": self.q.tolist(),
            "roles": list(self.roles),
            "length_mm": self.length,
        }


def _class_segments(
    vd: ValidatedDesign, contacts: tuple[Vec2 | None, Vec2 | None], tol: Tolerances
) -> tuple[ClassSegment, ...]:
    geom = vd.geometry
    if geom is None:
        raise GeometryError("the design did not pass part validation: no segments to tolerance")
    vf = geom.final_vertices()
    out: list[ClassSegment] = []
    for side, contact in zip(SIDES, contacts, strict=True):
        for s in vd.segments.get(side, ()):
            if s.edge < 0:
                raise GeometryError(f"segment {s.label} is not on a part edge")
            a, b = vf[s.edge], vf[(s.edge + 1) % geom.n]
            u = (b - a) / np.linalg.norm(b - a)
            roles = tuple(
                _ROLE_OF_SIDE[side]
                if contact is not None and float(np.hypot(*(pt - contact))) <= tol.tol_on_edge
                else "tip"
                for pt in (s.p, s.q)
            )
            out.append(
                ClassSegment(
                    label=s.label,
                    side=side,
                    edge=s.edge,
                    p=readonly(s.p),
                    q=readonly(s.q),
                    roles=(roles[0], roles[1]),
                    normal=readonly([-u[1], u[0]]),
                )
            )
    return tuple(out)


def _fc_at(
    segments: tuple[ClassSegment, ...], geom: PartGeometry, lam: float, tol: Tolerances
) -> FormClosureResult:
    pts, nrm = [], []
    for s in segments:
        p, q = s.at(lam)
        pts.extend([p, q])
        nrm.extend([s.normal, s.normal])
    return form_closure(np.array(pts), np.array(nrm), geom.rho, tol)


@dataclass(frozen=True, slots=True)
class _Bound:
    value: float | None
    binding: str | None
    lambda_len: float | None
    length_bounds: dict[str, float]


def _fc_length_bound(
    segments: tuple[ClassSegment, ...],
    geom: PartGeometry,
    min_length: float,
    tol: Tolerances,
    fc_at_zero: bool | None = None,
) -> _Bound:
    """min(lambda_FC, lambda_len) by the §10 algorithm.

    ``fc_at_zero``: the FC verdict of J_max when already known (Problem (1) computed it).
    """
    bounds = {s.label: s.length_bound(min_length) for s in segments if s.n_tips > 0}
    if not bounds:
        raise GeometryError("the design has no tips: lambda is unbounded")
    label = min(bounds, key=lambda k: bounds[k])
    lam_len = bounds[label]
    if fc_at_zero is None:
        fc_at_zero = _fc_at(segments, geom, 0.0, tol).ok
    if not fc_at_zero:
        return _Bound(0.0, "FORM_CLOSURE", lam_len, bounds)
    probe = max(lam_len - tol.tau_lambda, 0.0)
    if _fc_at(segments, geom, probe, tol).ok:
        return _Bound(lam_len, f"LENGTH({label})", lam_len, bounds)
    lo, hi = 0.0, probe  # FC(lo) holds, FC(hi) fails
    while hi - lo > tol.tau_lambda:
        mid = 0.5 * (lo + hi)
        if _fc_at(segments, geom, mid, tol).ok:
            lo = mid
        else:
            hi = mid
    return _Bound(hi, "FORM_CLOSURE", lam_len, bounds)


def _explicit_plate(plate: Plate) -> PlateSpec:
    return PlateSpec(
        x_front=plate.x_front,
        thickness=plate.thickness,
        z_lo=plate.z_lo,
        z_hi=plate.z_hi,
        depth=plate.depth,
    )


def _design_at(
    base: Design,
    segments: tuple[ClassSegment, ...],
    plates: dict[Side, PlateSpec | None],
    lam: float,
    contacts: tuple[Vec2 | None, Vec2 | None] | None,
) -> Design:
    jaws: dict[Side, JawSpec] = {}
    for side in SIDES:
        segs = []
        for s in segments:
            if s.side != side:
                continue
            p, q = s.at(lam)
            if s.n_tips and s.length - s.n_tips * lam <= 0.0:
                raise GeometryError(
                    f"segment {s.label} vanishes at lambda = {lam} mm (length {s.length} mm, "
                    f"{s.n_tips} tip(s))"
                )
            segs.append([p, q])
        arr = np.array(segs, dtype=np.float64).reshape(-1, 2, 2)
        arr.setflags(write=False)
        jaws[side] = JawSpec(side=side, segments=arr, plate=plates[side])
    top = None if contacts is None or contacts[0] is None else readonly(contacts[0])
    push = None if contacts is None or contacts[1] is None else readonly(contacts[1])
    return Design(
        part=base.part,
        right=jaws["right"],
        left=jaws["left"],
        toppling_vertex=top,
        pushing_vertex=push,
        min_contact_length=base.min_contact_length,
    )


def _same_point(a: Vec2 | None, b: Vec2 | None, tol: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return float(np.hypot(*(np.asarray(a) - np.asarray(b)))) <= tol


def canonical_json(doc: Any) -> str:
    """Canonical JSON: sorted keys, no whitespace, UTF-8, NaN/inf rejected."""
    return json.dumps(
        doc, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


#: Optional keys of the class file that label it and are not hashed into the revision.
LABEL_KEYS = ("part_name", "design_name")


def class_revision(content: Mapping[str, Any]) -> str:
    """sha256 hex of the canonical JSON of the class content (every field but ``revision``
    and the labels ``part_name``, ``design_name``)."""
    body = {k: v for k, v in content.items() if k != "revision" and k not in LABEL_KEYS}
    return hashlib.sha256(canonical_json(body).encode("utf-8")).hexdigest()


@dataclass(frozen=True, slots=True, eq=False)
class ToleranceClass:
    """The tolerance class [J_min, J_max] of a design (MECHANICS.md §10, DESIGN.md §4).

    Attributes
    ----------
    design : Design
        J_max: endpoints snapped onto their edges (§1.4), plates resolved explicitly, and
        the used A, A' declared (when both are defined).
    toppling_vertex, pushing_vertex : (2,) mm or None
        A (jaw R) and A' (jaw L) used by the class.
    lambda_max : float | None
        mm; None when J_max is not admissible (empty class).
    binding : str | None
        ``"LENGTH(R1)"``-style or ``"FORM_CLOSURE"``; None with lambda_max.
    lambda_fc_length_diagnostic : float | None
        FC + length bound when J_max is not admissible (labelled diagnostic), else None.
    diagnostic_binding : str | None
        Binding constraint of the diagnostic bound.
    j_min : Design | None
        J(lambda_max - tau_lambda): its segments, J_max's plates explicit, contacts undeclared.
    j_min_check : dict | None
        ``{"admissible", "failures", "same_contacts", "toppling", "pushing"}`` of the
        standalone re-check of J_min (§10 self-check).
    segments : tuple of ClassSegment
        The J_max segments with endpoint roles and edge normals.
    length_bounds : dict
        label -> (L_s - l_min) / n_s, mm (segments with tips).
    t_vertex, t_profile, scanner_sigma : float
        mm; inspection limits and the scanner's stated 1-sigma accuracy (DESIGN.md §4-§5).
    tau_lambda : float
        mm; resolution of lambda_max and offset of J_min.
    check : AdmissibilityResult
        Problem (1) on J_max.
    revision : str
        sha256 hex of the canonical JSON of the class content.
    part_name, design_name : str | None
        Labels for reports (``jawqc tolerance --part-name --design-name``); not hashed.
    recheck : RecheckOutcome | None
        The invariant re-check of this computation (``core.mechanics._recheck``); None for a
        class read from a file (the file keeps ``j_min_check["recheck"]`` when it lowered
        lambda_max). Not hashed.
    measurand : MeasurandParams | None
        The measurand parameters (profile filter and cut-offs, end trim, minimum defect size)
        when the class states them (``limits.measurand``, hashed); None = a class without
        them, judged with ``core.tolerances.DEFAULT_MEASURAND`` (:attr:`measurand_params`).
    """

    design: Design
    toppling_vertex: Vec2 | None
    pushing_vertex: Vec2 | None
    lambda_max: float | None
    binding: str | None
    lambda_fc_length_diagnostic: float | None
    diagnostic_binding: str | None
    j_min: Design | None
    j_min_check: dict[str, Any] | None
    segments: tuple[ClassSegment, ...]
    length_bounds: dict[str, float]
    t_vertex: float
    t_profile: float
    scanner_sigma: float
    tau_lambda: float
    check: AdmissibilityResult
    revision: str = field(default="")
    part_name: str | None = None
    design_name: str | None = None
    recheck: RecheckOutcome | None = None
    measurand: MeasurandParams | None = None

    @property
    def measurand_params(self) -> MeasurandParams:
        """The measurand parameters the class is judged with (stated, else the defaults)."""
        return DEFAULT_MEASURAND if self.measurand is None else self.measurand

    @property
    def admissible(self) -> bool:
        """J_max is admissible (the class is not empty)."""
        return bool(self.check.admissible)

    @property
    def binding_kind(self) -> BindingKind | None:
        """``binding`` as a BindingKind (None for an empty class)."""
        return None if self.binding is None else BindingKind.of(self.binding)

    @property
    def self_check_ok(self) -> bool | None:
        """The §10 self-check (amended, issue 10 item 2): J_min is admissible with the class's
        A, A' and the invariant re-check passed at lambda_max. None for an empty class."""
        rc = self.j_min_check
        if rc is None:
            return None
        ok = bool(rc.get("admissible")) and bool(rc.get("same_contacts"))
        if self.recheck is not None:
            return ok and self.recheck.ok
        node = rc.get("recheck")
        return ok and (node is None or bool(node.get("ok")))

    @property
    def self_check_reason(self) -> str | None:
        """One line naming the failed self-check, None when it passed (or the class is empty)."""
        if self.self_check_ok is not False:
            return None
        rc = self.j_min_check or {}
        node = rc.get("recheck") or {}
        if node and not node.get("ok"):
            fail = node.get("first_failure") or {}
            codes = ", ".join(fail.get("failures") or ["CONTACT_MISMATCH"])
            return (
                f"self-check failed: J(lambda) is still not admissible with the class's A, A' "
                f"below lambda_max = {self.lambda_max} mm (first failure: {codes} at "
                f"lambda = {fail.get('lambda')} mm)"
            )
        return (
            f"self-check failed: J_min is not admissible with the class's A, A' (failures "
            f"{rc.get('failures')}, same contacts {rc.get('same_contacts')})"
        )

    def content(self) -> dict[str, Any]:
        """The class content (everything the revision hashes)."""

        def pt(v: Vec2 | None) -> list[float] | None:
            return None if v is None else [float(v[0]), float(v[1])]

        limits: dict[str, Any] = {"t_vertex": self.t_vertex, "t_profile": self.t_profile}
        if self.measurand is not None:  # absent in classes that do not state them
            limits["measurand"] = self.measurand.to_dict()
        return {
            "format": CLASS_FORMAT,
            "design": design_to_dict(self.design),
            "toppling_vertex": pt(self.toppling_vertex),
            "pushing_vertex": pt(self.pushing_vertex),
            "admissible": self.admissible,
            "failures": list(self.check.failures),
            "lambda_max": self.lambda_max,
            "binding": self.binding,
            "lambda_fc_length_diagnostic": self.lambda_fc_length_diagnostic,
            "diagnostic_binding": self.diagnostic_binding,
            "length_bounds": dict(self.length_bounds),
            "segments": [s.to_dict() for s in self.segments],
            "j_min": None if self.j_min is None else design_to_dict(self.j_min),
            "j_min_check": self.j_min_check,
            "limits": limits,
            "scanner_sigma": self.scanner_sigma,
            "tau_lambda": self.tau_lambda,
        }

    def to_dict(self) -> dict[str, Any]:
        """The class file: ``content()`` plus ``"revision"`` and the labels that are set."""
        out = self.content()
        out["revision"] = self.revision
        for key in LABEL_KEYS:
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        return out

    def labelled(
        self, *, part_name: str | None = None, design_name: str | None = None
    ) -> ToleranceClass:
        """The same class (same revision) with the report labels set (None keeps a label)."""
        return dataclasses.replace(
            self,
            part_name=self.part_name if part_name is None else part_name,
            design_name=self.design_name if design_name is None else design_name,
        )

    @classmethod
    def from_dict(
        cls, doc: Mapping[str, Any] | str | bytes, tol: Tolerances = DEFAULT_TOL
    ) -> ToleranceClass:
        """Read a class file; verify format and revision.

        Problem (1) on the stored J_max is re-run to fill ``check`` (a few ms).

        Raises
        ------
        ClassFileError
            Not JSON, wrong format tag, missing/unknown keys, malformed designs, or a
            revision that does not match the content.
        """
        if isinstance(doc, str | bytes):
            try:
                doc = json.loads(doc)
            except (json.JSONDecodeError, UnicodeDecodeError) as exc:
                raise ClassFileError(f"not JSON: {exc}") from None
        if not isinstance(doc, Mapping):
            raise ClassFileError("a class file must be a JSON object")
        if doc.get("format") != CLASS_FORMAT:
            raise ClassFileError(
                f"format must be {CLASS_FORMAT!r}, got {doc.get('format')!r}", "/format"
            )
        expected = set(_EMPTY_KEYS)
        keys = set(doc) - set(LABEL_KEYS)
        for key in LABEL_KEYS:
            if key in doc and not (isinstance(doc[key], str) and doc[key].strip()):
                raise ClassFileError(f"{key} must be a non-empty string", f"/{key}")
        if keys != expected:
            extra, missing = sorted(keys - expected), sorted(expected - keys)
            raise ClassFileError(f"unknown keys {extra}, missing keys {missing}")
        try:
            rev_ok = class_revision(doc) == doc["revision"]
        except (TypeError, ValueError) as exc:
            raise ClassFileError(f"content is not canonical JSON: {exc}") from None
        if not rev_ok:
            raise ClassFileError("revision does not match the content (file altered?)", "/revision")
        try:
            j_max = parse_design(doc["design"])
            j_min = None if doc["j_min"] is None else parse_design(doc["j_min"])
        except ClassFileError:
            raise
        except DesignError as exc:
            raise ClassFileError(f"malformed design: {exc}") from None
        try:
            check = check_admissible(j_max, tol)
            vd = check.validation
            contacts = (_opt_pt(doc["toppling_vertex"]), _opt_pt(doc["pushing_vertex"]))
            segments = _segments_from_doc(doc["segments"], vd.geometry)
            limits = doc["limits"]
            if set(limits) - {"t_vertex", "t_profile", "measurand"}:
                raise ClassFileError(f"unknown limits {sorted(set(limits))}", "/limits")
            measurand = None
            if "measurand" in limits:
                try:
                    measurand = MeasurandParams.from_dict(limits["measurand"])
                except ValueError as exc:
                    raise ClassFileError(str(exc), "/limits/measurand") from None
            out = cls(
                design=j_max,
                toppling_vertex=contacts[0],
                pushing_vertex=contacts[1],
                lambda_max=_opt_float(doc["lambda_max"]),
                binding=doc["binding"],
                lambda_fc_length_diagnostic=_opt_float(doc["lambda_fc_length_diagnostic"]),
                diagnostic_binding=doc["diagnostic_binding"],
                j_min=j_min,
                j_min_check=doc["j_min_check"],
                segments=segments,
                length_bounds={str(k): float(v) for k, v in doc["length_bounds"].items()},
                t_vertex=float(limits["t_vertex"]),
                t_profile=float(limits["t_profile"]),
                scanner_sigma=float(doc["scanner_sigma"]),
                tau_lambda=float(doc["tau_lambda"]),
                check=check,
                revision=str(doc["revision"]),
                part_name=doc.get("part_name"),
                design_name=doc.get("design_name"),
                measurand=measurand,
            )
        except ClassFileError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ClassFileError(f"malformed class content: {exc!r}") from None
        if out.to_dict() != dict(doc):
            raise ClassFileError("class content does not round-trip (non-canonical values)")
        return out


_EMPTY_KEYS = (
    "format",
    "design",
    "toppling_vertex",
    "pushing_vertex",
    "admissible",
    "failures",
    "lambda_max",
    "binding",
    "lambda_fc_length_diagnostic",
    "diagnostic_binding",
    "length_bounds",
    "segments",
    "j_min",
    "j_min_check",
    "limits",
    "scanner_sigma",
    "tau_lambda",
    "revision",
)


def _segments_from_doc(entries: Any, geom: PartGeometry | None) -> tuple[ClassSegment, ...]:
    """ClassSegments exactly as stored (no re-snapping, so the file round-trips bit for bit)."""
    out: list[ClassSegment] = []
    for e in entries:
        if geom is None:
            raise ValueError("segments given for a part that does not validate")
        edge = int(str(e["edge"]).removeprefix("e")) - 1
        if not 0 <= edge < geom.n:
            raise ValueError(f"edge {e['edge']!r} is not an edge of the part")
        vf = geom.final_vertices()
        a, b = vf[edge], vf[(edge + 1) % geom.n]
        u = (b - a) / np.linalg.norm(b - a)
        roles = tuple(str(r) for r in e["roles"])
        if len(roles) != 2 or not set(roles) <= {"toppling", "pushing", "tip"}:
            raise ValueError(f"bad roles {roles!r}")
        side = e["side"]
        if side not in SIDES:
            raise ValueError(f"bad side {side!r}")
        out.append(
            ClassSegment(
                label=str(e["label"]),
                side=side,
                edge=edge,
                p=readonly([float(x) for x in e["p"]]),
                q=readonly([float(x) for x in e["q"]]),
                roles=(roles[0], roles[1]),
                normal=readonly([-u[1], u[0]]),
            )
        )
    return tuple(out)


def _opt_pt(v: Any) -> Vec2 | None:
    return None if v is None else readonly([float(v[0]), float(v[1])])


def _opt_float(v: Any) -> float | None:
    return None if v is None else float(v)


def tolerance_class(
    design: Design,
    *,
    t_vertex: float = 0.10,
    t_profile: float = 0.10,
    scanner_sigma: float = DEFAULT_TOL.scanner_sigma,
    measurand: MeasurandParams | None = None,
    tol: Tolerances = DEFAULT_TOL,
) -> ToleranceClass:
    """Problem (2): lambda_max, its binding constraint and J_min (MECHANICS.md §10).

    Parameters
    ----------
    design : Design
        Nominal J_max (contacts declared or identified).
    t_vertex, t_profile : float, mm
        Inspection limits stored with the class (DESIGN.md §4).
    scanner_sigma : float, mm
        Scanner's stated 1-sigma accuracy stored with the class (DESIGN.md §5).
    measurand : MeasurandParams | None
        Measurand parameters stated by the class (hashed into the revision); None leaves them
        out (the class is judged with the defaults, and its revision is as before issue 12).
    tol : Tolerances
        ``tau_lambda`` and everything Problem (1) uses.

    Returns
    -------
    ToleranceClass
        With ``lambda_max = None`` when J_max is not admissible (its failures in ``check``).
    """
    for name, val in (
        ("t_vertex", t_vertex),
        ("t_profile", t_profile),
        ("scanner_sigma", scanner_sigma),
    ):
        if not (math.isfinite(val) and val >= 0.0):
            raise DesignError(f"{name} must be a finite length >= 0, got {val!r}")
    tol = tol.for_vertices(design.part.vertices)  # lengths relative to the part (issue 10)
    if measurand is not None:
        try:
            measurand.check()
        except ValueError as exc:
            raise DesignError(str(exc)) from None
    check = check_admissible(design, tol)
    vd = check.validation
    contacts: tuple[Vec2 | None, Vec2 | None] = tuple(check.contacts_used)  # type: ignore[assignment]
    plates: dict[Side, PlateSpec | None] = {}
    for side in SIDES:
        plate = vd.plates.get(side)
        plates[side] = (
            _explicit_plate(plate)
            if plate is not None
            else (design.right if side == "right" else design.left).plate
        )
    segments: tuple[ClassSegment, ...] = ()
    bound: _Bound | None = None
    if vd.geometry is not None and vd.segments and all(c is not None for c in contacts):
        segments = _class_segments(vd, contacts, tol)
        if all(s.length > 0.0 for s in segments) and any(s.n_tips for s in segments):
            fc0 = None if check.form_closure is None else bool(check.form_closure.ok)
            bound = _fc_length_bound(segments, vd.geometry, design.min_contact_length, tol, fc0)
    declared = contacts if all(c is not None for c in contacts) else None
    j_max = _design_at(design, segments, plates, 0.0, declared) if segments else design
    lambda_max = binding = diag = diag_binding = None
    j_min: Design | None = None
    j_min_check: dict[str, Any] | None = None
    outcome: RecheckOutcome | None = None
    if check.admissible and bound is not None:
        lambda_max, binding = bound.value, bound.binding
        assert lambda_max is not None
        unchecked = lambda_max

        def standalone(lam: float) -> Design:
            return _design_at(design, segments, plates, lam, None)

        outcome = recheck_class(standalone, segments, contacts, lambda_max, tol)  # type: ignore[arg-type]
        if outcome.lowered:
            lambda_max, binding = outcome.lambda_max, BindingKind.RECHECK.value
        j_min = standalone(max(lambda_max - tol.tau_lambda, 0.0))
        rc = check_admissible(j_min, tol)
        used = tuple(rc.contacts_used)
        same = all(_same_point(u, c, tol.tol_on_edge) for u, c in zip(used, contacts, strict=True))
        j_min_check = {
            "admissible": bool(rc.admissible),
            "failures": list(rc.failures),
            "same_contacts": bool(same),
            "toppling": None if used[0] is None else [float(x) for x in used[0]],
            "pushing": None if used[1] is None else [float(x) for x in used[1]],
        }
        if outcome.lowered:  # only then: unaffected classes keep their content and revision
            j_min_check["recheck"] = outcome.to_dict(unchecked)
    elif bound is not None:
        diag, diag_binding = bound.value, bound.binding
    out = ToleranceClass(
        design=j_max,
        toppling_vertex=None if contacts[0] is None else readonly(contacts[0]),
        pushing_vertex=None if contacts[1] is None else readonly(contacts[1]),
        lambda_max=lambda_max,
        binding=binding,
        lambda_fc_length_diagnostic=diag,
        diagnostic_binding=diag_binding,
        j_min=j_min,
        j_min_check=j_min_check,
        segments=segments,
        length_bounds={} if bound is None else bound.length_bounds,
        t_vertex=float(t_vertex),
        t_profile=float(t_profile),
        scanner_sigma=float(scanner_sigma),
        tau_lambda=float(tol.tau_lambda),
        check=check,
        recheck=outcome,
        measurand=measurand,
    )
    return _with_revision(out)


def _with_revision(tc: ToleranceClass) -> ToleranceClass:
    rev = class_revision(tc.content())
    return ToleranceClass(
        **{**{f: getattr(tc, f) for f in tc.__dataclass_fields__}, "revision": rev}
    )


def jaw_at_lambda(
    tclass_or_design: ToleranceClass | Design,
    lam: float,
    *,
    declare_contacts: bool = True,
    tol: Tolerances = DEFAULT_TOL,
) -> Design:
    """J(lambda): every tip moved by ``lam`` mm along its segment, A and A' fixed (§10).

    Parameters
    ----------
    tclass_or_design : ToleranceClass | Design
        A class (its J_max, plates and contacts) or a design (contacts declared or, if
        not, identified by Problem (1); its plates resolved explicitly).
    lam : float, mm
        lambda >= 0 (Lemma 2: lambda < 0 would extend segments beyond J_max).
    declare_contacts : bool
        Declare A, A' in the returned design (False: as for the J_min re-check).

    Raises
    ------
    GeometryError
        lam < 0, a segment would vanish (n_s lam >= L_s), or the contacts are undefined.
    """
    if not (math.isfinite(lam) and lam >= 0.0):
        raise GeometryError(f"lambda must be finite and >= 0, got {lam!r}")
    base_design = (
        tclass_or_design.design
        if isinstance(tclass_or_design, ToleranceClass)
        else tclass_or_design
    )
    tol = tol.for_vertices(base_design.part.vertices)  # lengths relative to the part (issue 10)
    if isinstance(tclass_or_design, ToleranceClass):
        tc = tclass_or_design
        contacts = (tc.toppling_vertex, tc.pushing_vertex)
        segments = tc.segments
        base = tc.design
        plates: dict[Side, PlateSpec | None] = {"right": base.right.plate, "left": base.left.plate}
    else:
        base = tclass_or_design
        vd = validate_design(base, tol)
        if base.toppling_vertex is not None and base.pushing_vertex is not None:
            contacts = (base.toppling_vertex, base.pushing_vertex)
        else:
            contacts = tuple(check_admissible(base, tol).contacts_used)  # type: ignore[assignment]
        if any(c is None for c in contacts) or vd.geometry is None:
            raise GeometryError("the toppling/pushing vertices of this design are undefined")
        segments = _class_segments(vd, contacts, tol)
        plates = {
            s: (_explicit_plate(p) if (p := vd.plates.get(s)) is not None else None) for s in SIDES
        }
    if any(c is None for c in contacts) or not segments:
        raise GeometryError("the class has no toppling/pushing vertices or no segments")
    return _design_at(base, segments, plates, lam, contacts if declare_contacts else None)
