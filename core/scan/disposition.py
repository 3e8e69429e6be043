"""Disposition of a failed inspection: what to do with each nonconforming characteristic.

Input is the published inspection result (``InspectionResult.to_dict()``, docs/formats.md) and
the nominal jaw of its class, so a stored result is dispositioned exactly as a fresh one. Every
action follows from the geometry of the measured jaw against J_max (DESIGN.md §2, §4) and from
Problem (1) on the measured jaw (the result's ``admissibility`` tree):

* ``rework`` - **material in excess**: a contact face proud of its profile zone (remove the
  excess from that face), a tip or A / A' beyond its J_max position along its face (cut back
  the horizontal face through it). The amounts are stated: the least removal after which the
  characteristic conforms under ISO 14253-1 (limit shrunk by U) and the removal to the
  manufacturing target (the nominal line; J(lambda_max / 2) for a tip).
* ``remachine_or_scrap`` - **material missing beyond the class**: a face below its zone, a
  tip past lambda_max (the face is too short), A / A' moved into the material. Metal cannot
  be put back: re-machine (replace) the module or scrap the jaw.
* ``concession`` - **functional concession**: a lambda or vertex-position limit fails, but
  the measured jaw is admissible by Problem (1) *and* identifies the class's A, A' (the
  ``admissibility`` characteristic conforms). The evidence (identified contacts, form-closure
  and pushing margins, the segment's measured length) is given for an engineer to sign. A
  profile or defect nonconformity is never conceded: Problem (1) does not model normal
  deviations of the faces (DESIGN.md §4).

The ``admissibility`` characteristic itself is never conceded (it is the functional test):
when every other action is a rework it says "re-inspect after the rework", otherwise
re-machine or scrap. The overall disposition is the worst action (re-machine/scrap > rework >
concession). Inconclusive characteristics are listed in ``remeasure``.

Conventions: W frame (x toward jaw R, z up), mm. The outward normal of a contact face points
away from the jaw material (``NominalJaw.outward_normal``); lambda_i > 0 toward the segment
interior (the tip moves inward, the module gets shorter).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from core.scan.nominal import NominalJaw

__all__ = ["Disposition", "DispositionAction", "DispositionCategory", "dispose"]

#: What to do with a nonconforming characteristic (module docstring).
DispositionCategory = Literal["rework", "remachine_or_scrap", "concession"]

_RANK: dict[str, int] = {"concession": 0, "rework": 1, "remachine_or_scrap": 2}
_LABEL: dict[str, str] = {
    "rework": "REWORK",
    "remachine_or_scrap": "RE-MACHINE OR SCRAP",
    "concession": "CONCESSION",
}
_OVERALL: dict[str, str] = {
    "rework": "rework the jaw as stated, then re-inspect it",
    "remachine_or_scrap": "re-machine (replace) the named module(s) or scrap the jaw",
    "concession": "use as is only by functional concession, signed by an engineer",
}
_NO_CONCESSION = (
    "never conceded: Problem (1) does not model normal deviations of the faces (DESIGN.md §4)"
)


@dataclass(frozen=True, slots=True)
class DispositionAction:
    """What to do with one nonconforming characteristic.

    Attributes
    ----------
    characteristic, feature : the characteristic's ``name`` and ``feature`` in the result.
    category : ``rework``, ``remachine_or_scrap`` or ``concession``.
    instruction : one sentence for the shop floor, with the amounts.
    face : the face to machine (``"R1"``, ``"horizontal through R1.p"``), None for a concession.
    amount_mm : rework: the least removal after which the characteristic conforms (limit
        shrunk by U); re-machine/scrap: how much material is missing beyond the limit; mm.
    target_mm : rework only: the removal that reaches the manufacturing target, mm.
    evidence : the numbers the action was derived from (JSON-able).
    """

    characteristic: str
    feature: str
    category: DispositionCategory
    instruction: str
    face: str | None = None
    amount_mm: float | None = None
    target_mm: float | None = None
    evidence: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The result-JSON row (docs/formats.md, ``disposition.actions``)."""
        return {
            "characteristic": self.characteristic,
            "feature": self.feature,
            "category": self.category,
            "instruction": self.instruction,
            "face": self.face,
            "amount_mm": self.amount_mm,
            "target_mm": self.target_mm,
            "evidence": dict(self.evidence),
        }


