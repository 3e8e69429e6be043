"""``jawqc check`` (issue 3): exit codes, JSON tree, text summary."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from service.cli import main

SEED = Path(__file__).resolve().parents[2] / "samples" / "seed"


def test_seed_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(SEED / "design.json")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["admissible"] is True and out["failures"] == []
    assert out["contacts"]["used"]["toppling"] == pytest.approx([5.905, 95.568], abs=1e-3)


def test_paper_labels_text_says_what_failed_and_what_to_change(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["check", str(SEED / "design-paper-labels.json"), "--format", "text"]) == 0
    text = capsys.readouterr().out
    assert "admissible: NO" in text
    assert "TOPPLE_KIN on [0.00°, 4.33°]" in text
    assert "LIFTOFF on [16.75°, 22.54°]" in text
    assert "jaw right collides" in text
    assert "switch: pushing contact passes v5 at 4.326°" in text
    assert "worst friction corner" in text  # SEPARATION / LIFTOFF name the friction corner
    assert "what to change:" in text and "raise A" in text


def test_validation_code_is_a_result_not_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    doc = json.loads((SEED / "design.json").read_text())
    doc["part"]["com"] = [80.0, 10.0]
    p = tmp_path / "d.json"
    p.write_text(json.dumps(doc))
    assert main(["check", str(p)]) == 0
    assert json.loads(capsys.readouterr().out)["failures"] == ["INPUT_COM"]


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("{not json", "not valid JSON"),
        ('{"part": {}, "jaws": {}, "colour": 1}', "unknown key 'colour'"),
    ],
)
def test_malformed_design_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, words: str
) -> None:
    p = tmp_path / "bad.json"
    p.write_text(text)
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("jawqc: error: ") and words in err and err.count("\n") == 1


def test_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "nope.json")]) == 2
    assert "cannot read" in capsys.readouterr().err
