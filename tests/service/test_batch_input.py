"""service.batch_input: manifests (CSV, JSON), their match with the scans, zip safety."""

from __future__ import annotations

import io
import json
import stat
import zipfile
from pathlib import Path

import pytest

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

LIMITS = ArchiveLimits(max_entries=20, max_total_bytes=50 << 20, max_entry_bytes=20 << 20,
                       max_ratio=50.0)  # fmt: skip
CSV = (
    "file,side,serial,station,operator,lot\r\n"
    "a.ply,right,SN-1,QC-1,ann,L7\r\n"
    "b.ply,Left,SN-1,,,L7\r\n"
)


def _known(name: str) -> bool:
    return format_for_path(name) is not None


def test_csv_manifest_rows_with_optional_columns() -> None:
    rows = parse_manifest(("\ufeff" + CSV).encode())  # Excel's BOM is fine
    assert [(r.row, r.line, r.file, r.side, r.serial) for r in rows] == [
        (1, 2, "a.ply", "right", "SN-1"),
        (2, 3, "b.ply", "left", "SN-1"),
    ]
    assert rows[0].metadata() == {"side": "right", "serial": "SN-1", "station": "QC-1",
                                  "operator": "ann", "lot": "L7"}  # fmt: skip
    assert rows[1].station is None and rows[1].operator is None


def test_semicolon_csv_and_json_manifests_read_alike() -> None:
    semi = parse_manifest(CSV.replace(",", ";").encode())
    doc = [{"file": "a.ply", "side": "right", "serial": "SN-1", "station": "QC-1",
            "operator": "ann", "lot": "L7"},
           {"file": "b.ply", "side": "left", "serial": "SN-1", "lot": "L7"}]  # fmt: skip
    as_list = parse_manifest(json.dumps(doc).encode())
    as_items = parse_manifest(json.dumps({"items": doc}).encode())
    strip = [(r.file, r.side, r.serial, r.station, r.lot) for r in semi]
    assert strip == [(r.file, r.side, r.serial, r.station, r.lot) for r in as_list]
    assert [r.row for r in as_items] == [1, 2]


def test_every_bad_row_is_named_at_once() -> None:
    text = (
        "file,side,serial\n"
        "a.ply,,SN-1\n"  # row 1: side missing
        "b.ply,top,SN-2\n"  # row 2: bad side
        "c.ply,right,SN-3\n"
        "c.ply,left,SN-4\n"  # row 4: file again
        "d.ply,right,SN-3\n"  # row 5: (SN-3, right) again
        ",right,SN-9\n"  # row 6: no file
    )
    with pytest.raises(BatchInputError) as err:
        parse_manifest(text.encode())
    e = err.value
    assert e.kind == "batch-manifest" and not e.too_large
    got = [(p.row, p.field) for p in e.problems]
    assert got == [(1, "side"), (2, "side"), (4, "file"), (5, "serial"), (6, "file")]
    assert "row 5 (line 6)" in str(e) and "first in row 3" in str(e)


def test_unknown_and_missing_columns_are_refused() -> None:
    with pytest.raises(BatchInputError, match="unknown column") as err:
        parse_manifest(b"file,side,seriel\na.ply,right,1\n")
    assert "serial" in str(err.value)  # the missing required column is named too
    with pytest.raises(BatchInputError, match="not UTF-8"):
        parse_manifest("file,side,serial\nä.ply,right,1\n".encode("latin-1"))
    with pytest.raises(BatchInputError, match="no rows"):
        parse_manifest(b"file,side,serial\n")
    with pytest.raises(BatchInputError, match="does not parse"):
        parse_manifest(b'[{"file": "a.ply",')


def test_match_names_each_unknown_file_and_each_orphan_scan() -> None:
    rows = parse_manifest(b"file,side,serial\na.ply,right,1\nz.ply,right,2\nnotes.doc,left,3\n")
    with pytest.raises(BatchInputError) as err:
        match_scans(rows, ["a.ply", "b.ply", "a.ply"], known_format=_known)
    msgs = sorted(str(p) for p in err.value.problems)
    assert msgs == [
        "'a.ply': two scans of this name",
        "'b.ply': a scan with no manifest row",
        "row 2 (line 3), 'z.ply': unknown file: no scan of this name was sent",
        "row 3 (line 4), 'notes.doc': unknown file: no scan of this name was sent",
    ]
    pairs = match_scans(rows[:1], ["x.ply", "a.ply"][1:])
    assert [(r.file, i) for r, i in pairs] == [("a.ply", 0)]


def test_too_many_items_is_too_large() -> None:
    rows = parse_manifest(b"file,side,serial\na.ply,right,1\nb.ply,right,2\n")
    with pytest.raises(BatchInputError) as err:
        match_scans(rows, ["a.ply", "b.ply"], max_items=1)
    assert err.value.too_large and err.value.limit == 1