@dataclass(frozen=True, slots=True)
class Disposition:
    """The disposition of a failed inspection (module docstring).

    ``overall`` is the worst category of the actions; ``summary`` says it in words;
    ``remeasure`` names the inconclusive characteristics.
    """

    overall: DispositionCategory
    summary: str
    actions: tuple[DispositionAction, ...]
    remeasure: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The result JSON's ``disposition`` object (docs/formats.md)."""
        return {
            "overall": self.overall,
            "summary": self.summary,
            "actions": [a.to_dict() for a in self.actions],
            "remeasure": list(self.remeasure),
        }


def _endpoint(feature: str) -> tuple[int, int]:
    """(segment index, end) of an endpoint label ``R1.p`` (core.scan.nominal.endpoint_label)."""
    seg, _, end = feature.partition(".")
    return int(seg[1:]) - 1, 0 if end == "p" else 1


def _segment_index(label: str) -> int:
    return int(label.split(".")[0][1:]) - 1


def _mm(x: float) -> str:
    return f"{x:.3f} mm"


def _measured_points(result: Mapping[str, Any]) -> dict[str, list[Any] | None]:
    """Measured segment ends by segment label: ``{"R1": [p, q]}`` (None where unmeasured)."""
    return {str(s["label"]): [s.get("p"), s.get("q")] for s in result.get("segments", [])}


def _functional_evidence(adm: Mapping[str, Any] | None, segment: str) -> dict[str, Any]:
    """The Problem (1) numbers behind a concession (the result's ``admissibility`` tree)."""
    adm = adm or {}
    ident = (adm.get("contacts") or {}).get("identified") or {}
    seg_len = ((adm.get("length") or {}).get("segments") or {}).get(segment) or {}
    return {
        "admissible": bool(adm.get("admissible")),
        "failures": list(adm.get("failures") or []),
        "toppling_vertex": (ident.get("toppling") or {}).get("endpoint"),
        "pushing_vertex": (ident.get("pushing") or {}).get("endpoint"),
        "form_closure_margin": (adm.get("form_closure") or {}).get("margin"),
        "pushing_margin_mm": (adm.get("pushing") or {}).get("margin_mm"),
        "toppling_ok": (adm.get("toppling") or {}).get("ok"),
        "trajectory_ok": (adm.get("trajectory") or {}).get("ok"),
        "segment": segment,
        "segment_length_mm": seg_len.get("length_mm"),
    }


def _evidence_text(ev: Mapping[str, Any]) -> str:
    parts = [
        f"A = {ev.get('toppling_vertex')} and A' = {ev.get('pushing_vertex')} identified as the class's"
    ]
    if ev.get("form_closure_margin") is not None:
        parts.append(f"form-closure margin {ev['form_closure_margin']:.4f}")
    if ev.get("pushing_margin_mm") is not None:
        parts.append(f"pushing margin {_mm(ev['pushing_margin_mm'])}")
    if ev.get("segment_length_mm") is not None:
        parts.append(f"{ev['segment']} measured length {_mm(ev['segment_length_mm'])}")
    return "; ".join(parts)


def _concession(c: Mapping[str, Any], what: str, ev: dict[str, Any]) -> DispositionAction:
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=str(c["feature"]),
        category="concession",
        instruction=(
            f"functional concession possible: {what}, but Problem (1) on the measured jaw is "
            f"admissible ({_evidence_text(ev)}); accept only with an engineer's signature "
            "(face normal deviations are judged by the profile characteristics, not here)"
        ),
        evidence=ev,
    )


