"""``jawqc report inspection|batch|spc|design-spc ID --url URL --key KEY [--format F] -o FILE``.

Fetches a report from a running service (``jawqc serve``) with the standard library's HTTP
client: an inspection's ``report.pdf|csv|qif``, a batch's ``report.csv|pdf|json``, a class
revision's or a design's ``spc.json|csv|pdf`` (with ``--station --lot --created-after
--created-before``). ``--url`` defaults to ``$JAWQC_URL`` or http://127.0.0.1:8000, ``--key``
to ``$JAWQC_API_KEY``. The body is written to ``-o FILE`` (through a temp file and a rename), or
to stdout unless it is a PDF on a terminal. Exit 0 when the report was written; 1 when the
service answered a problem (its ``type`` and ``detail`` are printed) or cannot be reached; 2 on
usage errors (no key, an unwritable output).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from service.commands._common import cli_error, write_atomic

__all__ = ["KINDS", "add_arguments", "run"]

#: what can be fetched -> (path template, formats, default format)
KINDS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "inspection": ("/v1/inspections/{id}/report.{fmt}", ("pdf", "csv", "qif"), "pdf"),
    "batch": ("/v1/batches/{id}/report.{fmt}", ("csv", "pdf", "json"), "pdf"),
    "spc": ("/v1/tolerance-classes/{id}/spc.{fmt}", ("json", "csv", "pdf"), "pdf"),
    "design-spc": ("/v1/designs/{id}/spc.{fmt}", ("json", "csv", "pdf"), "pdf"),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc report``."""
    parser.add_argument("kind", choices=tuple(KINDS), help="what to fetch")
    parser.add_argument(
        "id", metavar="ID", help="inspection id, batch id, class revision or design id"
    )
    parser.add_argument(
        "--url",
        default=os.environ.get("JAWQC_URL", "http://127.0.0.1:8000"),
        help="the service (default $JAWQC_URL or http://127.0.0.1:8000)",
    )
    parser.add_argument(
        "--key", default=os.environ.get("JAWQC_API_KEY"), help="API key (default $JAWQC_API_KEY)"
    )
    parser.add_argument("--format", default=None, help="pdf, csv, qif or json (by kind)")
    parser.add_argument("-o", "--output", metavar="FILE", help="write the report to FILE")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds (default 120)")
    for name in ("station", "lot", "created-after", "created-before"):
        parser.add_argument(f"--{name}", default=None, help=f"SPC filter: {name.replace('-', '_')}")


def _url(args: argparse.Namespace, fmt: str) -> str:
    template, _, _ = KINDS[args.kind]
    path = template.format(id=urllib.parse.quote(args.id, safe=""), fmt=fmt)
    query = {
        k: v
        for k, v in (
            ("station", args.station),
            ("lot", args.lot),
            ("created_after", args.created_after),
            ("created_before", args.created_before),
        )
        if v is not None
    }
    if query and not args.kind.endswith("spc"):
        raise ValueError("--station, --lot, --created-after, --created-before filter SPC only")
    base = str(args.url).rstrip("/")
    return base + path + (f"?{urllib.parse.urlencode(query)}" if query else "")


def _problem(exc: urllib.error.HTTPError) -> str:
    try:
        doc = json.loads(exc.read() or b"{}")
    except ValueError:
        doc = {}
    slug = str(doc.get("type", "")).rsplit(":", 1)[-1] or "http-error"
    detail = doc.get("detail") or doc.get("title") or exc.reason
    return f"{exc.code} {slug}: {detail}"


def run(args: argparse.Namespace) -> int:
    """Run ``jawqc report``."""
    _, formats, default = KINDS[args.kind]
    fmt = (args.format or default).lower()
    if fmt not in formats:
        return cli_error(f"a {args.kind} report is one of {', '.join(formats)}, not {fmt!r}")
    if not args.key:
        return cli_error("give --key or set JAWQC_API_KEY")
    try:
        url = _url(args, fmt)
    except ValueError as exc:
        return cli_error(exc)
    if not url.startswith(("http://", "https://")):
        return cli_error(f"--url must be http:// or https://, not {args.url!r}")
    req = urllib.request.Request(url, headers={"X-API-Key": args.key, "Accept": "*/*"})
    try:
        with urllib.request.urlopen(req, timeout=args.timeout) as resp:
            body = resp.read()
    except urllib.error.HTTPError as exc:
        return cli_error(_problem(exc), 1)
    except (urllib.error.URLError, OSError) as exc:
        reason = getattr(exc, "reason", exc)
        return cli_error(f"cannot reach {args.url}: {reason}", 1)
    if args.output:
        try:
            write_atomic(Path(args.output), body)
        except OSError as exc:
            return cli_error(f"cannot write {args.output}: {exc.strerror or exc}", 2)
        return 0
    if fmt == "pdf" and sys.stdout.isatty():
        return cli_error("a PDF is not written to a terminal: give -o FILE", 2)
    sys.stdout.flush()
    sys.stdout.buffer.write(body)
    sys.stdout.flush()
    return 0
