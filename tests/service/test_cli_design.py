"""``jawqc design`` (issue 15): part -> J_max -> ``jawqc tolerance`` -> class file."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from core.mechanics.synthesis import contact_length
from core.mechanics.tolerance_class import ToleranceClass
from service.cli import main

ROOT = Path(__file__).resolve().parents[2]
PART = ROOT / "samples" / "seed" / "part.json"
SEED = ROOT / "samples" / "seed" / "design.json"


def test_part_to_class_file_in_two_commands(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    design_path, class_path, svg = tmp_path / "jmax.json", tmp_path / "class.json", tmp_path / "svg"
    assert main(["design", str(PART), "-o", str(design_path), "--svg", str(svg)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["found"] is True and printed["format"] == "jawqc.design-synthesis/1"
    design = parse_design(design_path.read_text())
    assert design == parse_design(json.dumps(printed["design"]))
    assert design.toppling_vertex is None and design.pushing_vertex is None
    assert check_admissible(design).admissible
    assert contact_length(design) >= contact_length(parse_design(SEED.read_text()))
    names = sorted(p.name for p in svg.iterdir())
    assert names == ["motion.svg", "tolerance-class.svg", "toppling-graph.svg"]
    for p in svg.iterdir():
        assert ET.parse(p).getroot().tag.endswith("svg")
    # second command: the class file for the QC station
    assert main(["tolerance", str(design_path), "-o", str(class_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    tc = ToleranceClass.from_dict(class_path.read_text())
    assert tc.lambda_max == pytest.approx(out["lambda_max"]) and tc.lambda_max > 0
    assert tc.revision == printed["tolerance_class"]["revision"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["class.json", "jmax.json", "svg"]


def test_text_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design", str(PART), "--format", "text"]) == 0
    text = capsys.readouterr().out
    assert "admissible design found" in text and "R1 on  e2" in text
    assert "lambda_max: 29.318 mm (binding LENGTH(R1))" in text


def test_no_admissible_jaw_exits_1_with_the_requirement(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = json.loads(PART.read_text())
    doc["part"]["com"] = [70.0, 10.0]  # outside the part: INPUT_COM
    src = tmp_path / "part.json"
    src.write_text(json.dumps(doc))
    dest = tmp_path / "out.json"
    assert main(["design", str(src), "-o", str(dest)]) == 1
    cap = capsys.readouterr()
    assert json.loads(cap.out)["failure"]["requirement"] == "VALID_PART"
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jawqc: error: no admissible jaw: VALID_PART")
    assert not dest.exists()


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        (None, "/jaws"),  # a full design is not a part document
        ("{", "not valid JSON"),
        ('{"part": {"vertices": [[0, 0]]}}', "/part"),
    ],
)
def test_malformed_part_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str | None, needle: str
) -> None:
    src = SEED
    if content is not None:
        src = tmp_path / "p.json"
        src.write_text(content)
    assert main(["design", str(src)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jawqc: error:") and needle in err[0]


def test_unreadable_file_and_bad_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["design", str(tmp_path / "missing.json")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main(["design", str(PART), "--max-checks", "0"]) == 2
    assert "--max-checks" in capsys.readouterr().err
    assert main(["design", str(PART), "-o", str(tmp_path / "no" / "d.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_console_entry_reads_stdin(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    res = subprocess.run(
        [sys.executable, "-m", "service.cli", "design", "-", "--format", "json"],
        input=PART.read_text(),
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        env=env,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["found"] is True