def _zip(entries: dict[str, bytes], *, method: int = zipfile.ZIP_DEFLATED) -> zipfile.ZipFile:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", method) as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
    buf.seek(0)
    return zipfile.ZipFile(buf)


def test_archive_under_one_top_folder_is_read_relative_to_the_manifest() -> None:
    zf = _zip({"batch/manifest.csv": CSV.encode(), "batch/a.ply": b"ply\n", "batch/b.ply": b"ply\n",
               "__MACOSX/batch/._a.ply": b"x", "batch/.DS_Store": b"x"})  # fmt: skip
    listing = list_archive(zf, LIMITS)
    assert listing.manifest is not None and listing.manifest.name == "manifest.csv"
    assert sorted(m.name for m in listing.files) == ["a.ply", "b.ply"]
    assert len(listing.ignored) == 2
    rows = parse_manifest(read_member(zf, listing.manifest, LIMITS))
    pairs = match_scans(rows, [m.name for m in listing.files])
    assert [listing.files[i].name for _, i in pairs] == ["a.ply", "b.ply"]


def test_entry_names_are_only_names(tmp_path: Path) -> None:
    """A name like ../../etc/x is matched as text; copying writes only the caller's file."""
    evil = "../../" + str(tmp_path / "pwned.ply").lstrip("/")
    zf = _zip({"manifest.csv": f"file,side,serial\n{evil},right,1\n".encode(), evil: b"ply\n"})
    listing = list_archive(zf, LIMITS)
    assert [m.name for m in listing.files] == [evil]
    out = io.BytesIO()
    assert copy_member(zf, listing.files[0], out, LIMITS) == 4
    assert not (tmp_path / "pwned.ply").exists()


def test_nested_archives_symlinks_and_encryption_are_refused() -> None:
    inner = io.BytesIO()
    with zipfile.ZipFile(inner, "w") as z:
        z.writestr("x.ply", b"ply\n")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("manifest.csv", CSV)
        zf.writestr("more.zip", inner.getvalue())
        link = zipfile.ZipInfo("a.ply")
        link.create_system = 3
        link.external_attr = (stat.S_IFLNK | 0o777) << 16
        zf.writestr(link, "/etc/passwd")
        zf.writestr("b.ply", b"xx")
    opened = zipfile.ZipFile(io.BytesIO(buf.getvalue()))
    opened.getinfo("b.ply").flag_bits |= 0x1  # as an encrypted entry reads
    with pytest.raises(BatchInputError) as err:
        list_archive(opened, LIMITS)
    assert err.value.kind == "archive-unsafe"
    assert sorted(str(p) for p in err.value.problems) == [
        "'a.ply': a symbolic link; only regular files are accepted",
        "'b.ply': an encrypted entry",
        "'more.zip': a nested archive; put the scans themselves in the zip",
    ]
    # an archive renamed to a scan's name is caught by its first bytes while it is copied
    zf = _zip({"manifest.csv": CSV.encode(), "a.ply": inner.getvalue()})
    listing = list_archive(zf, LIMITS)
    member = next(m for m in listing.files if m.name == "a.ply")
    with pytest.raises(BatchInputError, match="refused") as err:
        copy_member(zf, member, io.BytesIO(), LIMITS)
    assert "by its content" in str(err.value)


def test_zip_bomb_and_size_limits_are_too_large() -> None:
    bomb = _zip({"manifest.csv": CSV.encode(), "a.ply": b"\0" * (15 << 20)})
    with pytest.raises(BatchInputError) as err:
        list_archive(bomb, LIMITS)
    assert err.value.too_large and "compression ratio" in str(err.value)
    many = _zip({f"s{i}.ply": b"ply\n" for i in range(21)})
    with pytest.raises(BatchInputError, match="21 entries") as err:
        list_archive(many, LIMITS)
    assert err.value.limit == 20
    small = ArchiveLimits(max_entries=20, max_total_bytes=100, max_entry_bytes=100, max_ratio=50)
    with pytest.raises(BatchInputError, match="expands to") as err:
        list_archive(_zip({"a.ply": b"1" * 101}, method=zipfile.ZIP_STORED), small)
    assert err.value.too_large and err.value.limit == 100


def test_a_lying_header_is_caught_while_copying() -> None:
    """A declared size smaller than the data: zipfile stops at the declared size and the CRC
    check fails; nothing beyond the declared size is ever written."""
    zf = _zip({"a.ply": b"ply\n" * 1000}, method=zipfile.ZIP_STORED)
    info = zf.infolist()[0]
    info.file_size = 10
    out = io.BytesIO()
    from service.batch_input import ArchiveMember

    with pytest.raises(zipfile.BadZipFile):
        copy_member(zf, ArchiveMember("a.ply", info), out, LIMITS)
    assert len(out.getvalue()) <= 10
