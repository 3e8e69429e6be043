"""J_max synthesis: the maximal admissible jaw design from the part alone (issue 15).

The paper takes J_max from its reference [19]; here it is built on Problem (1): from a *part
document* (the design JSON of docs/formats.md without ``jaws``) ``synthesize_jaws``

1. validates the part (MECHANICS.md §1 steps 1-3b; a failure names its codes);
2. lists, per jaw, the chain edges that face it at theta_f (§2.1, §1 step 5), each usable from
   ``eps`` after its first vertex to ``eps`` before its last (EPS_FINAL §9, EPS_MOVING §2.4) and
   above a table clearance;
3. places candidate contacts (toppling vertex A on jaw R's chain, pushing vertex A' on jaw L's)
   along those edges; for each candidate, trims every module piece the part's swept region
   (§3, §8.1) would enter, so that the jaw keeps every free piece of every edge and the contact is
   an endpoint of its piece (kernel: ``core.mechanics._synthesis``);
4. assembles designs for candidate pairs in decreasing total contact length and runs
   ``check_admissible`` with contacts *undeclared* on each (so identification §2.5, toppling §5,
   pushing §7, initiation §5.5, trajectory §8, form closure §9 and LENGTH §10 all decide); the
   first admissible pair is the longest on the candidate grid; ties (within ``length_tie``) go to
   the largest form-closure margin, then the widest lambda_max; a local bisection then moves
   each contact along its edge while the design stays admissible and gets longer;
5. computes the tolerance class of the winner (Problem (2), ``tolerance_class``).

A part for which no candidate pair is admissible gets a :class:`SynthesisFailure` naming the
requirement that cannot be met (e.g. ``TOPPLE_KIN`` when every pair fails the drive condition),
never an empty result. docs/mechanics.md "J_max synthesis" states the algorithm, its complexity
and where it is exhaustive or heuristic.

Examples
--------
>>> import json
>>> from pathlib import Path
>>> root = Path(__file__).resolve().parents[2]
>>> doc = json.loads((root / "samples/seed/design.json").read_text())
>>> del doc["jaws"]
>>> res = synthesize_jaws(doc)
>>> res.found, res.check.admissible
(True, True)
"""

from __future__ import annotations

import heapq
import json
import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from core.errors import DesignError
from core.mechanics._synthesis import (
    ChainEdge,
    Trimmed,
    chain_edges,
    contact_ceiling,
    rotated_part,
    trim_jaw,
)
from core.mechanics.admissibility import AdmissibilityResult, check_admissible
from core.mechanics.design import (
    DEFAULT_PLATE_MARGIN,
    Design,
    JawSpec,
    PartSpec,
    PlateSpec,
    design_to_dict,
    parse_design,
)
from core.mechanics.geometry import PartGeometry
from core.mechanics.tolerance_class import ToleranceClass, tolerance_class
from core.mechanics.validation import validate_design
from core.tolerances import DEFAULT_TOL, Tolerances
from core.typed import Array, Side

__all__ = [
    "PART_FORMAT",
    "REQUIREMENTS",
    "SYNTHESIS_FORMAT",
    "Normalisation",
    "SynthesisFailure",
    "SynthesisOptions",
    "SynthesisResult",
    "contact_length",
    "parse_part_document",
    "synthesize_jaws",
]

#: format tag of ``SynthesisResult.to_dict``.
SYNTHESIS_FORMAT = "jawqc.design-synthesis/1"
#: the part document: a design document without ``jaws`` (docs/formats.md).
PART_FORMAT = "design document without jaws"

