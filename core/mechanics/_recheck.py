"""The class's promise as a checked invariant (issue 10 item 2; amends MECHANICS.md §10).

A tolerance class promises that every J(lambda), 0 <= lambda <= lambda_max, run as an inspection
runs it (a standalone design: its segments, J_max's plates explicit, contacts undeclared,
DESIGN.md §4), is admissible and identifies the class's A and A'. By the nesting lemma (§10)
only contact identification can depend on lambda once A, A' are fixed, and identification can
only change where a tip comes within tol_on_edge of A or A' (their endpoint groups merge, §2.5).
So the invariant is checked

* densely (steps <= tol_on_edge / 10) on every lambda interval where a tip lies within
  tol_on_edge of A or A', and
* at 0, 1/4, 1/2, 3/4, 1 - 1e-4 of lambda_max and at J_min = J(lambda_max - tau_lambda).

If a check fails, the failing set need not be an interval (issue 10 item 1: pass/fail was not
monotone in lambda), so it is never bisected: from the first failing lambda (in increasing order)
the search steps *downward* with step h until a lambda passes, then repeats from the lowest
failure with h / 10 until h <= tau_lambda. lambda_max becomes that lowest failing lambda (a
supremum, as FORM_CLOSURE's bound), binding ``RECHECK``; the checks are then repeated on the new
[0, lambda_max], up to ``_ROUNDS`` times. A failure left after that is a failed self-check
(``RecheckOutcome.ok`` False): ``jawqc tolerance`` exits 1 and the service refuses the class.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from core.errors import JawqcError
from core.mechanics.design import Design
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Vec2

__all__ = [
    "FRACTIONS",
    "RecheckOutcome",
    "check_point",
    "dense_lambdas",
    "recheck_class",
    "refine_down",
]

#: Fixed fractions of lambda_max checked besides the dense windows (issue 10 item 2 b).
FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0 - 1e-4)
#: Rounds of "refine, then re-check the new [0, lambda_max]" before the self-check fails.
_ROUNDS = 4
#: At most this many coarse downward steps between the first failure and the last pass.
_MAX_STEPS = 2000


@dataclass(frozen=True, slots=True)
class _Tip:
    """A tip of the class: its J_max position and unit direction of motion (mm, W)."""

    start: Vec2
    direction: Vec2


@dataclass(frozen=True, slots=True)
class RecheckOutcome:
    """Result of ``recheck_class``.

    lambda_max : the rechecked bound, mm (<= the unchecked one).
    ok : every check at the final lambda_max passed.
    checked : number of standalone Problem (1) runs.
    first_failure : ``{"lambda", "failures", "same_contacts", "toppling", "pushing"}`` of the
        lowest failing lambda of the first round that failed (None when nothing failed).
    lowered : lambda_max was lowered (binding becomes ``RECHECK``).
    """

    lambda_max: float
    ok: bool
    checked: int
    first_failure: dict[str, Any] | None
    lowered: bool

    def to_dict(self, unchecked: float) -> dict[str, Any]:
        """The ``recheck`` node stored in ``j_min_check`` when lambda_max was lowered."""
        return {
            "ok": self.ok,
            "checked": self.checked,
            "lambda_unchecked": unchecked,
            "first_failure": self.first_failure,
        }


def _tips(
    segments: Sequence[Any],
) -> list[_Tip]:
    out: list[_Tip] = []
    for s in segments:
        d = np.asarray(s.q - s.p, dtype=np.float64)
        u = d / float(np.hypot(*d))
        if s.roles[0] == "tip":
            out.append(_Tip(s.p, u))
        if s.roles[1] == "tip":
            out.append(_Tip(s.q, -u))
    return out


def dense_lambdas(
    segments: Sequence[Any],
    contacts: Sequence[Vec2],
    lambda_max: float,
    tol: Tolerances = DEFAULT_TOL,
) -> list[float]:
    """lambda in [0, lambda_max) at steps <= tol_on_edge / 10 wherever a tip lies within
    tol_on_edge of A or A' (|start + lambda u - C| <= tol_on_edge solved exactly per tip)."""
    r = tol.tol_on_edge
    h = r / 10.0
    out: list[float] = []
    for tip in _tips(segments):
        for c in contacts:
            w = np.asarray(c, dtype=np.float64) - tip.start
            lc = float(w @ tip.direction)
            perp2 = float(w @ w) - lc * lc
            if perp2 > r * r:
                continue
            half = math.sqrt(max(r * r - perp2, 0.0))
            lo, hi = max(lc - half, 0.0), min(lc + half, lambda_max)
            if hi < lo:
                continue
            n = max(1, math.ceil((hi - lo) / h))
            out.extend(lo + (hi - lo) * k / n for k in range(n + 1))
    return [lam for lam in out if lam < lambda_max]