def _lambda_action(
    c: Mapping[str, Any], nominal: NominalJaw, functional: bool, adm: Mapping[str, Any] | None
) -> DispositionAction:
    lam, lo, hi, U = float(c["value"]), c["lower"], c["upper"], float(c["U"])
    feature = str(c["feature"])
    k, _ = _endpoint(feature)
    seg = nominal.labels()[k]
    ez = abs(float(nominal.direction(k)[1]))  # the horizontal through a tip moves it by dz / ez
    ev: dict[str, Any] = {"lambda_mm": lam, "lower_mm": lo, "upper_mm": hi, "U_mm": U}
    if functional:
        if lo is not None and lam < float(lo):
            what = f"tip {feature} stands {_mm(float(lo) - lam)} beyond its J_max position"
        else:
            what = f"tip {feature} is {_mm(lam - float(hi))} past lambda_max = {_mm(float(hi))}"
        return _concession(c, what, ev | _functional_evidence(adm, seg))
    if lo is not None and lam < float(lo):
        least = (float(lo) + U - lam) * ez
        target = None if hi is None else (0.5 * float(hi) - lam) * ez
        face = f"horizontal through {feature}"
        tail = "" if target is None else f", {_mm(target)} to the target J(lambda_max/2)"
        return DispositionAction(
            characteristic=str(c["name"]),
            feature=feature,
            category="rework",
            instruction=(
                f"rework: material in excess - tip {feature} stands {_mm(float(lo) - lam)} beyond "
                f"its J_max position along {seg}; remove material from the {face}: at least "
                f"{_mm(least)}{tail}"
            ),
            face=face,
            amount_mm=least,
            target_mm=target,
            evidence=ev | {"segment": seg, "dz_per_lambda": ez},
        )
    short = lam - float(hi)
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=feature,
        category="remachine_or_scrap",
        instruction=(
            f"material missing beyond the class: tip {feature} is {_mm(short)} past lambda_max = "
            f"{_mm(float(hi))} (face {seg} too short) and the measured jaw is not shown admissible; "
            f"re-machine (replace) module {seg} or scrap the jaw"
        ),
        face=seg,
        amount_mm=short,
        evidence=ev | {"segment": seg},
    )


def _vertex_action(
    c: Mapping[str, Any],
    nominal: NominalJaw,
    measured: Mapping[str, list[Any] | None],
    functional: bool,
    adm: Mapping[str, Any] | None,
) -> DispositionAction:
    feature = str(c["feature"])
    k, end = _endpoint(feature)
    seg = nominal.labels()[k]
    dist, hi, U = float(c["value"]), float(c["upper"]), float(c["U"])
    role = "A" if nominal.side == "right" else "A'"
    ends = measured.get(seg) or [None, None]
    ev: dict[str, Any] = {"distance_mm": dist, "upper_mm": hi, "U_mm": U}
    if ends[end] is not None:
        d = np.asarray(ends[end], dtype=np.float64) - nominal.segments[k, end]
        into = nominal.direction(k) * (1.0 if end == 0 else -1.0)
        a_t, a_n = float(d @ into), float(d @ nominal.outward_normal(k))
        ev |= {"along_face_mm": a_t, "normal_mm": a_n}
    else:
        a_t = a_n = float("nan")
    if functional:
        what = f"{role} ({feature}) lies {_mm(dist)} from the class's {role} (limit {_mm(hi)})"
        return _concession(c, what, ev | _functional_evidence(adm, seg))
    # excess: proud of the face (a_n > 0) or beyond J_max along it (a_t < 0); the rest is missing
    left = float(np.hypot(max(a_t, 0.0), min(a_n, 0.0)))
    if np.isfinite(left) and left <= hi - U and (a_n > 0.0 or a_t < 0.0):
        ez = abs(float(nominal.direction(k)[1]))
        cuts = []
        if a_t < 0.0:
            cuts.append(f"{_mm(-a_t * ez)} from the horizontal through {feature}")
        if a_n > 0.0:
            cuts.append(f"{_mm(a_n)} from face {seg}")
        amount = max(-a_t * ez if a_t < 0 else 0.0, a_n if a_n > 0 else 0.0)
        return DispositionAction(
            characteristic=str(c["name"]),
            feature=feature,
            category="rework",
            instruction=(
                f"rework: material in excess - {role} ({feature}) lies {_mm(dist)} outside the "
                f"class's {role}; remove " + " and ".join(cuts)
            ),
            face=seg if a_t >= 0.0 else f"horizontal through {feature}",
            amount_mm=amount,
            target_mm=amount,
            evidence=ev,
        )
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=feature,
        category="remachine_or_scrap",
        instruction=(
            f"material missing: {role} ({feature}) lies {_mm(dist)} from the class's {role} "
            f"(limit {_mm(hi)}), into the material, and the measured jaw is not shown "
            f"admissible; re-machine (replace) module {seg} or scrap the jaw"
        ),
        face=seg,
        amount_mm=None if not np.isfinite(left) else left,
        evidence=ev,
    )


