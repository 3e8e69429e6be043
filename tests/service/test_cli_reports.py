"""``jawqc inspect --format pdf|csv|qif [-o FILE] [--serial --station --operator --lot]`` offline."""

from __future__ import annotations

import csv
import io
import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from service.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCANS = ROOT / "samples" / "scans"
QIF_XSD = ROOT.parent / "shared" / "qif3" / "QIFApplications" / "QIFDocument.xsd"


@pytest.fixture(scope="module")
def named_class(tmp_path_factory: pytest.TempPathFactory, seed_design: Any) -> Path:
    """The seed class file labelled as ``jawqc tolerance --part-name --design-name`` writes it."""
    from core.mechanics.tolerance_class import tolerance_class

    tc = tolerance_class(seed_design).labelled(part_name="gear blank", design_name="J_max B")
    p = tmp_path_factory.mktemp("cls") / "class.json"
    p.write_text(json.dumps(tc.to_dict()))
    return p


def _inspect(named_class: Path, scan: str, side: str, *extra: str) -> int:
    return main(["inspect", str(SCANS / scan), "--class", str(named_class), "--side", side, *extra])


def test_pdf_report_to_a_file_with_the_metadata(named_class: Path, tmp_path: Path) -> None:
    out = tmp_path / "report.pdf"
    meta = ["--serial", "SN-CLI-9", "--station", "QC-4", "--operator", "Bo", "--lot", "L-77"]
    # a failing scan still exits 0: a verdict was reached
    code = _inspect(named_class, "seed-right-bad-profile.xyz", "right", "--format", "pdf",
                    "-o", str(out), *meta)  # fmt: skip
    assert code == 0 and out.read_bytes().startswith(b"%PDF-")
    assert shutil.which("pdftotext"), "pdftotext is missing: apt-get install poppler-utils"
    text = subprocess.run(["pdftotext", str(out), "-"], capture_output=True, check=True).stdout
    for field in (b"SN-CLI-9", b"QC-4", b"L-77", b"FAIL", b"gear blank", b"J_max B", b"profile:R1"):
        assert field in text, field
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.pdf"]  # no temp file left


def test_csv_report_on_stdout(
    named_class: Path, capsysbinary: pytest.CaptureFixture[bytes]
) -> None:
    assert _inspect(named_class, "seed-right-good.ply", "right", "--format", "csv",
                    "--serial", "SN-1") == 0  # fmt: skip
    rows = list(csv.DictReader(io.StringIO(capsysbinary.readouterr().out.decode("utf-8"))))
    assert (
        rows
        and {r["serial"] for r in rows} == {"SN-1"}
        and {r["verdict"] for r in rows} == {"pass"}
    )
    assert "admissibility" in {r["name"] for r in rows}


def test_qif_report_validates(named_class: Path, tmp_path: Path) -> None:
    if not QIF_XSD.is_file():
        pytest.skip(f"the QIF 3.0 schema {QIF_XSD} is absent (shared/qif3)")
    from lxml import etree

    out = tmp_path / "r.qif"
    assert _inspect(named_class, "seed-left-bad-short.ascii.ply", "left", "--format", "qif",
                    "-o", str(out), "--serial", "SN-Q") == 0  # fmt: skip
    schema = etree.XMLSchema(etree.parse(str(QIF_XSD)))
    assert schema.validate(etree.parse(str(out))), schema.error_log


def test_json_to_a_file_and_write_errors_are_usage_errors(
    named_class: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.json"
    assert _inspect(named_class, "seed-right-good.ply", "right", "-o", str(out)) == 0
    assert json.loads(out.read_text())["verdict"] == "pass"
    bad = tmp_path / "missing-dir" / "r.csv"
    assert _inspect(named_class, "seed-right-good.ply", "right", "--format", "csv",
                    "-o", str(bad)) == 2  # fmt: skip
    assert "jawqc: error: cannot write" in capsys.readouterr().err
