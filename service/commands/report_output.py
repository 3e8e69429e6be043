"""``jawqc inspect --format json|text|pdf|csv|qif [-o FILE] [--serial --station --operator --lot]``.

The report formats are the registry ``service.reports.context.REPORT_FORMATS`` (the same
renderers as ``GET /v1/inspections/{id}/report.*``); offline the part and design names come
from the class file (``jawqc tolerance --part-name --design-name``) and the time is the time
of the run (UTC). ``-o FILE`` writes any format to a file (through a temporary file in the
same directory and a rename); without it the output goes to stdout, except a PDF, which is
never written to a terminal. A write error is a usage error (exit 2); otherwise the exit code
stays 0 whenever a verdict was reached.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from service.commands._common import cli_error, write_atomic

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.pipeline import InspectionResult

__all__ = ["REPORT_NAMES", "add_report_arguments", "write_output"]


def _names() -> tuple[str, ...]:
    from service.reports.context import REPORT_FORMATS

    return tuple(f.name for f in REPORT_FORMATS)


#: the report formats of ``--format`` besides json and text
REPORT_NAMES: tuple[str, ...] = _names()


def add_report_arguments(parser: argparse.ArgumentParser) -> None:
    """``-o`` and the metadata printed on the reports."""
    parser.add_argument("-o", "--output", metavar="FILE", help="write the output to FILE")
    for name, what in (
        ("serial", "serial number of the jaw"),
        ("station", "QC station"),
        ("operator", "operator"),
        ("lot", "production lot"),
    ):
        parser.add_argument(f"--{name}", default=None, help=f"{what} (printed on the reports)")


def write_output(
    args: argparse.Namespace,
    result: InspectionResult,
    tclass: ToleranceClass,
    *,
    text: Callable[[dict[str, Any]], str],
) -> int:
    """Render ``result`` as ``args.format`` (``text`` renders the text format) and write it to
    ``args.output`` or stdout; returns the exit code."""
    if args.format == "json":
        body = (json.dumps(result.to_dict(), indent=2) + "\n").encode("utf-8")
    elif args.format == "text":
        body = text(result.to_dict()).encode("utf-8")
    else:
        from service.reports.context import offline_context, report_format

        ctx = offline_context(
            result,
            tclass,
            serial=args.serial,
            station=args.station,
            operator=args.operator,
            lot=args.lot,
        )
        body = report_format(args.format).render(ctx)
    if args.output:
        out = Path(args.output)
        try:
            write_atomic(out, body)
        except OSError as exc:
            return cli_error(f"cannot write {out}: {exc.strerror or exc}", 2)
        return 0
    if args.format == "pdf" and sys.stdout.isatty():
        return cli_error("a PDF is not written to a terminal: give -o FILE", 2)
    sys.stdout.flush()
    sys.stdout.buffer.write(body)
    sys.stdout.flush()
    return 0
