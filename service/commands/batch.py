"""``jawqc batch DIR|ZIP --class CLASS.json [--manifest M.csv] -o REPORT.csv|.pdf|.json``.

Offline (no server): every scan the manifest names is inspected as ``jawqc inspect`` would
and the batch report is written (the same manifest, columns and renderers as
``POST /v1/batches`` and ``GET /v1/batches/{id}/report.*``: service/batch_input.py,
service/reports/batch_report.py). The manifest is ``--manifest``, else ``manifest.csv`` (or
``manifest.json``) inside DIR or ZIP; its ``file`` column names the scans relative to it. In a
directory, files whose extension names a scan format are the scans; a zip is checked as the
service checks one (entries, expanded size, compression ratio, nested archives, symbolic
links) and its entries are copied into a private temp directory under names of our own.

Progress: a bar on stderr when stderr is a terminal, else one line per scan. Exit 0 when every
item passed; 1 when any failed, was inconclusive, was rejected (read, but could not be
inspected) or refused (could not be read) — the report says which; 2 on usage errors (no
class file, a manifest or archive refusal, an unknown output format, an unwritable output).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as dt
import sys
import tempfile
import time
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from service.commands._common import cli_error, write_atomic

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass
    from service.batch_input import ManifestRow
    from service.reports.batch_report import BatchItemReport

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``jawqc batch``."""
    parser.add_argument("source", metavar="DIR|ZIP", help="a directory or a zip of scans")
    parser.add_argument(
        "--class",
        dest="tclass",
        required=True,
        metavar="CLASS.json",
        help="tolerance-class file written by 'jawqc tolerance -o'",
    )
    parser.add_argument(
        "--manifest",
        metavar="M.csv",
        help="manifest (CSV with a header row, or JSON; columns file, side, "
        "serial, station, operator, lot); default manifest.csv in DIR or ZIP",
    )
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="REPORT",
        help="the batch report: .csv, .pdf or .json (by extension)",
    )
    parser.add_argument(
        "--format",
        choices=("csv", "pdf", "json"),
        default=None,
        help="report format when the extension does not tell",
    )
    parser.add_argument(
        "--alignment",
        choices=("datum", "best-fit"),
        default="datum",
        help="as for jawqc inspect (fixture needs a station's frame: jawqc inspect --fixture)",
    )
    parser.add_argument("--seed", type=int, default=None, help="RANSAC seed (as jawqc inspect)")


@dataclass(frozen=True, slots=True)
class _Scans:
    rows: list[ManifestRow]
    paths: list[Path]
    source: str


class _Refused(Exception):
    """A usage error already printed: exit 2."""


def _report_format(args: argparse.Namespace) -> str:
    if args.format:
        return str(args.format)
    ext = Path(args.output).suffix.lower().lstrip(".")
    if ext in ("csv", "pdf", "json"):
        return ext
    raise _Refused(cli_error(f"{args.output}: give a .csv, .pdf or .json name, or --format"))


def _manifest_bytes(args: argparse.Namespace, found: Path | None) -> tuple[bytes, str]:
    path = Path(args.manifest) if args.manifest else found
    if path is None:
        raise _Refused(cli_error(f"{args.source}: no manifest.csv inside; give --manifest"))
    try:
        return path.read_bytes(), path.name
    except OSError as exc:
        raise _Refused(cli_error(f"cannot read {path}: {exc.strerror or exc}")) from None


def _input_error(err: Exception) -> _Refused:
    return _Refused(cli_error(str(err).replace("\n", "; "), 2))


def _from_dir(args: argparse.Namespace, root: Path) -> _Scans:
    from core.scan.formats import format_for_path
    from service.batch_input import MANIFEST_NAMES, BatchInputError, match_scans, parse_manifest

    found = next((root / n for n in MANIFEST_NAMES if (root / n).is_file()), None)
    data, name = _manifest_bytes(args, found)
    out = Path(args.output).resolve()
    files = sorted(
        p
        for p in root.rglob("*")
        if p.is_file()
        and not p.is_symlink()
        and format_for_path(p) is not None
        and p.resolve() != out
    )
    names = [p.relative_to(root).as_posix() for p in files]
    try:
        rows = parse_manifest(data, name=name)
        pairs = match_scans(rows, names, known_format=lambda n: format_for_path(n) is not None)
    except BatchInputError as err:
        raise _input_error(err) from None
    return _Scans([r for r, _ in pairs], [files[i] for _, i in pairs], "directory")


def _from_zip(args: argparse.Namespace, path: Path, tmp: Path) -> _Scans:
    from core.scan.formats import format_for_path
    from service.batch_input import (
        ArchiveLimits,
        BatchInputError,
        copy_member,
        list_archive,
        match_scans,
        parse_manifest,
        read_member,
    )
    from service.settings import Settings

    fields = Settings.model_fields
    limits = ArchiveLimits(
        max_entries=int(fields["max_archive_entries"].default),
        max_total_bytes=int(fields["max_archive_bytes"].default),
        max_entry_bytes=int(fields["max_upload_bytes"].default),
        max_ratio=float(fields["max_archive_ratio"].default),
    )
    try:
        with zipfile.ZipFile(path) as zf:
            listing = list_archive(zf, limits)
            if args.manifest:
                data, name = _manifest_bytes(args, None)
            elif listing.manifest is not None:
                data, name = read_member(zf, listing.manifest, limits), listing.manifest.name
            else:
                raise _Refused(cli_error(f"{path}: no manifest.csv inside; give --manifest"))
            rows = parse_manifest(data, name=name)
            pairs = match_scans(
                rows,
                [m.name for m in listing.files],
                known_format=lambda n: format_for_path(n) is not None,
            )
            paths = []
            for k, (row, i) in enumerate(pairs):
                fmt = format_for_path(row.file)
                assert fmt is not None
                dest = tmp / f"scan-{k:05d}{fmt.extensions[0]}"  # never the entry's name
                with open(dest, "wb") as fh:
                    copy_member(zf, listing.files[i], fh, limits)
                paths.append(dest)
    except BatchInputError as err:
        raise _input_error(err) from None
    except (zipfile.BadZipFile, OSError) as exc:
        raise _Refused(cli_error(f"{path}: not a readable zip ({exc})")) from None
    return _Scans([r for r, _ in pairs], paths, "archive")


