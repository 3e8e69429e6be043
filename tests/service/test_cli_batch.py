"""``jawqc batch DIR|ZIP --class CLASS.json [--manifest M.csv] -o REPORT`` offline, and
``jawqc report`` against a running service."""

from __future__ import annotations

import csv
import io
import json
import shutil
import socket
import subprocess
import sys
import threading
import time
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from service.cli import main
from tests.service.conftest import install_class, make_settings

ROOT = Path(__file__).resolve().parents[2]
SCANS = ROOT / "samples" / "scans"
CLASS = SCANS / "seed-class.json"
MANIFEST = (
    "file,side,serial,station,lot\n"
    "good.ply,right,SN-1,QC-1,L-1\n"
    "bad.xyz,right,SN-2,QC-1,L-1\n"
    "left.pcd,left,SN-1,QC-2,L-1\n"
)


@pytest.fixture(scope="module")
def shift(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory as a QC station leaves it: three scans (one fails) and manifest.csv."""
    d = tmp_path_factory.mktemp("shift")
    shutil.copy(SCANS / "seed-right-good.ply", d / "good.ply")
    shutil.copy(SCANS / "seed-right-bad-profile.xyz", d / "bad.xyz")
    shutil.copy(SCANS / "seed-left-good.pcd", d / "left.pcd")
    (d / "manifest.csv").write_text(MANIFEST)
    (d / "notes.txt").write_text("not a scan: ignored in a directory")
    return d


def _batch(*argv: str) -> int:
    return main(["batch", *argv])


def test_directory_batch_writes_the_service_columns_and_exits_1_on_a_failure(
    shift: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "shift.csv"
    assert _batch(str(shift), "--class", str(CLASS), "-o", str(out)) == 1
    err = capsys.readouterr().err
    assert "1/3 good.ply SN-1 right: pass" in err  # a line per scan when stderr is no terminal
    assert "bad.xyz SN-2 right: fail" in err and "3 scans: 2 pass, 1 fail" in err
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    from service.reports.batch_report import FIXED_COLUMNS

    assert tuple(rows[0])[: len(FIXED_COLUMNS)] == FIXED_COLUMNS
    assert [(r["file"], r["verdict"], r["lot"]) for r in rows] == [
        ("good.ply", "pass", "L-1"),
        ("bad.xyz", "fail", "L-1"),
        ("left.pcd", "pass", "L-1"),
    ]
    assert (
        rows[1]["worst"] == "profile:R1" and rows[0]["batch"] == "" and rows[0]["inspection"] == ""
    )
    assert rows[2]["lambda:L1.p"] != "" and rows[2]["lambda:R1.p"] == ""


def test_zip_batch_all_passing_exits_0_and_writes_pdf_and_json(tmp_path: Path) -> None:
    z = tmp_path / "shift.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.write(SCANS / "seed-right-good.ply", "shift/scans/a.ply")
        zf.write(SCANS / "seed-left-good.pcd", "shift/scans/b.pcd")
        zf.writestr(
            "shift/manifest.csv", "file,side,serial\nscans/a.ply,right,Z-1\nscans/b.pcd,left,Z-1\n"
        )
    pdf, js = tmp_path / "r.pdf", tmp_path / "r.json"
    assert _batch(str(z), "--class", str(CLASS), "-o", str(pdf)) == 0
    assert pdf.read_bytes().startswith(b"%PDF")
    if shutil.which("pdftotext"):
        text = subprocess.run(
            ["pdftotext", "-layout", str(pdf), "-"], capture_output=True, text=True, check=True
        ).stdout
        assert "Batch inspection report" in text and "Z-1" in text and "Failures (0)" in text
    assert _batch(str(z), "--class", str(CLASS), "-o", str(js)) == 0
    doc = json.loads(js.read_text())
    assert doc["all_passed"] is True and doc["counts"]["by_verdict"]["pass"] == 2
    assert doc["source"] == "archive" and [i["file"] for i in doc["items"]] == [
        "scans/a.ply",
        "scans/b.pcd",
    ]


def test_unreadable_scan_is_refused_and_the_batch_goes_on(shift: Path, tmp_path: Path) -> None:
    d = tmp_path / "d"
    shutil.copytree(shift, d)
    (d / "broken.ply").write_bytes(b"ply\nformat ascii 1.0\n")
    (d / "manifest.csv").write_text(MANIFEST.replace("bad.xyz,right,SN-2", "broken.ply,right,SN-2"))
    (d / "bad.xyz").unlink()
    out = tmp_path / "r.json"
    assert _batch(str(d), "--class", str(CLASS), "-o", str(out)) == 1
    items = json.loads(out.read_text())["items"]
    assert [(i["file"], i["state"]) for i in items] == [
        ("good.ply", "completed"),
        ("broken.ply", "refused"),
        ("left.pcd", "completed"),
    ]
    assert items[1]["problem"].startswith("scan-format:") and "broken.ply" in items[1]["problem"]


def test_usage_errors_exit_2(
    shift: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "r.csv")
    bad = tmp_path / "m.csv"
    bad.write_text("file,side,serial\ngood.ply,right,SN-1\nnope.ply,,SN-9\n")
    assert _batch(str(shift), "--class", str(CLASS), "--manifest", str(bad), "-o", out) == 2
    err = capsys.readouterr().err
    assert "row 2 (line 3)" in err and "side is missing" in err
    assert _batch(str(shift), "--class", str(tmp_path / "none.json"), "-o", out) == 2
    assert _batch(str(shift), "--class", str(CLASS), "-o", str(tmp_path / "r.txt")) == 2
    assert _batch(str(tmp_path / "missing"), "--class", str(CLASS), "-o", out) == 2
    nested = tmp_path / "n.zip"
    with zipfile.ZipFile(nested, "w") as zf:
        zf.writestr("manifest.csv", "file,side,serial\na.ply,right,1\n")
        zf.writestr("inner.zip", b"PK\x03\x04")
    assert _batch(str(nested), "--class", str(CLASS), "-o", out) == 2
    assert "nested archive" in capsys.readouterr().err
    assert not Path(out).exists()
    with pytest.raises(SystemExit) as exc:
        _batch(str(shift), "--class", str(CLASS))  # -o is required
    assert exc.value.code == 2


def test_progress_bar_on_a_terminal(shift: Path, tmp_path: Path) -> None:
    """With a pseudo-terminal as stderr the progress is one bar redrawn in place."""
    import os
    import pty

    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(shift / "good.ply", one / "good.ply")
    manifest = tmp_path / "m.csv"  # given with --manifest, outside the directory
    manifest.write_text("file,side,serial\ngood.ply,right,SN-1\n")
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "service.cli",
            "batch",
            str(one),
            "--class",
            str(CLASS),
            "--manifest",
            str(manifest),
            "-o",
            str(tmp_path / "r.csv"),
        ],
        stderr=slave,
        stdout=subprocess.DEVNULL,
        cwd=ROOT,
    )
    os.close(slave)
    chunks = b""
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:
            break
        if not data:
            break
        chunks += data
    assert proc.wait(timeout=120) == 0
    os.close(master)
    assert b"\r[" in chunks and b"] 1/1 SN-1 right: pass" in chunks


# --- jawqc report against a running service --------------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def served(tmp_path: Path, seed_tclass: Any) -> Iterator[tuple[str, str, str, Any]]:
    """The app served by uvicorn on a free port (a real HTTP service), with the seed class."""
    import uvicorn

    from service.main import create_app

    settings, _ = make_settings(tmp_path, "sqlite", job_workers=1)
    app = create_app(settings)
    port = _free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    for _ in range(300):
        if server.started:
            break
        time.sleep(0.05)
    rt = app.state.runtime
    rev = install_class(rt, seed_tclass)
    from service.storage import repo

    with rt.db.transaction() as s:
        _, key = repo.create_api_key(session=s, name="cli", role="operator")
    yield f"http://127.0.0.1:{port}", key, rev, rt
    server.should_exit = True
    thread.join(timeout=10)


def test_report_fetches_inspection_batch_and_spc(
    served: tuple[str, str, str, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import urllib.request

    url, key, rev, _ = served
    body = (SCANS / "seed-right-good.ply").read_bytes()
    req = urllib.request.Request(
        f"{url}/v1/inspections?class_revision={rev}&side=right&format=ply&serial=SN-R",
        data=body,
        headers={"X-API-Key": key, "Content-Type": "application/octet-stream"},
    )
    with urllib.request.urlopen(req) as resp:
        inspection = json.loads(resp.read())
    base = ["--url", url, "--key", key]
    pdf = tmp_path / "i.pdf"
    assert main(["report", "inspection", inspection["id"], *base, "-o", str(pdf)]) == 0
    assert pdf.read_bytes().startswith(b"%PDF")
    assert main(["report", "inspection", inspection["id"], *base, "--format", "csv"]) == 0
    assert "lambda:R1.p" in capsys.readouterr().out
    spc = tmp_path / "spc.json"
    assert (
        main(
            [
                "report",
                "spc",
                rev,
                *base,
                "--format",
                "json",
                "--station",
                "nowhere",
                "-o",
                str(spc),
            ]
        )
        == 0
    )
    assert json.loads(spc.read_text())["filters"]["station"] == "nowhere"
    assert (
        main(["report", "spc", rev, *base, "--format", "csv", "-o", str(tmp_path / "s.csv")]) == 0
    )
    assert (tmp_path / "s.csv").read_text().startswith("revision,name,kind")
    # a problem from the service is exit 1 with its type; usage errors are 2
    assert main(["report", "batch", "nope", *base, "--format", "csv"]) == 1
    assert "404 not-found" in capsys.readouterr().err
    assert main(["report", "batch", "nope", *base, "--format", "qif"]) == 2
    assert main(["report", "inspection", "x", "--url", url, "--key", ""]) == 2
    assert main(["report", "inspection", "x", "--url", "http://127.0.0.1:9", "--key", key]) == 1
    assert "cannot reach" in capsys.readouterr().err