#: Requirement codes a failure may name, with what it means for the part.
REQUIREMENTS: dict[str, str] = {
    "VALID_PART": "the part itself is invalid (MECHANICS.md §1 steps 1-3b)",
    "JAW_SIDE": "no edge of the part faces this jaw at theta_f with room for a module (§2.1)",
    "CONTACT_LOST": "no contact point on this chain stays in contact over [0, theta_f] (§2.2)",
    "CONTACT_ENDPOINT": "the swept part crosses the line on both sides of every candidate contact,"
    " so no module can end at it (§8.1)",
    "EPS_MOVING": "the moving contact passes within eps of a part vertex (§2.4)",
    "TOPPLE_KIN": "no toppling vertex satisfies the drive condition u_L = h_A - h_A' > 0 for any"
    " pushing vertex tried: closing the jaws does not rotate the part (§5.1)",
    "SEPARATION": "a contact force of the intended motion is not positive for some friction in"
    " the range (§5.2)",
    "LIFTOFF": "the table reaction at P is not positive for some friction in the range (§5.2)",
    "JAM": "the part wedges between the jaws and the table (§5.3)",
    "INIT_AMBIGUOUS": "closing the jaws is also compatible with tipping about v2 (§5.5)",
    "PUSH_JAM": "the push wedges the part against the table (§7)",
    "PUSH_LIFT": "the push lifts the part off the table (§7)",
    "PUSH_TIP": "the push tips the part before it reaches A (§7)",
    "TRAJ_COLLISION": "a jaw piece meets the part during the motion after trimming (§8)",
    "FORM_CLOSURE": "the jaws do not hold the part in form closure at theta_f (§9)",
    "EPS_FINAL": "an endpoint is closer than eps to a vertex (§9)",
    "LENGTH": "a module is shorter than min_contact_length (§10)",
    "INPUT_CONTACT_AMBIGUOUS": "the first touch at theta = 0 is not a unique endpoint (§2.5)",
    "CONTACT_MISMATCH": "the jaw first touches the part elsewhere than the chosen vertex (§2.5)",
    "INPUT_PLATE": "a plate would reach the table (§1.6)",
    "EVAL_ERROR": "a stage of the admissibility check could not be evaluated",
    "MARGIN_SIGN": "check_admissible admits the design but reports a non-positive drive, force"
    " or wedge margin (a pole of the §5.2 forces between its samples); not returned",
    "CLASS_SELF_CHECK": "the design is admissible but its tolerance class fails its self-check"
    " (a J(lambda) of the class is not admissible, issue 10 item 2)",
}
_PRIORITY = tuple(REQUIREMENTS)
#: validation codes of the part alone (MECHANICS.md §1 steps 1-3b)
_PART_CODES = frozenset({"INPUT_PART", "INPUT_COM", "INPUT_THETA", "INPUT_FRICTION"})


@dataclass(frozen=True, slots=True)
class SynthesisOptions:
    """Search parameters (design choices, documented in docs/mechanics.md "J_max synthesis").

    candidates_per_side : contact candidates per jaw, spread over its chain edges (>= 2 each).
    theta_samples : theta samples of the swept-region trimming on [0, theta_f].
    max_checks : budget of ``check_admissible`` calls (the search is exhaustive on the candidate
        grid when it ends before the budget; the result says so).
    min_module_length : mm, free pieces shorter than this are not made into modules.
    table_clearance : mm, lowest height of a module endpoint (the plate must end above z = 0).
    dilation : mm, blocked intervals are widened by this per side (theta sampling); doubled up to
        ``dilation_retries`` times for a candidate whose assembled jaw still collides.
    refine_steps : bisection steps of the local refinement of each contact along its edge.
    length_tie : mm, totals within this of the best are ties (broken by FC margin, lambda_max).
    guard_rel : the refinement keeps a contact only if the design with the contact moved a
        further ``guard_rel * rho`` toward the boundary is admissible too (the §11 conditioning
        scale: the returned design is not on a feasibility boundary).
    """

    candidates_per_side: int = 48
    theta_samples: int = 241
    max_checks: int = 240
    min_module_length: float = 1.0
    table_clearance: float = 1.0
    dilation: float = 0.05
    dilation_retries: int = 2
    refine_steps: int = 6
    length_tie: float = 1e-6
    guard_rel: float = 1e-3