def check_point(
    design_at: Callable[[float], Design],
    contacts: Sequence[Vec2],
    lam: float,
    tol: Tolerances = DEFAULT_TOL,
) -> dict[str, Any]:
    """Problem (1) on J(lam) as an inspection runs it: ``{"lambda", "ok", "failures",
    "same_contacts", "toppling", "pushing"}``. An exception while building or checking J(lam)
    is a failure (``EVAL_ERROR``), never a pass."""
    from core.mechanics.admissibility import check_admissible

    try:
        res = check_admissible(design_at(lam), tol)
    except (JawqcError, ArithmeticError, ValueError) as exc:
        return {
            "lambda": lam,
            "ok": False,
            "failures": ["EVAL_ERROR"],
            "same_contacts": False,
            "toppling": None,
            "pushing": None,
            "error": f"{type(exc).__name__}: {exc}",
        }
    used = tuple(res.contacts_used)
    same = all(
        u is not None and float(np.hypot(*(np.asarray(u) - np.asarray(c)))) <= tol.tau_id
        for u, c in zip(used, contacts, strict=True)
    )
    return {
        "lambda": lam,
        "ok": bool(res.admissible) and same,
        "failures": list(res.failures),
        "same_contacts": bool(same),
        "toppling": None if used[0] is None else [float(x) for x in used[0]],
        "pushing": None if used[1] is None else [float(x) for x in used[1]],
    }


def refine_down(
    passes: Callable[[float], bool], fail: float, last_pass: float | None, tau: float, h0: float
) -> tuple[float, int]:
    """Lowest failing lambda reached by stepping down from ``fail`` (never bisection).

    passes : the invariant at lambda. fail : a failing lambda; last_pass : the largest lambda
    below it known to pass (None: none, the search may reach 0). Steps of h (starting at
    min(h0, the gap / 10), at most ``_MAX_STEPS`` per level) go down from the lowest failure
    until a lambda passes, then h /= 10 from the lowest failure, until h <= tau. Returns the
    lowest failing lambda found and the number of evaluations.
    """
    floor = 0.0 if last_pass is None else last_pass
    floor_known = last_pass is not None
    gap = fail - floor
    h = max(min(h0, gap / 10.0), gap / _MAX_STEPS, tau)
    n = 0
    while True:
        lam = fail - h
        while lam > floor:
            n += 1
            if passes(lam):
                floor, floor_known = lam, True
                break
            fail = lam
            lam = fail - h
        if not floor_known:  # reached 0 without a pass: is 0 itself failing?
            n += 1
            if not passes(floor):
                return floor, n
            floor_known = True
        if h <= tau:
            return fail, n
        h = max(h / 10.0, tau)


def recheck_class(
    design_at: Callable[[float], Design],
    segments: Sequence[Any],
    contacts: Sequence[Vec2],
    lambda_max: float,
    tol: Tolerances = DEFAULT_TOL,
) -> RecheckOutcome:
    """Check (and if needed lower) lambda_max so that the class keeps its promise.

    design_at : lambda -> J(lambda) as a standalone design (contacts undeclared).
    segments : the class segments (``ClassSegment``: p, q, roles). contacts : (A, A').
    """
    checked = 0
    first: dict[str, Any] | None = None
    lowered = False
    cache: dict[float, dict[str, Any]] = {}

    def run(lam: float) -> dict[str, Any]:
        nonlocal checked
        if lam not in cache:
            checked += 1
            cache[lam] = check_point(design_at, contacts, lam, tol)
        return cache[lam]

    lam_max = lambda_max
    for _ in range(_ROUNDS):
        top = max(lam_max - tol.tau_lambda, 0.0)
        pts = {f * lam_max for f in FRACTIONS} | {top}
        pts.update(dense_lambdas(segments, contacts, lam_max, tol))
        ordered = sorted(p for p in pts if p <= top)
        prev: float | None = None
        failed: float | None = None
        for lam in ordered:
            if not run(lam)["ok"]:
                failed = lam
                break
            prev = lam
        if failed is None:
            return RecheckOutcome(lam_max, True, checked, first, lowered)
        low, _ = refine_down(
            lambda x: bool(run(x)["ok"]), failed, prev, tol.tau_lambda, tol.tol_on_edge / 10.0
        )
        if first is None:
            rec = dict(run(low))
            rec.pop("ok")
            first = rec
        lam_max, lowered = low, True
        if lam_max <= 0.0:
            break
    return RecheckOutcome(lam_max, False, checked, first, lowered)
