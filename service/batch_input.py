"""What a batch is made of: the manifest, its match with the scans, and safe zip archives.

Shared by ``POST /v1/batches`` (service/batches.py) and ``jawqc batch`` (offline), so both
read the same manifest the same way. Pure: bytes and ``zipfile`` objects in, rows out; no
HTTP, no database. Every refusal is a :class:`BatchInputError` that lists each offending
manifest row or archive entry, so the caller answers once with all of them (422), or with
``too_large`` set (413) when a size or count limit is what failed.

Manifest (docs/formats.md "Batch manifest"). CSV with a header row (UTF-8, a BOM is fine,
comma or semicolon separated) or JSON (a list of objects, or ``{"items": [...]}``); columns
``file``, ``side`` (``right|left``), ``serial``, and optional ``station``, ``operator``,
``lot``. Rows are numbered 1, 2, … in the order given (the CSV's ``line`` is named too).
Refused: an unknown or missing column, a missing file/side/serial, a side that is neither
``right`` nor ``left``, a value too long, a file named twice, a duplicate (serial, side), a
manifest file with no scan, a scan with no manifest row, a file name whose extension names
no scan format.

Archives (zip only). Entry names are only ever compared with the manifest's ``file``
column; they never become paths (the caller copies each entry into a temp file of its own
naming). Refused before anything is kept: more than ``max_entries`` entries, more declared
uncompressed bytes than ``max_total_bytes`` in all or ``max_entry_bytes`` in one entry, a
compression ratio above ``max_ratio`` (a zip bomb), a symbolic link, an encrypted entry, a
nested archive (by name, or by its first bytes while it is copied), two entries of one name,
and a file that is no zip. ``manifest.csv`` (or ``manifest.json``) sits at the root, or in
the one top folder every entry shares (``zip -r batch.zip batch/``); names are relative to
it. Folders and system clutter (``__MACOSX/``, dot files) are ignored.
"""

from __future__ import annotations

import csv
import io
import json
import stat
import zipfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import PurePosixPath
from typing import Any, Protocol

__all__ = [
    "MANIFEST_COLUMNS",
    "MANIFEST_NAMES",
    "ArchiveLimits",
    "ArchiveListing",
    "ArchiveMember",
    "BatchInputError",
    "InputProblem",
    "ManifestRow",
    "Sink",
    "copy_member",
    "list_archive",
    "match_scans",
    "parse_manifest",
    "problems_json",
    "read_member",
]

#: the manifest columns, required first (docs/formats.md)
MANIFEST_COLUMNS: tuple[str, ...] = ("file", "side", "serial", "station", "operator", "lot")
_REQUIRED = ("file", "side", "serial")
#: names of the manifest inside a directory or an archive, in order of preference
MANIFEST_NAMES: tuple[str, ...] = ("manifest.csv", "manifest.json")
#: longest value of a text column (the database's column sizes)
_MAX_LEN = {"file": 255, "serial": 200, "station": 200, "operator": 200, "lot": 200}
_ARCHIVE_SUFFIXES = (".zip", ".tar", ".tgz", ".gz", ".bz2", ".xz", ".zst", ".7z", ".rar", ".jar")
#: first bytes of the archive and compressed formats refused inside an archive
_ARCHIVE_MAGIC = (b"PK\x03\x04", b"PK\x05\x06", b"\x1f\x8b", b"BZh", b"\xfd7zXZ\x00",
                  b"7z\xbc\xaf\x27\x1c", b"Rar!\x1a\x07", b"\x28\xb5\x2f\xfd")  # fmt: skip
_CHUNK = 1 << 20


class Sink(Protocol):
    """Where :func:`copy_member` writes (a file, a hashing writer)."""

    def write(self, data: bytes, /) -> object: ...


@dataclass(frozen=True, slots=True)
class InputProblem:
    """One refused row or entry: ``row`` (1-based manifest row) and/or ``file`` say which."""

    message: str
    row: int | None = None
    line: int | None = None
    file: str | None = None
    field: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {k: v for k, v in (("row", self.row), ("line", self.line), ("file", self.file),
                                  ("field", self.field), ("message", self.message))
                if v is not None}  # fmt: skip

    def __str__(self) -> str:
        where = []
        if self.row is not None:
            where.append(f"row {self.row}" + (f" (line {self.line})" if self.line else ""))
        if self.file is not None:
            where.append(repr(self.file))
        return f"{', '.join(where)}: {self.message}" if where else self.message


