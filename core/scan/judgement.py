"""Judgement of a measured jaw against its tolerance class (DESIGN.md §4, ISO 14253-1).

Characteristics (names in docs/formats.md):

* ``lambda:R1.p`` - lambda_i of a tip: signed distance of the measured tip from the J_max tip
  along the segment, + toward the interior; limits [0, lambda_max];
* ``vertex:R1.q`` - distance of the measured toppling (R) / pushing (L) vertex from the
  class's A / A'; limit t_vertex;
* ``profile:R1`` - max distance of the filtered extracted profile of the face from the nominal
  line over the evaluated length (ISO 1101 line profile, datums D1|D2; :mod:`core.scan.form`);
  limit t_profile / 2; the fitted line's offset and tilt in its ``details``;
* ``defect:R1`` (``defect:R1#2`` ...) - a local defect (burr, chip, dent) of the face outside
  the profile zone, at least ``min_defect_mm`` in size: no limit, always nonconform, position
  and size in its ``details``;
* ``admissibility`` - Problem (1) on the measured jaw (value 1 = admissible), see
  :mod:`core.scan.pipeline`.

Decision rule (ISO 14253-1) with expanded uncertainty U (k = 2): conform if the value lies
inside the limits shrunk by U, nonconform if outside the limits widened by U, else
inconclusive. A value that could not be measured is inconclusive with its reason. Every characteristic
names its ``method`` (:data:`METHODS`): a changed definition gets a new name, so values
measured by different definitions are never mixed (SPC splits series by it).
Verdict: FAIL if any characteristic nonconforms, PASS if all conform, else INCONCLUSIVE.
(The Problem (1) result is an ``AdmissibilityResult``, never called a verdict.)
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from core.scan.fitting import FailedFit, LineFit
from core.scan.form import GAUSS_ALPHA, FaceForm
from core.scan.measurement import MeasuredJaw, MeasuredVertex
from core.scan.nominal import NominalJaw
from core.scan.uncertainty import (
    budget_entry,
    expanded,
    line_u_at,
    projected_u,
    registration_covariance,
)
from core.tolerances import DEFAULT_TOL, Tolerances

__all__ = [
    "METHODS",
    "Characteristic",
    "CharacteristicKind",
    "Decision",
    "InspectionVerdict",
    "SegmentFinding",
    "decide",
    "judge_measurement",
    "verdict_of",
]


class Decision(StrEnum):
    """ISO 14253-1 decision of one characteristic."""

    CONFORM = "conform"
    NONCONFORM = "nonconform"
    INCONCLUSIVE = "inconclusive"


class InspectionVerdict(StrEnum):
    """Overall verdict of an inspection."""

    PASS = "pass"
    FAIL = "fail"
    INCONCLUSIVE = "inconclusive"


class CharacteristicKind(StrEnum):
    """What a characteristic measures: lambda_i of a tip, the position of A / A', the line
    profile of a contact face, or Problem (1) on the measured jaw (docs/formats.md)."""

    LAMBDA = "lambda"
    VERTEX_POSITION = "vertex_position"
    PROFILE = "profile"
    DEFECT = "defect"
    ADMISSIBILITY = "admissibility"


#: The method (versioned definition) of each way a characteristic is measured (docs/formats.md).
#: ``*/fit-1`` and ``admissibility/problem1-1`` are the definitions before issue 12 (stored
#: results without a method keep them); ``profile/filtered-1`` is the filtered extracted profile
#: with the class's measurand parameters, ``lambda/tip-1`` (``vertex/tip-1``) a tip (A, A')
#: placed by its neighbouring faces when its contact face is too short to fit.
METHODS: dict[str, str] = {
    "lambda": "lambda/fit-1",
    "lambda_tip": "lambda/tip-1",
    "vertex_position": "vertex/fit-1",
    "vertex_tip": "vertex/tip-1",
    "profile_fit": "profile/fit-1",
    "profile": "profile/filtered-1",
    "defect": "defect/filtered-1",
    "admissibility": "admissibility/problem1-1",
}


def decide(value: float | None, lower: float | None, upper: float | None, U: float) -> Decision:
    """ISO 14253-1 decision of ``value`` against [lower, upper] with expanded uncertainty U.

    >>> decide(0.02, None, 0.05, 0.01).value, decide(0.07, None, 0.05, 0.01).value
    ('conform', 'nonconform')
    >>> decide(0.045, None, 0.05, 0.01).value
    'inconclusive'
    """
    if value is None or not np.isfinite(value):
        return Decision.INCONCLUSIVE
    if (lower is not None and value < lower - U) or (upper is not None and value > upper + U):
        return Decision.NONCONFORM
    if (lower is None or value >= lower + U) and (upper is None or value <= upper - U):
        return Decision.CONFORM
    return Decision.INCONCLUSIVE


@dataclass(frozen=True, slots=True)
class Characteristic:
    """One judged characteristic (DESIGN.md §4); ``reason`` says why it is inconclusive."""

    name: str
    kind: CharacteristicKind
    feature: str
    value: float | None
    lower: float | None
    upper: float | None
    U: float
    decision: Decision
    reason: str = ""
    method: str = ""
    details: dict[str, Any] | None = None
    budget: tuple[dict[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if not self.method:  # the kind's method of today's definition
            object.__setattr__(self, "method", METHODS.get(str(self.kind), f"{self.kind}/fit-1"))

    def to_dict(self) -> dict[str, Any]:
        """The issue-4 JSON row, plus ``method``, ``details`` and ``budget`` (issue 12)."""
        out: dict[str, Any] = {
            "name": self.name,
            "kind": str(self.kind),
            "feature": self.feature,
            "value": self.value,
            "lower": self.lower,
            "upper": self.upper,
            "U": self.U,
            "decision": self.decision.value,
            "reason": self.reason,
            "method": self.method,
        }
        out["details"] = dict(self.details or {})
        out["budget"] = [dict(b) for b in self.budget]
        return out


@dataclass(frozen=True, slots=True)
class SegmentFinding:
    """A measured segment in nominal order (W, mm)."""

    label: str
    p: list[float] | None
    q: list[float] | None
    lambda_p: float | None
    lambda_q: float | None
    profile_dev: float | None
    U: float | None
    rms: float | None
    n_points: int
    reason: str

    def to_dict(self) -> dict[str, Any]:
        """The issue-4 JSON row."""
        return {
            "label": self.label,
            "p": self.p,
            "q": self.q,
            "lambda_p": self.lambda_p,
            "lambda_q": self.lambda_q,
            "profile_dev": self.profile_dev,
            "U": self.U,
            "rms": self.rms,
            "n_points": self.n_points,
            "reason": self.reason,
        }


def _char(
    name: str,
    kind: CharacteristicKind,
    feature: str,
    *,
    value: float | None,
    lower: float | None,
    upper: float | None,
    U: float,
    reason: str = "",
    method: str = "",
    details: dict[str, Any] | None = None,
    budget: tuple[dict[str, Any], ...] = (),
) -> Characteristic:
    dec = decide(value, lower, upper, U)
    if value is None and not reason:
        reason = "not measured"
    return Characteristic(
        name=name, kind=kind, feature=feature, value=value, lower=lower, upper=upper,
        U=float(U), decision=dec, reason=reason, method=method or METHODS[str(kind)],
        details=details, budget=budget,
    )  # fmt: skip


def judge_measurement(
    meas: MeasuredJaw, nominal: NominalJaw, tol: Tolerances = DEFAULT_TOL
) -> tuple[list[SegmentFinding], list[Characteristic]]:
    """Per-segment findings and the geometric characteristics (lambda, vertex, profile)."""
    segs: list[SegmentFinding] = []
    chars: list[Characteristic] = []
    lam_max = nominal.lambda_max
    src = "datum" if meas.datum_u is None else meas.datum_u.source
    seen_fixed: list[np.ndarray] = []
    for k, lab in enumerate(nominal.labels()):
        fit = meas.contacts[k]
        lams: list[float | None] = [None, None]
        for end in (0, 1):
            mv = meas.vertices[k][end]
            T = nominal.segments[k, end]
            if nominal.fixed[k, end]:
                if any(np.hypot(*(T - f)) <= tol.tol_on_edge for f in seen_fixed):
                    continue
                seen_fixed.append(T)
                role = "toppling vertex A" if nominal.side == "right" else "pushing vertex A'"
                if mv.point is None or mv.cov is None:
                    chars.append(
                        _char(
                            f"vertex:{mv.label}",
                            CharacteristicKind.VERTEX_POSITION,
                            mv.label,
                            value=None,
                            lower=None,
                            upper=nominal.t_vertex,
                            U=0.0,
                            reason=f"{role}: {mv.reason}",
                        )
                    )
                    continue
                dv = mv.point - T
                dist = float(np.hypot(*dv))
                u_max = float(np.sqrt(np.linalg.eigvalsh(mv.cov).max()))
                if dist > 3.0 * u_max:
                    u = projected_u(mv.cov, dv)
                    U_v, budget = expanded(u, tol), _budget(mv, dv, src)
                else:  # a 2D deviation near 0: its length has a radial (Rayleigh) spread
                    U_v = _K_RADIAL * u_max
                    budget = _budget(mv, None, src)
                chars.append(
                    _char(
                        f"vertex:{mv.label}",
                        CharacteristicKind.VERTEX_POSITION,
                        mv.label,
                        value=dist,
                        lower=None,
                        upper=nominal.t_vertex,
                        U=U_v,
                        budget=budget,
                        details=_vertex_details(mv),
                        method=METHODS[
                            "vertex_tip" if mv.method == "neighbours" else "vertex_position"
                        ],
                    )
                )
                continue
            into = nominal.direction(k) * (1.0 if end == 0 else -1.0)
            if mv.point is None or mv.cov is None:
                chars.append(
                    _char(
                        f"lambda:{mv.label}",
                        CharacteristicKind.LAMBDA,
                        mv.label,
                        value=None,
                        lower=0.0,
                        upper=lam_max,
                        U=0.0,
                        reason=mv.reason,
                    )
                )
                continue
            lam = float((mv.point - T) @ into)
            lams[end] = lam
            U = expanded(projected_u(mv.cov, into), tol)
            lam_budget = _budget(mv, into, src)
            reason = "" if lam_max is not None else "the class is empty (no lambda_max)"
            chars.append(
                _char(
                    f"lambda:{mv.label}",
                    CharacteristicKind.LAMBDA,
                    mv.label,
                    value=lam if lam_max is not None else None,
                    lower=0.0,
                    upper=lam_max,
                    U=U,
                    reason=reason,
                    details=_vertex_details(mv),
                    budget=lam_budget,
                    method=METHODS["lambda_tip" if mv.method == "neighbours" else "lambda"],
                )
            )
        # profile of the contact face over the measured segment
        if not isinstance(fit, LineFit):
            why = fit.reason
            vs = meas.vertices[k]
            if all(v.method == "neighbours" and v.point is not None for v in vs):
                assert vs[0].point is not None and vs[1].point is not None
                length = float(np.hypot(*(vs[1].point - vs[0].point)))
                why = (
                    f"contact face {lab} too short to fit: its neighbouring faces place its ends "
                    f"{length:.2f} mm apart ({fit.reason})"
                )
            segs.append(
                SegmentFinding(
                    label=lab,
                    p=None if vs[0].point is None else [float(x) for x in vs[0].point],
                    q=None if vs[1].point is None else [float(x) for x in vs[1].point],
                    lambda_p=lams[0],
                    lambda_q=lams[1],
                    profile_dev=None,
                    U=None,
                    rms=None,
                    n_points=0,
                    reason=why,
                )
            )
            chars.append(
                _char(
                    f"profile:{lab}",
                    CharacteristicKind.PROFILE,
                    lab,
                    value=None,
                    lower=None,
                    upper=nominal.t_profile / 2,
                    U=0.0,
                    reason=why,
                )
            )
            continue
        ends = []
        for end in (0, 1):
            mv = meas.vertices[k][end]
            r = meas.rough_ends[k][end]
            ends.append(mv.point if mv.point is not None else r)
        form = meas.forms[k] if k < len(meas.forms) else None
        reason_seg = "; ".join(v.reason for v in meas.vertices[k] if v.reason)
        details: dict[str, Any] | None = None
        prof_budget: tuple[dict[str, Any], ...] = ()
        if isinstance(form, FaceForm):
            prof_value: float | None = form.value
            U_prof, prof_budget = _profile_budget(form, fit, meas, nominal, k, tol)
            method, why = METHODS["profile"], ""
            details = form.details(nominal.measurand)
        elif isinstance(form, FailedFit):
            prof_value, U_prof, method, why = None, 0.0, METHODS["profile"], form.reason
        else:  # no y coordinates: the fitted line's deviation at the ends (before issue 12)
            prof_value, U_prof = _fitted_line_profile(fit, ends, nominal, k, tol)
            method, why = METHODS["profile_fit"], ""
        segs.append(
            SegmentFinding(
                label=lab,
                p=None if ends[0] is None else [float(x) for x in ends[0]],
                q=None if ends[1] is None else [float(x) for x in ends[1]],
                lambda_p=lams[0],
                lambda_q=lams[1],
                profile_dev=prof_value,
                U=U_prof if prof_value is not None else None,
                rms=fit.rms,
                n_points=fit.n_points,
                reason="; ".join(x for x in (reason_seg, why) if x),
            )
        )
        chars.append(
            _char(
                f"profile:{lab}",
                CharacteristicKind.PROFILE,
                lab,
                value=prof_value,
                lower=None,
                upper=nominal.t_profile / 2,
                U=U_prof,
                reason=why,
                method=method,
                details=details,
                budget=prof_budget,
            )
        )
        if isinstance(form, FaceForm):
            chars.extend(_defects(form, lab, nominal, tol))

    return segs, chars


#: coverage factor of the length of a 2D normal deviation near 0 (Rayleigh, 95 %): sqrt(-2 ln 0.05)
_K_RADIAL = float(np.sqrt(-2.0 * np.log(0.05)))

_NOTES = {
    "fit": "least-squares lines (per-point sigma = max(residual rms, scanner sigma), effective "
    "independent points from the residuals' correlation length)",
    "alignment": "the alignment frame's offsets and rotation",
    "registration": "multi-view registration (per-view rigid error stated with the scanner)",
    "model": "floor for effects the statistics miss (face extent, edge rounding; tol.u_fit_floor)",
}


def _budget(
    mv: MeasuredVertex, direction: Any, source: str = "datum"
) -> tuple[dict[str, Any], ...]:
    """The budget of a value derived from a measured point: each covariance part projected on
    ``direction`` (None: its largest eigenvalue)."""
    if mv.parts is None:
        return ()
    out = []
    for name, c in mv.parts.items():
        if direction is None:
            u = float(np.sqrt(max(float(np.linalg.eigvalsh(c).max()), 0.0)))
        else:
            u = projected_u(c, direction)
        note = _NOTES[name] + (f" ({source})" if name == "alignment" else "")
        out.append(budget_entry(name, u, note))
    return tuple(out)


def _profile_budget(
    form: FaceForm, fit: LineFit, meas: MeasuredJaw, nominal: NominalJaw, k: int, tol: Tolerances
) -> tuple[float, tuple[dict[str, Any], ...]]:
    """U of a filtered profile value and its budget (docs/inspection.md §5)."""
    n0 = nominal.outward_normal(k)
    sigma = nominal.scanner_sigma
    u_fit = line_u_at(fit, form.point, sigma, corr_length=meas.corr_length, depth=meas.depth)
    u_al = 0.0 if meas.datum_u is None else projected_u(meas.datum_u.covariance(form.point), n0)
    pivot = form.point if meas.datum_u is None else meas.datum_u.pivot
    reg = registration_covariance(
        nominal.registration_error, form.point, pivot, 0.5 * nominal.extent()
    )
    u_reg = projected_u(reg, n0)
    # correlated noise also averages less inside the filter's footprint (2 alpha² lc ls mm²)
    mp = nominal.measurand
    footprint = 2.0 * GAUSS_ALPHA**2 * mp.cutoff_mm * mp.section_cutoff_mm
    infl = float(np.sqrt(1.0 + form.n_eff * 2.0 * np.pi * meas.corr_length**2 / footprint))
    u_filt, bias = form.u_filter * infl, form.bias * infl
    comps = [
        budget_entry("fit", u_fit, _NOTES["fit"] + ", at the profile's maximum"),
        budget_entry(
            "alignment",
            u_al,
            _NOTES["alignment"]
            + f" ({'datum' if meas.datum_u is None else meas.datum_u.source}), along the face normal",
        ),
        budget_entry("registration", u_reg, _NOTES["registration"]),
        budget_entry(
            "filter",
            u_filt,
            f"scanner noise left by the filter ({form.n_eff:.0f} effective points)",
        ),
        budget_entry(
            "sampling",
            form.u_sampling,
            "the grid of the filter and the evaluated length's ends (the maximum of a tilted face)",
        ),
        budget_entry("model", tol.u_fit_floor, _NOTES["model"]),
        budget_entry(
            "filter-maximum",
            bias,
            "the largest of the filtered noise over the face (an uncorrected bias, added to U)",
            "bias",
        ),
    ]
    u_c = float(np.sqrt(sum(c["u"] ** 2 for c in comps if c["type"] == "standard")))
    return expanded(u_c, tol) + bias, tuple(comps)


def _vertex_details(mv: MeasuredVertex) -> dict[str, Any]:
    assert mv.point is not None
    return {"point": [float(mv.point[0]), float(mv.point[1])], "vertex_method": mv.method}


def _fitted_line_profile(
    fit: LineFit, ends: list[Any], nominal: NominalJaw, k: int, tol: Tolerances
) -> tuple[float, float]:
    """``profile/fit-1``: the fitted line's largest normal deviation at the measured ends."""
    p0, n0 = nominal.segments[k, 0], nominal.outward_normal(k)
    best_dev, best_u = 0.0, 0.0
    for w in ends:
        if w is None:
            continue
        wl = fit.point_at(float(fit.along(w)[0]))
        dev = float((wl - p0) @ n0)
        u = float(np.hypot(line_u_at(fit, wl, nominal.scanner_sigma), tol.u_fit_floor))
        if abs(dev) >= abs(best_dev):
            best_dev, best_u = dev, u
    return abs(best_dev), expanded(best_u, tol)


