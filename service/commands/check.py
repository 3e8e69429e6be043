"""``jawqc check DESIGN.json [--format json|text]``: Problem (1), is the jaw design admissible?

Exit 0 on a completed computation whatever the verdict (validation codes such as INPUT_PART are
results: ``admissible: false``), 2 with one line ``jawqc: error: ...`` on a malformed design or an
unreadable file, 1 on other failures. ``DESIGN.json`` may be ``-`` for stdin.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from service.commands._common import cli_error

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc check``."""
    parser.add_argument(
        "design", metavar="DESIGN.json", help="design document (docs/formats.md), - for stdin"
    )
    parser.add_argument("--format", choices=("json", "text"), default="json", help="stdout format")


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
    from service.reports.to_json import check_json
    from service.reports.to_text import check_text

    sys.stdout.write(check_text(result) if args.format == "text" else check_json(result))
    return 0