@dataclass(frozen=True, slots=True)
class Normalisation:
    """Rigid map applied to a part document given in another placement: body = R(rotation)
    (given - origin). ``rotation_deg`` in degrees, ``origin`` the given v_1 (mm)."""

    origin: tuple[float, float]
    rotation_deg: float

    def to_dict(self) -> dict[str, Any]:
        """``{"origin", "rotation_deg"}``."""
        return {"origin": list(self.origin), "rotation_deg": self.rotation_deg}


@dataclass(frozen=True, slots=True)
class SynthesisFailure:
    """No admissible jaw: the requirement that cannot be met (a key of ``REQUIREMENTS``).

    reason : one sentence for a user. codes : failure code -> number of candidate pairs that
    failed it. side : the jaw concerned when the requirement is one jaw's (else None).
    """

    requirement: str
    reason: str
    codes: dict[str, int] = field(default_factory=dict)
    side: Side | None = None
    validation: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """``{"requirement", "reason", "meaning", "side", "codes", "validation"}``."""
        return {
            "requirement": self.requirement,
            "reason": self.reason,
            "meaning": REQUIREMENTS.get(self.requirement, ""),
            "side": self.side,
            "codes": dict(sorted(self.codes.items())),
            "validation": list(self.validation),
        }


@dataclass(frozen=True, slots=True, eq=False)
class SynthesisResult:
    """Outcome of ``synthesize_jaws``.

    design : the synthesized J_max (contacts undeclared) or None. check : its Problem (1) result
    (admissible, contacts identified). tclass : its tolerance class. contact_length_mm : total
    module length. failure : why nothing was found. search : counters (candidates, checks,
    exhaustive on the grid, refinements). part : the (normalised) part.
    """

    found: bool
    part: PartSpec
    design: Design | None
    check: AdmissibilityResult | None
    tclass: ToleranceClass | None
    contact_length_mm: float
    failure: SynthesisFailure | None
    search: dict[str, Any]
    normalisation: Normalisation | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (format ``jawqc.design-synthesis/1``, docs/formats.md)."""
        out: dict[str, Any] = {
            "format": SYNTHESIS_FORMAT,
            "found": self.found,
            "design": None if self.design is None else design_to_dict(self.design),
            "contact_length_mm": self.contact_length_mm,
            "failure": None if self.failure is None else self.failure.to_dict(),
            "search": dict(self.search),
            "normalisation": None if self.normalisation is None else self.normalisation.to_dict(),
        }
        if self.design is not None and self.check is not None:
            segs = []
            for side in ("right", "left"):
                for si in self.check.validation.segments[side]:
                    segs.append(
                        {
                            "label": si.label,
                            "edge": f"e{si.edge + 1}",
                            "length_mm": float(np.hypot(*(si.q - si.p))),
                        }
                    )
            fc = self.check.form_closure
            a, a2 = self.check.contacts_used
            out["segments"] = segs
            out["contacts"] = {
                "toppling": None if a is None else a.tolist(),
                "pushing": None if a2 is None else a2.tolist(),
            }
            out["form_closure_margin"] = None if fc is None else fc.margin
        if self.tclass is not None:
            out["tolerance_class"] = {
                "revision": self.tclass.revision,
                "lambda_max": self.tclass.lambda_max,
                "binding": self.tclass.binding,
            }
        return out


# ----------------------------------------------------------------------------- input


def _load(doc: Mapping[str, Any] | str | bytes) -> Mapping[str, Any]:
    if isinstance(doc, bytes | bytearray):
        try:
            doc = bytes(doc).decode("utf-8")
        except UnicodeDecodeError as e:
            raise DesignError(f"part document is not UTF-8 text ({e.reason})") from None
    if isinstance(doc, str):
        try:
            doc = json.loads(doc)
        except json.JSONDecodeError as e:
            raise DesignError(
                f"part document is not valid JSON: {e.msg} at line {e.lineno} column {e.colno}"
            ) from None
    if not isinstance(doc, Mapping):
        raise DesignError("expected an object with a 'part'", "/")
    return doc


def parse_part_document(
    doc: Mapping[str, Any] | str | bytes, tol: Tolerances = DEFAULT_TOL
) -> tuple[PartSpec, float, Normalisation | None]:
    """Parse a part document: ``{"part": {...}, "min_contact_length"?: mm}`` (docs/formats.md).

    A part given in another rigid placement (v_1 not at the origin, or e_1 not along +x) is
    mapped to the body frame of MECHANICS.md §1 (v_1 -> origin, e_1 -> +x); the map is returned.

    Raises
    ------
    DesignError
        Malformed document (the messages and JSON pointers of ``parse_design``), or ``jaws`` /
        declared contacts present (synthesis designs them).
    """
    d = _load(doc)
    for key in d:
        if key in ("jaws", "toppling_vertex", "pushing_vertex"):
            raise DesignError(
                f"a part document has no {key!r}: the synthesis designs the jaws and"
                " identifies the contacts",
                f"/{key}",
            )
        if key not in ("part", "min_contact_length"):
            raise DesignError(
                f"unknown key {key!r} (allowed: 'part', 'min_contact_length')", f"/{key}"
            )
    full = {
        **d,
        "jaws": {"right": {"segments": []}, "left": {"segments": []}},
    }
    design = parse_design(full)
    part = design.part
    v = np.array(part.vertices, dtype=np.float64)
    norm: Normalisation | None = None
    if len(v) >= 2 and (
        abs(v[0, 0]) > tol.origin_tol
        or abs(v[0, 1]) > tol.origin_tol
        or abs(v[1, 1] - v[0, 1]) > tol.origin_tol
    ):
        o = v[0].copy()
        beta = math.atan2(v[1, 1] - o[1], v[1, 0] - o[0])
        c, s = math.cos(-beta), math.sin(-beta)
        rot = np.array([[c, -s], [s, c]])
        nv = (v - o) @ rot.T
        nv[0] = 0.0
        nv[1, 1] = 0.0
        com = (np.asarray(part.com) - o) @ rot.T
        nv.setflags(write=False)
        com.setflags(write=False)
        part = replace(part, vertices=nv, com=com)
        norm = Normalisation((float(o[0]), float(o[1])), -math.degrees(beta))
    return part, design.min_contact_length, norm


def contact_length(design: Design) -> float:
    """Total length of the design's segments as given (mm)."""
    total = 0.0
    for js in (design.right, design.left):
        segs = np.asarray(js.segments, dtype=np.float64).reshape(-1, 2, 2)
        total += float(np.hypot(*(segs[:, 1] - segs[:, 0]).T).sum())
    return total