class BatchInputError(ValueError):
    """A batch refused before anything is kept: ``problems`` lists every reason.

    ``kind`` is ``batch-manifest`` (the manifest or its match with the scans),
    ``archive-unsafe`` (the zip) or ``payload-too-large`` (``too_large``: a size or count
    limit; ``limit`` is that limit).
    """

    def __init__(
        self,
        kind: str,
        summary: str,
        problems: Sequence[InputProblem] = (),
        *,
        limit: int | None = None,
    ) -> None:
        self.kind = kind
        self.summary = summary
        self.problems = list(problems)
        self.limit = limit
        lines = [summary, *(f"  {p}" for p in self.problems[:20])]
        if len(self.problems) > 20:
            lines.append(f"  ... and {len(self.problems) - 20} more")
        super().__init__("\n".join(lines))

    @property
    def too_large(self) -> bool:
        return self.kind == "payload-too-large"


@dataclass(frozen=True, slots=True)
class ManifestRow:
    """One manifest row: the scan file's name and the inspection's metadata."""

    row: int
    file: str
    side: str
    serial: str
    station: str | None = None
    operator: str | None = None
    lot: str | None = None
    line: int | None = None

    def metadata(self) -> dict[str, str | None]:
        """The inspection metadata of this row (side, serial, station, operator, lot)."""
        return {"side": self.side, "serial": self.serial, "station": self.station,
                "operator": self.operator, "lot": self.lot}  # fmt: skip


def _decode(data: bytes, name: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise BatchInputError(
            "batch-manifest",
            f"the manifest {name} is not UTF-8 text (byte {exc.start})",
            [InputProblem(f"not UTF-8 at byte {exc.start}", file=name)],
        ) from None


def _records_csv(text: str) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    first = text.split("\n", 1)[0]
    delim = ";" if first.count(";") > first.count(",") else ","
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=delim)
    header: list[str] | None = None
    out: list[tuple[int, dict[str, str]]] = []
    try:
        for cells in reader:
            if not any(c.strip() for c in cells):
                continue
            if header is None:
                header = [c.strip().lower() for c in cells]
                continue
            if len(cells) > len(header):
                extra = [c for c in cells[len(header) :] if c.strip()]
                if extra:
                    raise _row_error(len(out) + 1, reader.line_num,
                                     f"{len(cells)} cells, the header has {len(header)}")  # fmt: skip
            out.append((reader.line_num, dict(zip(header, cells, strict=False))))
    except csv.Error as exc:
        raise BatchInputError(
            "batch-manifest",
            f"the manifest CSV does not parse: {exc}",
            [InputProblem(str(exc), line=reader.line_num)],
        ) from None
    return header or [], out


def _row_error(row: int, line: int | None, msg: str) -> BatchInputError:
    return BatchInputError("batch-manifest", "the manifest has malformed rows",
                           [InputProblem(msg, row=row, line=line)])  # fmt: skip


def _records_json(text: str) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise BatchInputError(
            "batch-manifest",
            f"the manifest JSON does not parse: {exc.msg} at line {exc.lineno}",
            [InputProblem(exc.msg, line=exc.lineno)],
        ) from None
    items = doc.get("items") if isinstance(doc, dict) else doc
    if not isinstance(items, list):
        raise BatchInputError(
            "batch-manifest",
            'the manifest JSON is a list of objects or {"items": [...]}',
            [InputProblem("expected a list of objects")],
        )
    cols: list[str] = []
    out: list[tuple[int, dict[str, str]]] = []
    bad: list[InputProblem] = []
    for i, item in enumerate(items, 1):
        if not isinstance(item, dict):
            bad.append(InputProblem("not an object", row=i))
            continue
        rec: dict[str, str] = {}
        for k, v in item.items():
            key = str(k).strip().lower()
            if key not in cols:
                cols.append(key)
            if v is not None and not isinstance(v, str | int):
                bad.append(InputProblem(f"{k}: a text value is expected", row=i, field=key))
                continue
            rec[key] = "" if v is None else str(v)
        out.append((0, rec))
    if bad:
        raise BatchInputError("batch-manifest", "the manifest has malformed rows", bad)
    return cols, out