def _profile_action(
    c: Mapping[str, Any], nominal: NominalJaw, measured: Mapping[str, list[Any] | None]
) -> DispositionAction:
    seg = str(c["feature"])
    k = _segment_index(seg)
    value, half, U = float(c["value"]), float(c["upper"]), float(c["U"])
    p0, n0 = nominal.segments[k, 0], nominal.outward_normal(k)
    ends = measured.get(seg) or [None, None]
    dev: dict[str, float] = {}
    for end, w in enumerate(ends):
        if w is not None:
            dev[f"{seg}.{'pq'[end]}"] = float((np.asarray(w, dtype=np.float64) - p0) @ n0)
    ev: dict[str, Any] = {
        "value_mm": value,
        "zone_half_width_mm": half,
        "U_mm": U,
        "signed_deviation_mm": dev,
        "concession": _NO_CONCESSION,
    }
    worst = max(dev.values(), key=abs) if dev else float("nan")
    lowest = min(dev.values()) if dev else float("nan")
    at = ", ".join(f"{v:+.3f} mm at {lab}" for lab, v in dev.items())
    if worst > 0.0 and lowest >= -half:
        least = max(value - (half - U), 0.0)
        return DispositionAction(
            characteristic=str(c["name"]),
            feature=seg,
            category="rework",
            instruction=(
                f"rework: material in excess - face {seg} stands proud of its profile zone "
                f"(±{_mm(half)}) by up to {_mm(value)} ({at}); remove {_mm(value)} from face {seg} "
                f"to the nominal line (at least {_mm(least)} for it to conform)"
            ),
            face=seg,
            amount_mm=least,
            target_mm=value,
            evidence=ev,
        )
    missing = -lowest - half if np.isfinite(lowest) else None
    if missing is None:
        where = f"face {seg} is out of its profile zone (±{_mm(half)}) by {_mm(value)}"
    else:
        low = min(dev, key=lambda lab: dev[lab])
        where = (
            f"face {seg} lies {_mm(-lowest)} inside the material at {low}, {_mm(missing)} beyond "
            f"its profile zone (±{_mm(half)}; {at})"
        )
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=seg,
        category="remachine_or_scrap",
        instruction=(
            f"material missing: {where}; material cannot be added: re-machine (replace) module "
            f"{seg} or scrap the jaw"
        ),
        face=seg,
        amount_mm=missing,
        evidence=ev,
    )


def _defect_action(c: Mapping[str, Any]) -> DispositionAction:
    face = str(c["feature"])
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=face,
        category="remachine_or_scrap",
        instruction=(
            f"local defect on face {face} ({c.get('reason') or 'outside the profile zone'}): a burr "
            f"standing proud may be removed by deburring and the jaw re-inspected; a dent or chip "
            f"is material missing: re-machine (replace) the module or scrap the jaw"
        ),
        face=face,
        evidence={"value": c.get("value"), "concession": _NO_CONCESSION},
    )


