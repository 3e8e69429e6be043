"""``jawqc inspect SCAN --class CLASS.json --side left|right``: judge one jaw scan offline.

Exit 0 whenever a verdict was reached (pass, fail or inconclusive, including characteristics
that could not be measured); 2 with one line ``jawqc: error: ...`` when the scan or the class
file cannot be read (unreadable, truncated, NaN, wrong units, other jaw side, ...); 1 when the
scan cannot be aligned at all or on any other failure. ``--format pdf|csv|qif`` and ``-o``:
:mod:`service.commands.report_output`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from service.commands._common import cli_error
from service.commands.report_output import REPORT_NAMES, add_report_arguments, write_output

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc inspect``."""
    from core.scan.formats import file_extensions, format_names

    parser.add_argument("scan", metavar="SCAN", help=f"scan file: {' '.join(file_extensions())}")
    parser.add_argument(
        "--class",
        dest="tclass",
        required=True,
        metavar="CLASS.json",
        help="tolerance-class file written by 'jawqc tolerance -o'",
    )
    parser.add_argument(
        "--side", required=True, choices=("left", "right"), help="which jaw was scanned"
    )
    parser.add_argument(
        "--format",
        choices=("json", "text", *REPORT_NAMES),
        default="json",
        help="json or text, or a report: pdf (the A4 page to sign), csv, qif (QIF 3 Results)",
    )
    add_report_arguments(parser)
    parser.add_argument(
        "--svg", metavar="PATH", help="write the overlay picture (.svg, or .png by extension)"
    )
    parser.add_argument("--png", metavar="PATH", help="also write the overlay as PNG")
    parser.add_argument(
        "--alignment",
        choices=("datum", "best-fit", "fixture"),
        default="datum",
        help="datum: D1|D2|D3, falling back to a support-plane simulator, the --fixture frame, "
        "a best fit on the non-functional faces (default); best-fit or fixture: forced",
    )
    parser.add_argument(
        "--fixture",
        metavar="FIXTURE.json",
        default=None,
        help="the station's calibrated fixture frame: {scan_from_jaw: 4x4 row-major mm, "
        "u_translation_mm, u_rotation_deg} (as a station's fixture document)",
    )
    parser.add_argument(
        "--scan-format",
        default=None,
        type=str.lower,
        choices=format_names(),
        help="read the file as this format whatever its name (default: the extension's)",
    )
    parser.add_argument(
        "--scan-index",
        type=int,
        default=None,
        metavar="N",
        help="E57 with several scans: inspect only scan N (0-based, in the file's frame); "
        "default: every scan merged with its stored pose",
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="RANSAC seed (default fixed: reproducible)"
    )


def run(args: argparse.Namespace) -> int:
    """Read the class and the scan, inspect, print, write pictures."""
    from core.errors import AlignmentError, DesignError, JawqcError, ScanError
    from core.mechanics.tolerance_class import ToleranceClass
    from core.scan.pipeline import InspectOptions, inspect_scan

    try:
        raw = Path(args.tclass).read_bytes()
    except OSError as exc:
        return cli_error(f"cannot read {args.tclass}: {exc.strerror or exc}", 2)
    try:
        tclass = ToleranceClass.from_dict(raw)
    except DesignError as exc:
        return cli_error(f"{args.tclass}: {exc}", 2)
    fixture = None
    if args.fixture is not None:
        import json

        from core.scan.alignment import FixtureFrame

        try:
            fixture = FixtureFrame.from_dict(json.loads(Path(args.fixture).read_bytes()))
        except OSError as exc:
            return cli_error(f"cannot read {args.fixture}: {exc.strerror or exc}", 2)
        except ValueError as exc:  # json.JSONDecodeError is a ValueError
            return cli_error(f"{args.fixture}: {exc}", 2)
    if args.alignment == "fixture" and fixture is None:
        return cli_error("--alignment fixture needs --fixture FIXTURE.json", 2)
    opt = InspectOptions(
        alignment=args.alignment,
        fmt=args.scan_format,
        scan_index=args.scan_index,
        fixture=fixture,
    )
    try:
        result = inspect_scan(args.scan, tclass, args.side, options=opt, rng=args.seed)
    except ScanError as exc:
        return cli_error(exc, 2)
    except AlignmentError as exc:
        return cli_error(f"{args.scan}: {exc}", 1)
    except JawqcError as exc:
        return cli_error(exc, 1)
    doc = result.to_dict()
    if args.svg or args.png:
        from service.figures.overlay import write_overlay

        data = result.overlay_data()
        if args.svg:
            write_overlay(data, args.svg)
        if args.png:
            write_overlay(data, Path(args.png).with_suffix(".png"))
    from service.reports.to_json import inspection_json
    from service.reports.to_text import inspection_text

    if args.format in REPORT_NAMES or args.output:
        return write_output(args, result, tclass, text=inspection_text)
    sys.stdout.write(inspection_json(doc) if args.format == "json" else inspection_text(doc))
    return 0