def parse_manifest(data: bytes, *, name: str = "manifest") -> list[ManifestRow]:
    """The rows of a manifest (CSV with a header row, or JSON); see the module docstring.

    The kind is JSON when the text starts with ``[`` or ``{``, else CSV. Refusals list every
    offending row (:class:`BatchInputError`, ``kind`` ``batch-manifest``).
    """
    text = _decode(data, name)
    is_json = text.lstrip()[:1] in ("[", "{")
    columns, records = _records_json(text) if is_json else _records_csv(text)
    problems: list[InputProblem] = []
    unknown = [c for c in columns if c and c not in MANIFEST_COLUMNS]
    if unknown:
        problems.append(InputProblem(f"unknown column(s) {', '.join(unknown)}; the columns are "
                                     f"{', '.join(MANIFEST_COLUMNS)}"))  # fmt: skip
    if not is_json:
        missing = [c for c in _REQUIRED if c not in columns]
        if missing:
            problems.append(InputProblem(f"the header lacks the column(s) {', '.join(missing)}"))
    if problems:
        raise BatchInputError("batch-manifest", "the manifest's columns are wrong", problems)
    if not records:
        raise BatchInputError("batch-manifest", "the manifest has no rows", [])
    rows: list[ManifestRow] = []
    for i, (line, rec) in enumerate(records, 1):
        vals = {c: (rec.get(c) or "").strip() for c in MANIFEST_COLUMNS}
        ok = True
        for col in _REQUIRED:
            if not vals[col]:
                problems.append(InputProblem(f"{col} is missing", row=i, line=line or None,
                                             field=col, file=vals["file"] or None))  # fmt: skip
                ok = False
        for col, cap in _MAX_LEN.items():
            if len(vals[col]) > cap:
                problems.append(InputProblem(f"{col} is longer than {cap} characters", row=i,
                                             line=line or None, field=col))  # fmt: skip
                ok = False
        side = vals["side"].lower()
        if side and side not in ("right", "left"):
            problems.append(InputProblem(f"side {vals['side']!r} is neither right nor left",
                                         row=i, line=line or None, field="side",
                                         file=vals["file"] or None))  # fmt: skip
            ok = False
        if ok:
            rows.append(ManifestRow(row=i, file=vals["file"], side=side, serial=vals["serial"],
                                    station=vals["station"] or None,
                                    operator=vals["operator"] or None, lot=vals["lot"] or None,
                                    line=line or None))  # fmt: skip
    problems += _duplicates(rows)
    if problems:
        raise BatchInputError("batch-manifest", "the manifest has invalid rows",
                              sorted(problems, key=lambda p: (p.row or 0, p.message)))  # fmt: skip
    return rows


def _duplicates(rows: Sequence[ManifestRow]) -> list[InputProblem]:
    out: list[InputProblem] = []
    by_file: dict[str, ManifestRow] = {}
    by_part: dict[tuple[str, str], ManifestRow] = {}
    for r in rows:
        if r.file in by_file:
            out.append(InputProblem(f"file named again (first in row {by_file[r.file].row})",
                                    row=r.row, line=r.line, file=r.file, field="file"))  # fmt: skip
        else:
            by_file[r.file] = r
        key = (r.serial, r.side)
        if key in by_part:
            out.append(InputProblem(
                f"serial {r.serial!r} side {r.side} again (first in row {by_part[key].row}): "
                "one scan per jaw in a batch",
                row=r.row, line=r.line, file=r.file, field="serial"))  # fmt: skip
        else:
            by_part[key] = r
    return out


