"""``jawqc tolerance DESIGN.json [-o CLASS.json] [--format json|text] [--svg DIR]
[--part-name NAME] [--design-name NAME] [--profile-cutoff MM] [--section-cutoff MM]
[--profile-end-trim MM] [--min-defect MM]``.

Problem (2) (MECHANICS.md §10): the tolerance class [J_min, J_max] of a design. Exit 0 on a
completed computation (also when J_max is not admissible: lambda_max is then null), 2 with one
line ``jawqc: error: ...`` on a malformed design or unreadable file, 1 on other failures and
when the class's self-check fails (J_min or a rechecked J(lambda) not admissible with the
class's A, A', issue 10 item 2): the class is then printed but no class file is written.
``-o`` writes the class file atomically (temporary file in the same directory + rename).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from service.commands._common import cli_error

if TYPE_CHECKING:
    from core.tolerances import MeasurandParams

__all__ = ["add_arguments", "measurand_of", "run", "write_atomic"]


def measurand_of(**given: float | None) -> MeasurandParams | None:
    """The class's measurand parameters from the ones given (None when none is): the others
    keep their defaults; out-of-range values are a DesignError naming the parameter."""
    from core.errors import DesignError
    from core.tolerances import DEFAULT_MEASURAND

    chosen = {k: float(v) for k, v in given.items() if v is not None}
    if not chosen:
        return None
    out = dataclasses.replace(DEFAULT_MEASURAND, **chosen)
    try:
        out.check()
    except ValueError as exc:
        raise DesignError(str(exc)) from None
    return out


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
    measurand = parser.add_argument_group(
        "measurand parameters",
        "how the profile and local defects are measured (stored in the class and its revision "
        "when any is given; else the defaults of core.tolerances.MeasurandParams)",
    )
    measurand.add_argument(
        "--profile-cutoff", type=float, default=None, metavar="MM",
        help="Gaussian profile filter cut-off along the profile, mm (default 8)",
    )  # fmt: skip
    measurand.add_argument(
        "--section-cutoff", type=float, default=None, metavar="MM",
        help="the same filter's cut-off across the profile sections, mm (default 8)",
    )  # fmt: skip
    measurand.add_argument(
        "--profile-end-trim", type=float, default=None, metavar="MM",
        help="length cut from both ends of a contact face before its profile, mm (default 1)",
    )  # fmt: skip
    measurand.add_argument(
        "--min-defect", type=float, default=None, metavar="MM",
        help="smallest local defect (extent along or across the profile), mm (default 1)",
    )  # fmt: skip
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


def run(args: argparse.Namespace) -> int:
    """Compute the class; print it; optionally write the class file and the pictures."""
    from core.errors import DesignError, JawqcError
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class
    from core.tolerances import DEFAULT_TOL
    from service.reports.to_json import class_file_json, class_json
    from service.reports.to_text import class_text

    try:
        raw = Path(args.design).read_bytes()
    except OSError as exc:
        return cli_error(f"cannot read {args.design}: {exc.strerror or exc}")
    try:
        design = parse_design(raw)
        sigma = DEFAULT_TOL.scanner_sigma if args.scanner_sigma is None else args.scanner_sigma
        tclass = tolerance_class(
            design,
            t_vertex=args.t_vertex,
            t_profile=args.t_profile,
            scanner_sigma=sigma,
            measurand=measurand_of(
                cutoff_mm=args.profile_cutoff,
                section_cutoff_mm=args.section_cutoff,
                end_trim_mm=args.profile_end_trim,
                min_defect_mm=args.min_defect,
            ),
        )
    except DesignError as exc:
        return cli_error(f"{args.design}: {exc}")
    except JawqcError as exc:
        return cli_error(exc, 1)
    for flag, name in (("--part-name", args.part_name), ("--design-name", args.design_name)):
        if name is not None and not name.strip():
            return cli_error(f"{flag} must not be empty")
    tclass = tclass.labelled(part_name=args.part_name, design_name=args.design_name)
    if tclass.self_check_ok is False:  # the class would promise more than Problem (1) admits
        sys.stdout.write(class_json(tclass) if args.format == "json" else class_text(tclass))
        return cli_error(f"{tclass.self_check_reason}; no class file written", 1)
    if args.output:
        out = Path(args.output)
        if not out.parent.is_dir():
            return cli_error(f"output directory {out.parent} does not exist")
        write_atomic(out, class_file_json(tclass))
    if args.svg:
        from service.figures.mechanics import write_class_figures

        svg_dir = Path(args.svg)
        svg_dir.mkdir(parents=True, exist_ok=True)
        skipped: list[tuple[str, str]] = []
        write_class_figures(tclass, svg_dir, skipped=skipped)
        for name, why in skipped:
            print(f"jawqc: note: {name} not drawn: {' '.join(why.split())}", file=sys.stderr)
    sys.stdout.write(class_json(tclass) if args.format == "json" else class_text(tclass))
    return 0