# ----------------------------------------------------------------------------- candidates


@dataclass(slots=True)
class _Cand:
    side: Side
    edge: int  # index into the chain list
    s: float
    trimmed: Trimmed
    length: float
    dilation: float
    dead: bool = False


@dataclass(slots=True)
class _Ctx:
    part: PartSpec
    geom: PartGeometry
    min_length: float
    opts: SynthesisOptions
    tol: Tolerances
    rot: Array
    theta: Array
    chains: dict[Side, list[ChainEdge]]
    checks: int = 0
    codes: Counter[str] = field(default_factory=Counter)
    common: set[str] | None = None
    cache: dict[tuple[int, int], tuple[Design, AdmissibilityResult]] = field(default_factory=dict)


def _candidate(ctx: _Ctx, side: Side, e: int, s: float, dilation: float) -> _Cand | None:
    tr = trim_jaw(
        ctx.rot,
        ctx.theta,
        ctx.chains[side],
        e,
        s,
        side,
        thr=ctx.tol.tol_pen / 2.0,
        dilation=dilation,
        min_piece=max(ctx.opts.min_module_length, ctx.min_length),
    )
    if tr is None or tr.contact_piece < 0:
        return None
    return _Cand(side, e, s, tr, sum(b - a for _, a, b in tr.pieces), dilation)


