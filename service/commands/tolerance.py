"""``jawqc tolerance DESIGN.json [-o CLASS.json] [--format json|text] [--svg DIR]
[--part-name NAME] [--design-name NAME]``.

Problem (2) (MECHANICS.md §10): the tolerance class [J_min, J_max] of a design. Exit 0 on a
completed computation (also when J_max is not admissible: lambda_max is then null), 2 with one
line ``jawqc: error: ...`` on a malformed design or unreadable file, 1 on other failures.
``-o`` writes the class file atomically (temporary file in the same directory + rename).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from service.commands._common import cli_error

__all__ = ["add_arguments", "result_dict", "run", "text_report", "write_atomic"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc tolerance``."""
    parser.add_argument("design", metavar="DESIGN.json", help="design document (docs/formats.md)")
    parser.add_argument("-o", "--output", metavar="CLASS.json", help="write the class file here")
    parser.add_argument("--format", choices=("json", "text"), default="json", help="stdout format")
    parser.add_argument("--svg", metavar="DIR", help="write the pictures (SVG) into this directory")
    parser.add_argument("--t-vertex", type=float, default=0.10, help="limit on A/A' position, mm")
    parser.add_argument("--t-profile", type=float, default=0.10, help="line-profile zone width, mm")
    parser.add_argument(
        "--scanner-sigma", type=float, default=None, help="scanner 1-sigma accuracy, mm"
    )
    parser.add_argument(
        "--part-name", default=None, help="part name printed on reports (not in the revision)"
    )
    parser.add_argument(
        "--design-name", default=None, help="design name printed on reports (not in the revision)"
    )


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same directory and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def result_dict(tclass: Any) -> dict[str, Any]:
    """The JSON printed on stdout: the class file plus the J_max diagnostics tree."""
    out = tclass.to_dict()
    out["check"] = tclass.check.to_dict()
    return out


def text_report(tclass: Any) -> str:
    """A short human summary of the class."""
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
    lines.append(
        f"limits: t_vertex {tclass.t_vertex} mm, t_profile {tclass.t_profile} mm, "
        f"scanner sigma {tclass.scanner_sigma} mm"
    )
    lines.append(f"revision: {tclass.revision}")
    if tclass.part_name or tclass.design_name:
        lines.append(f"part: {tclass.part_name or '-'}, design: {tclass.design_name or '-'}")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    """Compute the class; print it; optionally write the class file and the pictures."""
    from core.errors import DesignError, JawqcError
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.tolerances import DEFAULT_TOL

    try:
        raw = Path(args.design).read_bytes()
    except OSError as exc:
        return cli_error(f"cannot read {args.design}: {exc.strerror or exc}")
    try:
        design = parse_design(raw)
        sigma = DEFAULT_TOL.scanner_sigma if args.scanner_sigma is None else args.scanner_sigma
        tclass = tolerance_class(
            design, t_vertex=args.t_vertex, t_profile=args.t_profile, scanner_sigma=sigma
        )
    except DesignError as exc:
        return cli_error(f"{args.design}: {exc}")
    except JawqcError as exc:
        return cli_error(exc, 1)
    for flag, name in (("--part-name", args.part_name), ("--design-name", args.design_name)):
        if name is not None and not name.strip():
            return cli_error(f"{flag} must not be empty")
    tclass = tclass.labelled(part_name=args.part_name, design_name=args.design_name)
    if args.output:
        out = Path(args.output)
        if not out.parent.is_dir():
            return cli_error(f"output directory {out.parent} does not exist")
        write_atomic(out, json.dumps(tclass.to_dict(), indent=2, sort_keys=True) + "\n")
    if args.svg:
        from service.figures.mechanics import write_class_figures

        svg_dir = Path(args.svg)
        svg_dir.mkdir(parents=True, exist_ok=True)
        skipped: list[tuple[str, str]] = []
        write_class_figures(tclass, svg_dir, skipped=skipped)
        for name, why in skipped:
            print(f"jawqc: note: {name} not drawn: {' '.join(why.split())}", file=sys.stderr)
    if args.format == "json":
        sys.stdout.write(json.dumps(result_dict(tclass), indent=2, sort_keys=True) + "\n")
    else:
        sys.stdout.write(text_report(tclass))
    return 0
