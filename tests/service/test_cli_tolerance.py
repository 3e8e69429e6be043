"""``jawqc tolerance`` end to end (in process through service.cli.main, plus one subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from core.mechanics.tolerance_class import ToleranceClass
from service.cli import main
from service.commands import tolerance as cmd

ROOT = Path(__file__).resolve().parents[2]
SEED = ROOT / "samples" / "seed" / "design.json"
PAPER = ROOT / "samples" / "seed" / "design-paper-labels.json"


def test_json_output_of_the_seed(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tolerance", str(SEED)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lambda_max"] == pytest.approx(29.3183, abs=2e-4)
    assert out["binding"] == "LENGTH(R1)"
    assert out["lambda_fc_length_diagnostic"] is None
    assert set(out["j_min"]) >= {"part", "jaws"}
    assert out["check"]["admissible"] is True
    assert out["format"] == "jawqc.tolerance-class/1" and len(out["revision"]) == 64


def test_paper_labels_complete_with_exit_0_and_a_diagnostic(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["tolerance", str(PAPER)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["lambda_max"] is None and out["binding"] is None and out["j_min"] is None
    assert out["lambda_fc_length_diagnostic"] == pytest.approx(23.702, abs=1e-3)
    assert "TRAJ_COLLISION" in out["check"]["failures"]


def test_text_format(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tolerance", str(SEED), "--format", "text"]) == 0
    text = capsys.readouterr().out
    assert (
        "lambda_max: 29.318" in text
        and "LENGTH(R1)" in text
        and "J_min re-check: admissible True" in text
    )


def test_class_file_written_atomically_and_readable(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    dest = tmp_path / "class.json"
    assert main(["tolerance", str(SEED), "-o", str(dest)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["class.json"]  # no temp file left
    tc = ToleranceClass.from_dict(dest.read_text())
    assert tc.revision == printed["revision"]
    assert tc.lambda_max == printed["lambda_max"]


def test_write_atomic_leaves_the_old_file_when_writing_fails(tmp_path: Path) -> None:
    dest = tmp_path / "class.json"
    dest.write_text("old")
    with pytest.raises(TypeError):
        cmd.write_atomic(dest, 123)  # type: ignore[arg-type]
    assert dest.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["class.json"]


def test_svg_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    svg = tmp_path / "pics"
    assert main(["tolerance", str(SEED), "--svg", str(svg), "--format", "text"]) == 0
    capsys.readouterr()
    names = sorted(p.name for p in svg.iterdir())
    assert names == ["motion.svg", "tolerance-class.svg", "toppling-graph.svg"]
    for p in svg.iterdir():
        root = ET.fromstring(p.read_text())
        assert root.tag.endswith("svg")


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ("{not json", "jawqc: error:"),
        ('{"part": {}, "jaws": {}, "bogus": 1}', "bogus"),
    ],
)
def test_malformed_design_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, needle: str
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    dest = tmp_path / "class.json"
    assert main(["tolerance", str(bad), "-o", str(dest)]) == 2
    cap = capsys.readouterr()
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("jawqc: error:") and needle in lines[0]
    assert cap.out == ""
    assert not dest.exists()


def test_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tolerance", str(tmp_path / "nope.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jawqc: error: cannot read")


def test_console_entry_in_a_subprocess(tmp_path: Path) -> None:
    res = subprocess.run(
        [sys.executable, "-m", "service.cli", "tolerance", str(SEED), "--format", "json"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["binding"] == "LENGTH(R1)"


def test_part_and_design_names_go_into_the_class_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plain, named = tmp_path / "plain.json", tmp_path / "named.json"
    assert main(["tolerance", str(SEED), "-o", str(plain)]) == 0
    args = ["--part-name", "seed part", "--design-name", "seed J_max"]
    assert main(["tolerance", str(SEED), "-o", str(named), *args]) == 0
    capsys.readouterr()
    a, b = ToleranceClass.from_dict(plain.read_text()), ToleranceClass.from_dict(named.read_text())
    assert (b.part_name, b.design_name) == ("seed part", "seed J_max")
    assert a.part_name is None and a.revision == b.revision  # labels are not in the revision
    assert main(["tolerance", str(SEED), "--part-name", " "]) == 2
    assert "--part-name must not be empty" in capsys.readouterr().err


def test_failed_self_check_exits_1_and_writes_no_class_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 10 item 2: the self-check is enforced. The item-1 defect is injected back (the
    group's first member identifies the contact) and the re-check is given no refinement round,
    so J(lambda) below lambda_max still fails: exit 1, one line, no class file."""
    import core.mechanics._recheck as recheck_mod
    import core.mechanics.contacts as contacts_mod

    doc = json.loads(SEED.read_text())
    doc["jaws"]["right"]["segments"][1] = [[14.503211, 90.462045], [5.905, 95.568]]
    design = tmp_path / "short-r2.json"
    design.write_text(json.dumps(doc))
    out = tmp_path / "class.json"
    assert main(["tolerance", str(design), "-o", str(out)]) == 0  # fixed code: passes
    out.unlink()
    monkeypatch.setattr(contacts_mod, "_group_winner", lambda group, gaps, k: group[0])
    monkeypatch.setattr(recheck_mod, "_ROUNDS", 0)
    capsys.readouterr()
    assert main(["tolerance", str(design), "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jawqc: error: self-check failed")
    assert not out.exists()


def test_measurand_flags_are_stated_in_the_class(tmp_path: Path) -> None:
    """issue 12: --profile-cutoff & co. go into limits.measurand and the revision; without
    them the class keeps its revision (no measurand key: the defaults)."""
    plain, stated = tmp_path / "plain.json", tmp_path / "stated.json"
    assert main(["tolerance", str(SEED), "-o", str(plain)]) == 0
    assert main(["tolerance", str(SEED), "-o", str(stated), "--profile-cutoff", "2.5",
                 "--min-defect", "0.5"]) == 0  # fmt: skip
    a, b = json.loads(plain.read_text()), json.loads(stated.read_text())
    assert "measurand" not in a["limits"]
    assert b["limits"]["measurand"] == {
        "profile_filter": "gaussian", "cutoff_mm": 2.5, "section_cutoff_mm": 8.0,
        "end_trim_mm": 1.0, "min_defect_mm": 0.5,
    }  # fmt: skip
    assert a["revision"] != b["revision"]
    assert ToleranceClass.from_dict(b).measurand_params.cutoff_mm == 2.5


def test_a_measurand_flag_out_of_range_is_a_usage_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["tolerance", str(SEED), "--profile-cutoff", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cutoff_mm" in err[0]


def test_a_rechecked_class_says_so_in_text(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the item-1 defect injected back the re-check lowers lambda_max (binding RECHECK):
    the class is complete (exit 0) and the text output names the failure it refined."""
    import core.mechanics.contacts as contacts_mod

    doc = json.loads(SEED.read_text())
    doc["jaws"]["right"]["segments"][1] = [[14.503211, 90.462045], [5.905, 95.568]]
    design = tmp_path / "short-r2.json"
    design.write_text(json.dumps(doc))
    monkeypatch.setattr(contacts_mod, "_group_winner", lambda group, gaps, k: group[0])
    assert main(["tolerance", str(design), "--format", "text"]) == 0
    out = capsys.readouterr().out
    assert "(binding RECHECK)" in out
    assert "class re-check: lambda_max lowered from 10.000000 mm" in out
    assert "TRAJ_COLLISION at lambda = 9.950001 mm" in out