def _grid(ctx: _Ctx, side: Side) -> tuple[list[_Cand], Counter[str]]:
    chain = ctx.chains[side]
    per = max(2, math.ceil(ctx.opts.candidates_per_side / len(chain)))
    ceiling = contact_ceiling(ctx.rot)
    out: list[_Cand] = []
    why: Counter[str] = Counter()
    for e, ce in enumerate(chain):
        for j in range(per):
            s = ce.lo + (j + 0.5) / per * (ce.hi - ce.lo)
            z = float(ce.point(s)[1])
            if not 0.0 < z < ceiling:
                why["CONTACT_LOST"] += 1
                continue
            c = _candidate(ctx, side, e, s, ctx.opts.dilation)
            if c is None:
                why["CONTACT_ENDPOINT"] += 1
                continue
            out.append(c)
    out.sort(key=lambda c: -c.length)
    return out, why


# ----------------------------------------------------------------------------- assembly and check


def _segments(ctx: _Ctx, c: _Cand) -> list[list[list[float]]]:
    chain = ctx.chains[c.side]
    return [
        [chain[e].point(a).tolist(), chain[e].point(b).tolist()] for e, a, b in c.trimmed.pieces
    ]


def _plate(ctx: _Ctx, c: _Cand, segs: list[list[list[float]]]) -> PlateSpec | None:
    """An explicit front face only when the swept part reaches past the default one (§1.6)."""
    xs = [p[0] for s in segs for p in s] + ctx.geom.final_vertices()[:, 0].tolist()
    reach = c.trimmed.x_reach
    if c.side == "right":
        x_def = max(xs) + DEFAULT_PLATE_MARGIN
        if math.isfinite(reach) and reach > x_def - 1.0:
            return PlateSpec(x_front=reach + DEFAULT_PLATE_MARGIN)
    else:
        x_def = min(xs) - DEFAULT_PLATE_MARGIN
        if math.isfinite(reach) and reach < x_def + 1.0:
            return PlateSpec(x_front=reach - DEFAULT_PLATE_MARGIN)
    return None


def _assemble(ctx: _Ctx, cr: _Cand, cl: _Cand) -> Design:
    sr, sl = _segments(ctx, cr), _segments(ctx, cl)

    def spec(side: Side, segs: list[list[list[float]]], c: _Cand) -> JawSpec:
        arr = np.array(segs, dtype=np.float64).reshape(-1, 2, 2)
        arr.setflags(write=False)
        return JawSpec(side, arr, _plate(ctx, c, segs))

    return Design(
        part=ctx.part,
        right=spec("right", sr, cr),
        left=spec("left", sl, cl),
        min_contact_length=ctx.min_length,
    )


def _check(ctx: _Ctx, cr: _Cand, cl: _Cand) -> tuple[Design, AdmissibilityResult]:
    key = (id(cr), id(cl))
    hit = ctx.cache.get(key)
    if hit is not None:
        return hit
    design = _assemble(ctx, cr, cl)
    res = check_admissible(design, ctx.tol)
    ctx.checks += 1
    if res.admissible and not _margins_positive(res):
        res = replace(res, admissible=False, failures=(*res.failures, "MARGIN_SIGN"))
    ctx.cache[key] = (design, res)
    if not res.admissible:
        fs = set(res.failures)
        ctx.codes.update(fs)
        ctx.common = fs if ctx.common is None else ctx.common & fs
        _attribute(ctx, res, cr, cl)
    return design, res


def _margins_positive(res: AdmissibilityResult) -> bool:
    """An admitted design must also report positive drive, force and wedge margins (§5.1-§5.3):
    a verdict and margins that disagree (seen where a pole of the §5.2 forces lies between the
    sign samples, docs/mechanics.md "J_max synthesis") is not returned as J_max."""
    top = res.toppling
    if top is None:
        return True
    for key in ("u_L", "N_A", "N_A'", "N_P", "wedge"):
        v = top.margins.get(key)
        if isinstance(v, int | float) and math.isfinite(v) and v <= 0.0:
            return False
    return True