def _admissibility_action(
    c: Mapping[str, Any], adm: Mapping[str, Any] | None, others: Sequence[DispositionAction]
) -> DispositionAction:
    failures = list((adm or {}).get("failures") or [])
    why = ", ".join(failures) or str(c.get("reason") or "not admissible")
    ev = {"failures": failures, "reason": c.get("reason", ""), "concession": "never conceded"}
    if others and all(a.category == "rework" for a in others):
        return DispositionAction(
            characteristic=str(c["name"]),
            feature=str(c["feature"]),
            category="rework",
            instruction=(
                f"the measured jaw fails Problem (1) ({why}); the rework above removes the excess "
                "material that causes it: re-inspect after the rework"
            ),
            evidence=ev,
        )
    return DispositionAction(
        characteristic=str(c["name"]),
        feature=str(c["feature"]),
        category="remachine_or_scrap",
        instruction=(
            f"the measured jaw fails Problem (1) ({why}): it does not grasp the part as designed; "
            "re-machine (replace) the modules named above or scrap the jaw"
        ),
        evidence=ev,
    )


def dispose(result: Mapping[str, Any], nominal: NominalJaw) -> Disposition | None:
    """The disposition of an inspection result, or None when nothing nonconforms.

    Parameters
    ----------
    result : the inspection result JSON (``InspectionResult.to_dict()``, docs/formats.md):
        its ``characteristics``, ``segments`` (measured ends, W mm) and ``admissibility``.
    nominal : the NominalJaw of the result's side from the class judged against
        (``core.scan.nominal.nominal_from_class``).

    Returns
    -------
    Disposition | None
        One action per nonconforming characteristic, in the result's order (module docstring).
    """
    chars: list[Mapping[str, Any]] = list(result.get("characteristics", []))
    bad = [c for c in chars if c.get("decision") == "nonconform"]
    if not bad:
        return None
    adm = result.get("admissibility")
    functional = any(
        c.get("kind") == "admissibility" and c.get("decision") == "conform" for c in chars
    )
    measured = _measured_points(result)
    actions: list[DispositionAction] = []
    pending: list[Mapping[str, Any]] = []
    for c in bad:
        kind = str(c.get("kind"))
        if kind == "lambda":
            actions.append(_lambda_action(c, nominal, functional, adm))
        elif kind == "vertex_position":
            actions.append(_vertex_action(c, nominal, measured, functional, adm))
        elif kind == "profile":
            actions.append(_profile_action(c, nominal, measured))
        elif kind == "defect":
            actions.append(_defect_action(c))
        elif kind == "admissibility":
            pending.append(c)
        else:
            actions.append(
                DispositionAction(
                    characteristic=str(c["name"]),
                    feature=str(c.get("feature", "")),
                    category="remachine_or_scrap",
                    instruction=f"no disposition rule for a {kind!r} characteristic: engineering review",
                )
            )
    geometric = tuple(actions)
    actions.extend(_admissibility_action(c, adm, geometric) for c in pending)
    order = {str(c["name"]): i for i, c in enumerate(chars)}
    actions.sort(key=lambda a: order.get(a.characteristic, len(order)))
    overall: DispositionCategory = max((a.category for a in actions), key=lambda cat: _RANK[cat])
    counts = ", ".join(
        f"{n} {_LABEL[cat].lower()}"
        for cat in _RANK
        if (n := sum(a.category == cat for a in actions))
    )
    summary = f"{_LABEL[overall]}: {_OVERALL[overall]} ({counts})"
    remeasure = tuple(str(c["name"]) for c in chars if c.get("decision") == "inconclusive")
    return Disposition(overall, summary, tuple(actions), remeasure)