def _problem(exc: BaseException) -> str:
    from service.problems import problem_for_exception

    err = problem_for_exception(exc)
    return f"{err.slug}: {' '.join(str(err.detail or err.title).split())}"


def _inspect_one(
    row: ManifestRow, path: Path, tclass: ToleranceClass, args: argparse.Namespace
) -> BatchItemReport:
    """Read (refused when it cannot be read), inspect (rejected when it cannot be), report."""
    from core.scan.formats import format_for_path, read_scan
    from core.scan.pipeline import InspectOptions, inspect_scan
    from service.reports.batch_report import BatchItemReport

    base: dict[str, Any] = {
        "position": row.row - 1,
        "file": row.file,
        "serial": row.serial,
        "side": row.side,
        "station": row.station,
        "operator": row.operator,
        "lot": row.lot,
        "created_at": dt.datetime.now(dt.UTC),
    }
    fmt = format_for_path(row.file)
    try:
        cloud = read_scan(path, fmt.name if fmt else None)
    except Exception as exc:
        return BatchItemReport(
            **base, state="refused", problem=_problem(exc).replace(path.name, row.file)
        )
    try:
        result = inspect_scan(
            cloud,
            tclass,
            "right" if row.side == "right" else "left",
            rng=args.seed,
            options=InspectOptions(alignment=args.alignment),
        )
    except Exception as exc:
        return BatchItemReport(**base, state="rejected", problem=_problem(exc))
    doc = result.to_dict()
    failed = doc["verdict"] == "fail"
    return BatchItemReport(
        **base,
        state="completed",
        verdict=str(doc["verdict"]),
        characteristics=doc["characteristics"],
        disposition=doc.get("disposition"),
        overlay=result.overlay_data(tclass) if failed else None,
    )


class _Progress:
    """A bar on a terminal, else one line per scan (both on ``out``)."""

    def __init__(self, total: int, out: TextIO) -> None:
        self.total, self.out, self.tty = total, out, out.isatty()
        self.t0 = time.monotonic()

    def done(self, k: int, item: BatchItemReport) -> None:
        what = item.verdict if item.state == "completed" else item.state
        if self.tty:
            width = 30
            filled = round(width * k / max(self.total, 1))
            eta = (time.monotonic() - self.t0) / k * (self.total - k)
            self.out.write(
                f"\r[{'#' * filled}{'.' * (width - filled)}] {k}/{self.total} "
                f"{item.serial} {item.side}: {what}  eta {eta:4.0f} s "
            )
            if k == self.total:
                self.out.write("\n")
        else:
            self.out.write(
                f"{k}/{self.total} {item.file} {item.serial} {item.side}: {what}"
                + (f" ({item.problem})" if item.problem else "")
                + "\n"
            )
        self.out.flush()


@contextlib.contextmanager
def _workdir() -> Iterator[Path]:
    with tempfile.TemporaryDirectory(prefix="jawqc-batch-") as tmp:
        yield Path(tmp)


def run(args: argparse.Namespace) -> int:
    """Run ``jawqc batch``."""
    from core.errors import DesignError
    from core.mechanics.tolerance_class import ToleranceClass
    from service.reports.batch_report import BatchReport, batch_report_format
    from service.reports.context import jawqc_version

    try:
        fmt = _report_format(args)
        try:
            tclass = ToleranceClass.from_dict(Path(args.tclass).read_bytes())
        except OSError as exc:
            raise _Refused(cli_error(f"cannot read {args.tclass}: {exc.strerror or exc}")) from None
        except DesignError as exc:
            raise _Refused(cli_error(f"{args.tclass}: {exc}")) from None
        source = Path(args.source)
        with _workdir() as tmp:
            if source.is_dir():
                scans = _from_dir(args, source)
            elif source.is_file():
                scans = _from_zip(args, source, tmp)
            else:
                raise _Refused(cli_error(f"{source}: no such directory or zip file"))
            progress = _Progress(len(scans.rows), sys.stderr)
            items = []
            for k, (row, path) in enumerate(zip(scans.rows, scans.paths, strict=True), 1):
                items.append(_inspect_one(row, path, tclass, args))
                progress.done(k, items[-1])
    except _Refused as refused:
        return int(refused.args[0])
    report = BatchReport(
        items=items,
        class_revision=tclass.revision,
        part_name=tclass.part_name,
        design_name=tclass.design_name,
        source=scans.source,
        created_at=dt.datetime.now(dt.UTC),
        version=jawqc_version(),
    )
    try:
        write_atomic(Path(args.output), batch_report_format(fmt).render(report))
    except OSError as exc:
        return cli_error(f"cannot write {args.output}: {exc.strerror or exc}", 2)
    c = report.counts()
    summary: dict[str, Any] = {
        **c["by_verdict"],
        "rejected": c["by_state"]["rejected"],
        "refused": c["by_state"]["refused"],
    }
    print(
        f"jawqc: {len(items)} scans: "
        + ", ".join(f"{v} {k}" for k, v in summary.items())
        + f"; report {args.output}",
        file=sys.stderr,
    )
    return 0 if report.all_passed else 1