def _class_ok(ctx: _Ctx, design: Design) -> ToleranceClass | None:
    """The design's tolerance class, or None (counted as CLASS_SELF_CHECK) when its self-check
    fails (issue 10 item 2: a J(lambda) of the class would not be admissible)."""
    tc = tolerance_class(design, tol=ctx.tol)
    if tc.self_check_ok is False:
        ctx.codes["CLASS_SELF_CHECK"] += 1
        ctx.common = (
            {"CLASS_SELF_CHECK"} if ctx.common is None else ctx.common & {"CLASS_SELF_CHECK"}
        )
        return None
    return tc


def _intended(ctx: _Ctx, c: _Cand) -> Array:
    return ctx.chains[c.side][c.edge].point(c.s)


def _attribute(ctx: _Ctx, res: AdmissibilityResult, cr: _Cand, cl: _Cand) -> None:
    """Mark candidates whose failure does not depend on the other jaw (pruning)."""
    fs = set(res.failures)
    if fs & {"PUSH_JAM", "PUSH_LIFT", "PUSH_TIP"}:
        cl.dead = True  # §7 depends on A' only
    cres = res.contacts
    if cres is not None:
        for c in (cr, cl):
            ident = cres.identified[c.side].point
            if ident is None or float(np.hypot(*(ident - _intended(ctx, c)))) > ctx.tol.tol_on_edge:
                c.dead = True  # §2.5 depends on this jaw and the part only
    traj = res.trajectory
    if traj is not None and not traj.ok:
        for c, jt in ((cr, traj.right), (cl, traj.left)):
            if not jt.ok:
                c.dead = True


# ----------------------------------------------------------------------------- search


def _fail(ctx: _Ctx, requirement: str, reason: str, side: Side | None = None) -> SynthesisFailure:
    return SynthesisFailure(requirement, reason, dict(ctx.codes), side)


def _rank(code: str) -> int:
    return _PRIORITY.index(code) if code in _PRIORITY else len(_PRIORITY)


def _diagnose(ctx: _Ctx, pairs: int, budget_hit: bool) -> SynthesisFailure:
    common = ctx.common or set()
    pick = sorted(common, key=lambda c: (_rank(c), c))
    if pick:
        code = pick[0]
        reason = f"all {ctx.checks} candidate designs checked fail {code}"
        if len(pick) > 1:
            reason += f" (and {', '.join(pick[1:])})"
    else:
        code = max(ctx.codes, key=lambda k: (ctx.codes[k], -_rank(k)))
        reason = (
            f"no candidate design is admissible; {code} is the most frequent failure"
            f" ({ctx.codes[code]} of {ctx.checks})"
        )
    reason += f": {REQUIREMENTS.get(code, code)}"
    if budget_hit:
        reason += f" (search budget of {ctx.opts.max_checks} checks reached, {pairs} pairs left)"
    return _fail(ctx, code, reason)


def _score(res: AdmissibilityResult, tc: ToleranceClass | None) -> tuple[float, float]:
    fc = res.form_closure
    lam = tc.lambda_max if tc is not None and tc.lambda_max is not None else -math.inf
    return (fc.margin if fc is not None else -math.inf, lam)


def _refine(
    ctx: _Ctx, best: tuple[_Cand, _Cand], design: Design, res: AdmissibilityResult
) -> tuple[tuple[_Cand, _Cand], Design, AdmissibilityResult, int]:
    """Move each contact along its edge by bisection while admissible and longer (heuristic)."""
    moves = 0
    cur = list(best)
    for idx, side in enumerate(("right", "left")):
        chain = ctx.chains[side]  # type: ignore[index]
        per = max(2, math.ceil(ctx.opts.candidates_per_side / len(chain)))
        c0 = cur[idx]
        ce = chain[c0.edge]
        step = (ce.hi - ce.lo) / per
        for direction in (1.0, -1.0):
            good, bad = c0.s, min(max(c0.s + direction * step, ce.lo), ce.hi)
            for _ in range(ctx.opts.refine_steps):
                if ctx.checks >= ctx.opts.max_checks + 4 * ctx.opts.refine_steps:
                    break
                mid = 0.5 * (good + bad)
                cand = _candidate(ctx, side, c0.edge, mid, c0.dilation)  # type: ignore[arg-type]
                base = cur[0].length + cur[1].length
                ok = False
                guard = ctx.opts.guard_rel * ctx.geom.rho
                out = _candidate(ctx, side, c0.edge, mid + direction * guard, c0.dilation)  # type: ignore[arg-type]
                if cand is not None and out is not None:
                    pair = (cand, cur[1]) if idx == 0 else (cur[0], cand)
                    pout = (out, cur[1]) if idx == 0 else (cur[0], out)
                    if pair[0].length + pair[1].length > base + ctx.opts.length_tie:
                        d, r = _check(ctx, *pair)
                        if (
                            r.admissible
                            and _check(ctx, *pout)[1].admissible
                            and _class_ok(ctx, d) is not None
                        ):
                            cur[idx] = cand
                            design, res, ok = d, r, True
                            moves += 1
                if ok:
                    good = mid
                else:
                    bad = mid
            c0 = cur[idx]
    return (cur[0], cur[1]), design, res, moves