def match_scans(
    rows: Sequence[ManifestRow],
    names: Sequence[str],
    *,
    max_items: int | None = None,
    known_format: Any = None,
) -> list[tuple[ManifestRow, int]]:
    """Pair each manifest row with its scan: ``(row, index into names)`` in manifest order.

    ``names`` are the scans' names as received (multipart file names, archive entry names
    relative to the manifest, file names in a directory). ``known_format(name)`` says whether
    a name's extension names a scan format (omitted: not checked). Refused, every one listed:
    a scan name given twice, a row whose file is not among the scans, a scan with no row, a
    name with no scan format; more than ``max_items`` rows is ``payload-too-large``.
    """
    if max_items is not None and len(rows) > max_items:
        raise BatchInputError(
            "payload-too-large",
            f"the batch has {len(rows)} items; at most {max_items} are accepted per batch",
            limit=max_items,
        )
    problems: list[InputProblem] = []
    index: dict[str, int] = {}
    for i, n in enumerate(names):
        if n in index:
            problems.append(InputProblem("two scans of this name", file=n))
        else:
            index[n] = i
    used: set[str] = set()
    out: list[tuple[ManifestRow, int]] = []
    for r in rows:
        if r.file not in index:
            problems.append(InputProblem("unknown file: no scan of this name was sent", row=r.row,
                                         line=r.line, file=r.file, field="file"))  # fmt: skip
            continue
        if known_format is not None and not known_format(r.file):
            problems.append(InputProblem("the file's extension names no scan format", row=r.row,
                                         line=r.line, file=r.file, field="file"))  # fmt: skip
            continue
        used.add(r.file)
        out.append((r, index[r.file]))
    for n in names:
        if n not in used and n in index and not any(p.file == n for p in problems):
            problems.append(InputProblem("a scan with no manifest row", file=n))
    if problems:
        raise BatchInputError("batch-manifest", "the manifest and the scans do not match",
                              problems)  # fmt: skip
    return out


# --- zip archives ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ArchiveLimits:
    """What an archive may hold (settings ``JAWQC_MAX_ARCHIVE_*``; docs/operations.md)."""

    max_entries: int
    max_total_bytes: int
    max_entry_bytes: int
    max_ratio: float


@dataclass(frozen=True, slots=True)
class ArchiveMember:
    """One file of an archive: ``name`` relative to the manifest's folder (never a path)."""

    name: str
    info: zipfile.ZipInfo


@dataclass(frozen=True, slots=True)
class ArchiveListing:
    """The checked listing: the manifest member and the other files (the scans)."""

    manifest: ArchiveMember | None
    files: list[ArchiveMember] = field(default_factory=list)
    ignored: list[str] = field(default_factory=list)


def _clutter(parts: Iterable[str]) -> bool:
    return any((p.startswith(".") and p not in (".", "..")) or p == "__MACOSX" for p in parts)


def _is_symlink(info: zipfile.ZipInfo) -> bool:
    mode = info.external_attr >> 16
    return info.create_system == 3 and stat.S_ISLNK(mode)


def list_archive(zf: zipfile.ZipFile, limits: ArchiveLimits) -> ArchiveListing:
    """Check an opened zip against ``limits`` and the rules of the module docstring."""
    infos = zf.infolist()
    if len(infos) > limits.max_entries:
        raise BatchInputError(
            "payload-too-large",
            f"the archive has {len(infos)} entries; at most {limits.max_entries} are accepted",
            limit=limits.max_entries,
        )
    total = sum(i.file_size for i in infos)
    if total > limits.max_total_bytes:
        raise BatchInputError(
            "payload-too-large",
            f"the archive expands to {total} bytes; at most {limits.max_total_bytes} are accepted",
            limit=limits.max_total_bytes,
        )
    problems: list[InputProblem] = []
    big: list[InputProblem] = []
    members: list[tuple[PurePosixPath, zipfile.ZipInfo]] = []
    ignored: list[str] = []
    seen: set[str] = set()
    for info in infos:
        name = info.filename
        path = PurePosixPath(name.replace("\\", "/"))
        if _is_symlink(info):
            problems.append(InputProblem("a symbolic link; only regular files are accepted",
                                         file=name))  # fmt: skip
            continue
        if info.is_dir():
            continue
        if _clutter(path.parts):
            ignored.append(name)
            continue
        if info.flag_bits & 0x1:
            problems.append(InputProblem("an encrypted entry", file=name))
            continue
        if path.suffix.lower() in _ARCHIVE_SUFFIXES:
            problems.append(InputProblem("a nested archive; put the scans themselves in the zip",
                                         file=name))  # fmt: skip
            continue
        if info.file_size > limits.max_entry_bytes:
            big.append(InputProblem(f"{info.file_size} bytes; a scan may have at most "
                                    f"{limits.max_entry_bytes}", file=name))  # fmt: skip
            continue
        ratio = info.file_size / max(info.compress_size, 1)
        if info.file_size > _CHUNK and ratio > limits.max_ratio:
            big.append(InputProblem(f"compression ratio {ratio:.0f} above {limits.max_ratio:g}",
                                    file=name))  # fmt: skip
            continue
        if name in seen:
            problems.append(InputProblem("two entries of this name", file=name))
            continue
        seen.add(name)
        members.append((path, info))
    if big:
        raise BatchInputError("payload-too-large", "archive entries are too large", big,
                              limit=limits.max_entry_bytes)  # fmt: skip
    if problems:
        raise BatchInputError("archive-unsafe", "the archive holds entries that are refused",
                              problems)  # fmt: skip
    return _relative(members, ignored)


