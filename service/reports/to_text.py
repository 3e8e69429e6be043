"""Readable text reports: an admissibility check, an inspection, a tolerance class.

Each function returns the whole report, ending with a newline (what ``jawqc check``,
``jawqc inspect`` and ``jawqc tolerance`` print with ``--format text``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = ["HINTS", "check_text", "class_text", "inspection_text"]

#: What a tooling engineer can change, per failure code (MECHANICS.md §1-§10).
HINTS: dict[str, str] = {
    "INPUT_PART": "fix the part polygon: strictly convex, counter-clockwise, v1 = (0, 0), v2 on the table",
    "INPUT_COM": "the COM must lie strictly inside the part and above e1 (0 < x_c < x2)",
    "INPUT_THETA": "theta_f must lie in (0, theta_land): P must stay the only table contact",
    "INPUT_FRICTION": "friction ranges need 0 <= min <= max; vertex_clearance and min_contact_length >= 0",
    "INPUT_SEGMENT": "every segment must lie on one part edge at theta_f (within tol_on_edge), not horizontal",
    "WRONG_SIDE": "jaw R segments belong on edges facing +x at theta_f, jaw L on edges facing -x",
    "INPUT_PLATE": "the plate front must lie behind every module endpoint; z_lo > 0, z_hi > z_lo, t > 0",
    "INPUT_CONTACT": "a declared toppling/pushing vertex must be an endpoint of a segment of its jaw",
    "INPUT_CONTACT_AMBIGUOUS": "make one endpoint clearly touch first at theta = 0 (lengthen or shorten the "
    "module that ties, or declare the contact)",
    "CONTACT_MISMATCH": "the jaw first touches the part elsewhere: drop the declaration or move that "
    "endpoint so it touches first",
    "CONTACT_LOST": "a contact point leaves the part boundary: lower A (or A') below the part's top",
    "EPS_MOVING": "a contact passes closer than vertex_clearance to a part vertex: move the contact or "
    "reduce the clearance (a contact-edge switch needs clearance 0)",
    "TOPPLE_KIN": "closing the jaws does not rotate the part counter-clockwise: raise A (above the "
    "toppling function H) or lower A'",
    "SEPARATION": "a jaw contact force turns negative (the contact separates): move A/A' out of the "
    "force-infeasible band of the toppling graph or narrow the gripper friction range",
    "LIFTOFF": "the pivot P would lift off the table: lower the gripper friction or tilt A''s edge less",
    "JAM": "the part can wedge between the jaws and the table: move A out of the wedge band of the "
    "toppling graph or lower the friction",
    "INIT_AMBIGUOUS": "at theta = 0 closing also allows clockwise tipping about v2: raise A or move A' "
    "lower",
    "PUSH_JAM": "pushing would wedge the part against the table: lower mu_gripper at A'",
    "PUSH_LIFT": "pushing would lift the part: lower A' or its friction",
    "PUSH_TIP": "pushing would tip the part about v2 (or P): lower A' or reduce table friction",
    "TRAJ_COLLISION": "a jaw cuts into the part during toppling: shorten or trim the module that "
    "collides (see the theta interval and depth) or move the plate back",
    "FORM_CLOSURE": "the final grasp is not in form closure: add or lengthen segments on more edges",
    "EPS_FINAL": "an endpoint is closer than vertex_clearance to the end of its edge: shorten the segment",
    "LENGTH": "a segment is shorter than min_contact_length: lengthen it",
    "EVAL_ERROR": "a stage of the evaluation failed (see evaluation errors): the design is not "
    "admissible until it evaluates; report it with the design file",
}


def _fmt_iv(ivs: list[list[float]]) -> str:
    return " ∪ ".join(f"[{a:.2f}°, {b:.2f}°]" for a, b in ivs)


def check_text(result: dict[str, Any]) -> str:
    """A readable summary of the Problem (1) tree (``AdmissibilityResult.to_dict()``, MECHANICS.md
    §11): verdict, each failed condition with its theta interval and margin, and what to change
    (``jawqc check --format text``)."""
    out: list[str] = []
    ok = result["admissible"]
    out.append(f"admissible: {'yes' if ok else 'NO'}")
    if result["failures"]:
        out.append(f"failures: {', '.join(result['failures'])}")
    val = result["validation"]
    for e in val["errors"]:
        out.append(f"  [{e['code']}] {e['message']}")
    if val.get("stopped"):
        out.append("  (evaluation stopped at validation, MECHANICS.md §1)")
    for e in result.get("evaluation_errors") or []:
        out.append(f"  [EVAL_ERROR] stage {e['stage']}: {e['error']}: {e['message']}")
    c = result.get("contacts")
    if c:
        for role in ("toppling", "pushing"):
            u = c["used"][role]
            idf = c["identified"][role]
            src = c["source"][role]
            where = "undefined" if u is None else f"({u[0]:.3f}, {u[1]:.3f})"
            extra = ""
            if "endpoint" in idf:
                extra = f", identified {idf['endpoint']}"
                if idf.get("lead_mm") is not None:
                    extra += f" (lead {idf['lead_mm']:.2f} mm over {idf['runner_up']['touch']})"
            elif "reason" in idf:
                extra = f", identification failed: {idf['reason']}"
            name = "A  (toppling)" if role == "toppling" else "A' (pushing) "
            out.append(f"{name}: {where} [{src}]{extra}")
    top = result.get("toppling")
    if top:
        if top["ok"]:
            m = top["margins"]
            out.append(
                "toppling: ok  (min u_L {u:.2f} mm/rad, N_A {a:.3f} W, N_A' {b:.3f} W, N_P {p:.3f} W, "
                "wedge {w:.3f}, clearance {e:.3f} mm)".format(
                    u=m["u_L"], a=m["N_A"], b=m["N_A'"], p=m["N_P"], w=m["wedge"], e=m["eps"]
                )
            )
        else:
            out.append(
                f"toppling: FAILS from theta = {top['fail_theta_deg']:.2f}° ({top['fail_code']})"
            )
            for code, ivs in top["intervals"].items():
                out.append(f"  {code} on {_fmt_iv(ivs)}")
                crit = top.get("critical_friction", {}).get(code)
                if crit:
                    mu_a2 = crit["mu_A'"]
                    out.append(
                        f"    worst friction corner at {crit['theta_deg']:.2f}°: {crit['force']} = "
                        f"{crit['N']:.3g} W with mu_A = {crit['mu_A']:g}, mu_A' = {mu_a2:g}, "
                        f"mu_s = {crit['mu_s']:g}"
                    )
        for s in top["switches"]:
            out.append(
                f"  switch: {s['contact']} contact passes {s['vertex']} at {s['theta_deg']:.3f}° "
                f"({s['from_edge']} -> {s['to_edge']})"
            )
    push = result.get("pushing")
    if push:
        state = "ok" if push["ok"] else "FAILS " + ", ".join(push["fail_codes"])
        margin = push["margin_mm"]
        shown = "n/a" if margin is None else f"{margin:.2f} mm"
        out.append(f"pushing: {state}  (x_N margin {shown})")
    ini = result.get("initiation")
    if ini:
        out.append(
            f"initiation: {'ok' if ini['ok'] else 'FAILS'}  (rate {ini['rate_mm_per_rad']:.2f} mm/rad)"
        )
    tr = result.get("trajectory")
    if tr:
        if tr["ok"]:
            out.append("trajectory: clear")
        else:
            for side in tr["jaws"]:
                depth = tr["max_depth_mm"][side]
                out.append(
                    f"trajectory: jaw {side} collides on {_fmt_iv(tr['intervals'][side])} "
                    f"(depth up to {depth:.2f} mm)"
                )
    fc = result.get("form_closure")
    if fc:
        out.append(
            f"form closure: {'ok' if fc['ok'] else 'FAILS'}  (rank {fc['rank']}, t* {fc['lp_t']:.4f}, "
            f"margin {fc['margin']:.4f})"
        )
    if result.get("eps_final_margin") is not None:
        out.append(f"eps_final margin: {result['eps_final_margin']:.4f} mm")
    for note in result.get("notes", []):
        out.append(f"note: {note}")
    if result["failures"]:
        out.append("what to change:")
        for code in result["failures"]:
            out.append(f"  {code}: {HINTS.get(code, 'see docs/mechanics.md')}")
    return "\n".join(out) + "\n"


def _point(p: list[float] | None) -> str:
    return "-" if p is None else f"({p[0]:.4f}, {p[1]:.4f})"


def inspection_text(doc: dict[str, Any]) -> str:
    """A short human report of an inspection result (``InspectionResult.to_dict()``, the API's
    ``result``; ``jawqc inspect --format text``)."""
    lines = [
        f"verdict: {doc['verdict'].upper()}   (jaw {doc['side']}, alignment {doc['alignment']}, "
        f"{doc['points_used']} of {doc['n_points']} points used)"
    ]
    lines.append("segments (W, mm):")
    for s in doc["segments"]:
        dev = "-" if s["profile_dev"] is None else f"{s['profile_dev']:.4f} ± {s['U']:.4f}"
        lines.append(f"  {s['label']}: p {_point(s['p'])}  q {_point(s['q'])}  profile {dev}")
    lines.append("characteristics:")
    for c in doc["characteristics"]:
        val = "-" if c["value"] is None else f"{c['value']:.4f}"
        lim = f"[{'-' if c['lower'] is None else c['lower']}, {'-' if c['upper'] is None else round(c['upper'], 4)}]"
        why = f"  ({c['reason']})" if c["reason"] else ""
        lines.append(
            f"  {c['decision']:>12}  {c['name']:<18} {val} U {c['U']:.4f} limits {lim}{why}"
        )
    lines.append(f"admissible: {doc['admissible']}")
    for n in doc.get("notes", []):
        lines.append(f"note: {n}")
    return "\n".join(lines) + "\n"


def class_text(tclass: ToleranceClass) -> str:
    """A short human summary of a tolerance class (``jawqc tolerance --format text``)."""
    lines = []
    chk = tclass.check
    lines.append(f"J_max admissible: {'yes' if chk.admissible else 'no'}")
    if not chk.admissible:
        lines.append(f"  failures: {', '.join(chk.failures) or '-'}")
    for name, pt in (
        ("A  (toppling)", tclass.toppling_vertex),
        ("A' (pushing) ", tclass.pushing_vertex),
    ):
        lines.append(
            f"{name}: " + ("undefined" if pt is None else f"({pt[0]:.3f}, {pt[1]:.3f}) mm")
        )
    if tclass.lambda_max is not None:
        lines.append(f"lambda_max: {tclass.lambda_max:.6f} mm (binding {tclass.binding})")
    else:
        lines.append("lambda_max: null (the class is empty: J_max is not admissible)")
        if tclass.lambda_fc_length_diagnostic is not None:
            lines.append(
                "  diagnostic only, form closure + length bound: "
                f"{tclass.lambda_fc_length_diagnostic:.6f} mm ({tclass.diagnostic_binding})"
            )
    for label, b in sorted(tclass.length_bounds.items()):
        lines.append(f"  length bound {label}: {b:.6f} mm")
    if tclass.j_min is not None:
        lines.append("J_min segments:")
        for side, js in (("right", tclass.j_min.right), ("left", tclass.j_min.left)):
            for k, (p, q) in enumerate(js.segments):
                tag = ("R" if side == "right" else "L") + str(k + 1)
                ln = float(((q - p) ** 2).sum() ** 0.5)
                lines.append(
                    f"  {tag}: ({p[0]:.6f}, {p[1]:.6f}) -> ({q[0]:.6f}, {q[1]:.6f}), length {ln:.6f} mm"
                )
        rc = tclass.j_min_check or {}
        lines.append(
            f"J_min re-check: admissible {rc.get('admissible')}, same A/A' {rc.get('same_contacts')}"
        )
        node = rc.get("recheck")
        if node:  # binding RECHECK (issue 10 item 2): the re-check lowered lambda_max
            fail = node.get("first_failure") or {}
            lines.append(
                f"class re-check: lambda_max lowered from {node.get('lambda_unchecked'):.6f} mm; "
                f"first failure {', '.join(fail.get('failures') or []) or '-'} at lambda = "
                f"{fail.get('lambda', float('nan')):.6f} mm (same A/A' {fail.get('same_contacts')}); "
                f"{'passes' if node.get('ok') else 'STILL FAILS'} after {node.get('checked')} checks"
            )
    lines.append(
        f"limits: t_vertex {tclass.t_vertex} mm, t_profile {tclass.t_profile} mm, "
        f"scanner sigma {tclass.scanner_sigma} mm"
    )
    lines.append(f"revision: {tclass.revision}")
    if tclass.part_name or tclass.design_name:
        lines.append(f"part: {tclass.part_name or '-'}, design: {tclass.design_name or '-'}")
    return "\n".join(lines) + "\n"