def synthesize_jaws(
    doc: Mapping[str, Any] | str | bytes | PartSpec,
    *,
    min_contact_length: float = 0.0,
    options: SynthesisOptions | None = None,
    tol: Tolerances = DEFAULT_TOL,
) -> SynthesisResult:
    """The maximal admissible jaw design J_max of a part (issue 15; algorithm in the module doc).

    Parameters
    ----------
    doc : part document (mapping or JSON text, ``parse_part_document``) or a PartSpec.
    min_contact_length : mm, l_min when ``doc`` is a PartSpec (a document's own field wins).
    options : search parameters (``SynthesisOptions()``).

    Returns
    -------
    SynthesisResult: ``found`` with the design verified by ``check_admissible`` (contacts
    undeclared) and its tolerance class, or ``failure`` naming the requirement not met.

    Raises
    ------
    DesignError
        Malformed part document.
    """
    opts = options or SynthesisOptions()
    norm: Normalisation | None = None
    if isinstance(doc, PartSpec):
        part, lmin = doc, float(min_contact_length)
    else:
        part, lmin, norm = parse_part_document(doc, tol)
    empty = np.zeros((0, 2, 2))
    empty.setflags(write=False)
    probe = Design(part, JawSpec("right", empty, None), JawSpec("left", empty, None))
    vd = validate_design(probe, tol)
    search: dict[str, Any] = {"checks": 0}

    def result(**kw: Any) -> SynthesisResult:
        base: dict[str, Any] = {
            "found": False,
            "part": part,
            "design": None,
            "check": None,
            "tclass": None,
            "contact_length_mm": 0.0,
            "failure": None,
            "search": search,
            "normalisation": norm,
        }
        base.update(kw)
        return SynthesisResult(**base)

    part_issues = [i for i in vd.issues if i.code in _PART_CODES]
    if part_issues or vd.geometry is None:
        codes = tuple(sorted({i.code for i in part_issues}))
        msgs = "; ".join(f"{i.code}: {i.message}" for i in part_issues)
        return result(
            failure=SynthesisFailure(
                "VALID_PART", f"the part is not valid ({msgs})", {}, None, codes
            )
        )
    geom = vd.geometry
    theta = np.linspace(0.0, geom.theta_f, max(int(opts.theta_samples), 3))
    eps = part.vertex_clearance
    chains: dict[Side, list[ChainEdge]] = {
        side: chain_edges(geom, side, eps, opts.table_clearance, 1e-9) for side in ("right", "left")
    }
    ctx = _Ctx(part, geom, lmin, opts, tol, rotated_part(geom, theta), theta, chains)
    for side in ("right", "left"):
        if not chains[side]:
            return result(
                failure=_fail(
                    ctx,
                    "JAW_SIDE",
                    f"no edge of the part faces jaw {side} at theta_f with a usable length"
                    f" (eps = {eps:g} mm from each vertex, {opts.table_clearance:g} mm above"
                    " the table)",
                    side,
                )
            )
    grids: dict[str, list[_Cand]] = {}
    for side in ("right", "left"):
        cands, why = _grid(ctx, side)  # type: ignore[arg-type]
        search[f"candidates_{side}"] = len(cands)
        if not cands:
            code = (
                "CONTACT_LOST"
                if why["CONTACT_LOST"] >= why["CONTACT_ENDPOINT"]
                else ("CONTACT_ENDPOINT")
            )
            role = "toppling vertex A" if side == "right" else "pushing vertex A'"
            return result(
                failure=_fail(
                    ctx,
                    code,
                    f"no {role} on jaw {side}'s chain is usable"
                    f" ({sum(why.values())} candidates: {dict(why)}): {REQUIREMENTS[code]}",
                    side,  # type: ignore[arg-type]
                )
            )
        grids[side] = cands
    rs, ls = grids["right"], grids["left"]
    heap = [
        (-(cr.length + cl.length), i, j, 0, 0) for i, cr in enumerate(rs) for j, cl in enumerate(ls)
    ]
    heapq.heapify(heap)
    version = {"right": [0] * len(rs), "left": [0] * len(ls)}
    winners: list[tuple[_Cand, _Cand, Design, AdmissibilityResult, ToleranceClass]] = []
    best_len = -math.inf
    budget_hit = False
    n_pairs = len(heap)
    while heap:
        neg, i, j, vi, vj = heapq.heappop(heap)
        if vi != version["right"][i] or vj != version["left"][j]:
            continue  # a re-trimmed candidate replaced this one
        cr, cl = rs[i], ls[j]
        if winners and -neg < best_len - opts.length_tie:
            break
        if cr.dead or cl.dead:
            continue
        if ctx.checks >= opts.max_checks:
            budget_hit = True
            heap.append((neg, i, j, vi, vj))
            break
        design, res = _check(ctx, cr, cl)
        if res.admissible:
            tc = _class_ok(ctx, design)
            if tc is not None:
                winners.append((cr, cl, design, res, tc))
                best_len = max(best_len, cr.length + cl.length)
            continue
        if "TRAJ_COLLISION" in res.failures:
            # the theta sampling may have missed a sliver: re-trim with a wider dilation
            for c, lst, idx in ((cr, rs, i), (cl, ls, j)):
                if not c.dead or c.dilation >= opts.dilation * 2**opts.dilation_retries:
                    continue
                traj = res.trajectory
                jt = None if traj is None else (traj.right if c.side == "right" else traj.left)
                if jt is None or jt.ok:
                    continue
                again = _candidate(ctx, c.side, c.edge, c.s, c.dilation * 2.0)
                if again is None:
                    continue
                lst[idx] = again
                version[c.side][idx] += 1
                others = ls if c.side == "right" else rs
                for k, o in enumerate(others):
                    if o.dead:
                        continue
                    ii, jj = (idx, k) if c.side == "right" else (k, idx)
                    heapq.heappush(
                        heap,
                        (
                            -(again.length + o.length),
                            ii,
                            jj,
                            version["right"][ii],
                            version["left"][jj],
                        ),
                    )
                    n_pairs += 1
    left_over = len(heap)
    search["checks"] = ctx.checks
    search["pairs"] = n_pairs
    search["exhaustive_on_grid"] = not budget_hit
    if not winners:
        return result(failure=_diagnose(ctx, left_over, budget_hit))
    scored = []
    for cr, cl, design, res, tc in winners:
        scored.append((_score(res, tc), cr, cl, design, res))
    scored.sort(key=lambda t: t[0], reverse=True)
    _, cr, cl, design, res = scored[0]
    (cr, cl), design, res, moves = _refine(ctx, (cr, cl), design, res)
    search["checks"] = ctx.checks
    search["refinements"] = moves
    search["ties"] = len(winners)
    final = check_admissible(design, tol)  # the returned design, verified as returned
    if not final.admissible:  # pragma: no cover - _check already admitted this exact design
        return result(failure=_fail(ctx, final.failures[0], "the assembled design re-check failed"))
    tc = tolerance_class(design, tol=tol)
    return result(
        found=True,
        design=design,
        check=final,
        tclass=tc,
        contact_length_mm=contact_length(design),
    )
