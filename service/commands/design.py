"""``jawqc design PART.json [-o DESIGN.json] [--svg DIR] [--format json|text] [--max-checks N]``.

J_max synthesis (issue 15, ``core.mechanics.synthesis``): the maximal admissible jaw design of a
part document (the design JSON without ``jaws``; ``-`` reads stdin). ``-o`` writes the design
document (contacts undeclared) atomically, ready for ``jawqc check`` and ``jawqc tolerance``;
``--svg DIR`` writes the pictures of its class (jaws at theta_f with J_min, toppling graph,
motion snapshots). stdout: the synthesis document (``--format json``) or a summary.

Exit 0 when a design is found, 1 when the part has no admissible jaw (the document with the
failed requirement is still printed; one line ``jawqc: error: no admissible jaw: ...`` on stderr;
nothing written), 2 with one line on a malformed part document or an unreadable file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from service.commands._common import cli_error, write_atomic

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc design``."""
    parser.add_argument(
        "part", metavar="PART.json", help="part document: a design without jaws, - for stdin"
    )
    parser.add_argument("-o", "--output", metavar="DESIGN.json", help="write the design here")
    parser.add_argument("--svg", metavar="DIR", help="write the pictures (SVG) into this directory")
    parser.add_argument("--format", choices=("json", "text"), default="json", help="stdout format")
    parser.add_argument(
        "--max-checks",
        type=int,
        default=None,
        help="budget of admissibility checks of the search (default 240)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``jawqc design``."""
    from core.errors import DesignError, JawqcError
    from core.mechanics.design import design_to_dict
    from core.mechanics.synthesis import SynthesisOptions, synthesize_jaws
    from service.reports.synthesis import synthesis_json, synthesis_text

    if args.max_checks is not None and args.max_checks < 1:
        return cli_error("--max-checks must be at least 1")
    out = Path(args.output) if args.output else None
    if out is not None and not out.parent.is_dir():
        return cli_error(f"output directory {out.parent} does not exist")
    try:
        raw = sys.stdin.buffer.read() if args.part == "-" else Path(args.part).read_bytes()
    except OSError as exc:
        return cli_error(f"cannot read {args.part}: {exc.strerror or exc}")
    opts = SynthesisOptions()
    if args.max_checks is not None:
        opts = SynthesisOptions(max_checks=args.max_checks)
    try:
        res = synthesize_jaws(raw, options=opts)
    except DesignError as exc:
        return cli_error(f"{args.part}: {exc}")
    except JawqcError as exc:
        return cli_error(f"synthesis failed: {exc}", 1)
    doc = res.to_dict()
    text = synthesis_text(doc) if args.format == "text" else synthesis_json(doc)
    if not res.found or res.design is None or res.tclass is None:
        sys.stdout.write(text)
        f = res.failure
        why = "unknown" if f is None else f"{f.requirement}: {f.reason}"
        return cli_error(f"no admissible jaw: {why}", 1)
    if out is not None:
        design_text = synthesis_json(design_to_dict(res.design))
        write_atomic(out, design_text.encode("utf-8"))
    if args.svg:
        from service.figures.mechanics import write_class_figures

        svg_dir = Path(args.svg)
        svg_dir.mkdir(parents=True, exist_ok=True)
        skipped: list[tuple[str, str]] = []
        write_class_figures(res.tclass, svg_dir, skipped=skipped)
        for name, why in skipped:
            print(f"jawqc: note: {name} not drawn: {' '.join(why.split())}", file=sys.stderr)
    sys.stdout.write(text)
    return 0
