"""``jawqc check DESIGN.json [--format json|text]``: Problem (1), is the jaw design admissible?

Exit 0 on a completed computation whatever the verdict (validation codes such as INPUT_PART are
results: ``admissible: false``), 2 with one line ``jawqc: error: ...`` on a malformed design or an
unreadable file, 1 on other failures. ``DESIGN.json`` may be ``-`` for stdin.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from service.commands._common import cli_error

__all__ = ["HINTS", "add_arguments", "run", "text_report"]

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
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc check``."""
    parser.add_argument(
        "design", metavar="DESIGN.json", help="design document (docs/formats.md), - for stdin"
    )
    parser.add_argument("--format", choices=("json", "text"), default="json", help="stdout format")


def _fmt_iv(ivs: list[list[float]]) -> str:
    return " ∪ ".join(f"[{a:.2f}°, {b:.2f}°]" for a, b in ivs)


def text_report(result: dict[str, Any]) -> str:
    """A readable summary of the §11 tree: verdict, each failed condition with its theta
    interval and margin, and what to change."""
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
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    """Run ``jawqc check``."""
    from core.errors import DesignError, JawqcError
    from core.mechanics.admissibility import check_admissible
    from core.mechanics.design import parse_design

    try:
        text = sys.stdin.buffer.read() if args.design == "-" else Path(args.design).read_bytes()
    except OSError as e:
        return cli_error(f"cannot read {args.design}: {e.strerror or e}")
    try:
        design = parse_design(text)
    except DesignError as e:
        return cli_error(f"{args.design}: {e}")
    try:
        result = check_admissible(design).to_dict()
    except JawqcError as e:  # geometry a sub-computation cannot handle: not the user's input format
        print(f"jawqc: error: check failed: {' '.join(str(e).split())}", file=sys.stderr)
        return 1
    if args.format == "text":
        print(text_report(result))
    else:
        print(json.dumps(result, indent=2, allow_nan=False))
    return 0