def _relative(
    members: list[tuple[PurePosixPath, zipfile.ZipInfo]], ignored: list[str]
) -> ArchiveListing:
    """Find the manifest (root, or the one top folder all entries share); names relative to it."""
    base: tuple[str, ...] = ()
    names = {p.parts for p, _ in members}
    if not any(len(p) == 1 and p[0] in MANIFEST_NAMES for p in names):
        tops = {p[0] for p in names if len(p) > 1} | {p[0] for p in names if len(p) == 1}
        if len(tops) == 1 and all(len(p) > 1 for p in names):
            base = (next(iter(tops)),)
    rel = [("/".join(p.parts[len(base) :]), info) for p, info in members]
    manifest: ArchiveMember | None = None
    for candidate in MANIFEST_NAMES:  # manifest.csv before manifest.json
        found = [ArchiveMember(n, i) for n, i in rel if n == candidate]
        if found:
            manifest = found[0]
            break
    files = [ArchiveMember(n, i) for n, i in rel if manifest is None or i is not manifest.info]
    return ArchiveListing(manifest, files, ignored)


def copy_member(
    zf: zipfile.ZipFile, member: ArchiveMember, out: Sink, limits: ArchiveLimits
) -> int:
    """Copy one entry's bytes into ``out`` (the caller's file, of its own naming); returns
    the byte count. Refuses an entry that is an archive by its first bytes or that expands
    beyond its declared size or the ratio cap while it is read (the headers may lie)."""
    n = 0
    cap = min(member.info.file_size, limits.max_entry_bytes)
    with zf.open(member.info) as src:
        while chunk := src.read(_CHUNK):
            if n == 0 and chunk.startswith(_ARCHIVE_MAGIC):
                raise BatchInputError(
                    "archive-unsafe",
                    "the archive holds entries that are refused",
                    [InputProblem("a nested archive (by its content)", file=member.info.filename)],
                )
            n += len(chunk)
            if n > cap or (n > _CHUNK and n / max(member.info.compress_size, 1) > limits.max_ratio):
                raise BatchInputError(
                    "payload-too-large",
                    "an archive entry expands beyond its limits",
                    [InputProblem(f"more than {cap} bytes or ratio above {limits.max_ratio:g}",
                                  file=member.info.filename)],
                    limit=cap,
                )  # fmt: skip
            out.write(chunk)
    return n


def read_member(zf: zipfile.ZipFile, member: ArchiveMember, limits: ArchiveLimits) -> bytes:
    """A small entry's bytes (the manifest), with the checks of :func:`copy_member`."""
    buf = io.BytesIO()
    copy_member(zf, member, buf, limits)
    return buf.getvalue()


def problems_json(problems: Sequence[InputProblem]) -> list[Mapping[str, Any]]:
    """The problems as plain JSON (the ``errors`` of a problem document)."""
    return [p.to_dict() for p in problems]