def _defects(
    form: FaceForm, lab: str, nominal: NominalJaw, tol: Tolerances
) -> list[Characteristic]:
    """One nonconforming ``defect:<face>`` characteristic per local defect (largest first)."""
    out: list[Characteristic] = []
    for i, d in enumerate(form.defects):
        what = "burr" if d.height > 0 else "dent or chip"
        reason = (
            f"{what} {abs(d.height):.3f} mm {'proud of' if d.height > 0 else 'below'} the fitted "
            f"face, {d.length:.1f} x {d.width:.1f} mm ({d.area:.1f} mm²) at {d.t:.1f} mm from "
            f"{lab}.p, y = {d.y:.1f} mm: {d.deviation:.3f} mm from the nominal, outside the "
            f"{nominal.t_profile:g} mm profile zone"
        )
        out.append(
            Characteristic(
                name=f"defect:{lab}" + ("" if i == 0 else f"#{i + 1}"),
                kind=CharacteristicKind.DEFECT,
                feature=lab,
                value=abs(d.height),
                lower=None,
                upper=None,
                U=expanded(float(np.hypot(form.u_filter, tol.u_fit_floor)), tol),
                budget=(
                    budget_entry("filter", form.u_filter, "scanner noise left by the filter"),
                    budget_entry("model", tol.u_fit_floor, _NOTES["model"]),
                ),
                decision=Decision.NONCONFORM,
                reason=reason,
                method=METHODS["defect"],
                details={"kind": what, "min_defect_mm": nominal.measurand.min_defect_mm}
                | d.to_dict(),
            )
        )
    return out


def verdict_of(chars: list[Characteristic]) -> InspectionVerdict:
    """FAIL if any nonconforms, PASS if all conform, else INCONCLUSIVE (DESIGN.md §4)."""
    decisions = {c.decision for c in chars}
    if Decision.NONCONFORM in decisions:
        return InspectionVerdict.FAIL
    if decisions == {Decision.CONFORM}:
        return InspectionVerdict.PASS
    return InspectionVerdict.INCONCLUSIVE
