"""``jawqc inspect`` / ``jawqc sample`` end to end on the shipped sample scans (issue 4)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from service.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCANS = ROOT / "samples" / "scans"


@pytest.fixture(scope="module")
def CLASS(tmp_path_factory, seed_design) -> Path:
    """The seed class written fresh (as the README does), so a class-format change cannot
    leave these tests on a stale file."""
    from core.mechanics.tolerance_class import tolerance_class

    p = tmp_path_factory.mktemp("cls") / "seed-class.json"
    p.write_text(json.dumps(tolerance_class(seed_design).to_dict()))
    return p


@pytest.mark.parametrize(
    ("scan", "side", "verdict"),
    [
        ("seed-right-good.ply", "right", "pass"),
        ("seed-left-good.pcd", "left", "pass"),
        ("seed-right-good.stl", "right", "pass"),
        ("seed-right-bad-profile.xyz", "right", "fail"),
        ("seed-left-bad-short.ascii.ply", "left", "fail"),
        ("seed-right-jmax.pts", "right", "inconclusive"),
        ("seed-right-good-scene.ply", "right", "pass"),  # on a table with a toe clamp
    ],
)
def test_shipped_samples_get_their_verdicts(
    capsys, CLASS, scan: str, side: str, verdict: str
) -> None:
    code = main(["inspect", str(SCANS / scan), "--class", str(CLASS), "--side", side])
    out = capsys.readouterr().out
    assert code == 0
    doc = json.loads(out)
    assert doc["verdict"] == verdict and doc["side"] == side
    truth = json.loads((SCANS / (scan.split(".")[0] + ".truth.json")).read_text())
    for seg in doc["segments"]:
        for end in "pq":
            lab = f"{seg['label']}.{end}"
            got = seg[end]
            assert got is not None
            assert (
                abs(got[0] - truth["vertices"][lab][0]) < 0.02
                and abs(got[1] - truth["vertices"][lab][1]) < 0.02
            )


def test_the_single_view_sample_is_judged_as_far_as_it_sees(capsys, CLASS) -> None:
    """One view of a jaw lying on D1 (issue 12): D1 is the table's (datum+simulator), what the
    view sees is measured within U of the truth, what it does not is inconclusive and says so."""
    scan = SCANS / "seed-right-single-view.ply"
    code = main(["inspect", str(scan), "--class", str(CLASS), "--side", "right"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0 and doc["verdict"] == "inconclusive"
    assert doc["alignment"] == "datum+simulator" and doc["datum"]["D1"]["source"] == "simulator"
    truth = json.loads(scan.with_name("seed-right-single-view.truth.json").read_text())
    measured = 0
    for c in doc["characteristics"]:
        assert c["decision"] != "nonconform", c
        if c["name"].startswith("lambda:") and c["value"] is not None:
            measured += 1
            assert abs(c["value"] - truth["lambda_i"][c["feature"]]) <= c["U"] + 0.01
        if c["decision"] == "inconclusive":
            assert "unseen" in c["reason"] or "unmeasured" in c["reason"]
    assert measured >= 1


def test_text_report_and_pictures(capsys, CLASS, tmp_path: Path) -> None:
    svg, png = tmp_path / "o.svg", tmp_path / "o.png"
    code = main(
        [
            "inspect",
            str(SCANS / "seed-right-bad-profile.xyz"),
            "--class",
            str(CLASS),
            "--side",
            "right",
            "--format",
            "text",
            "--svg",
            str(svg),
            "--png",
            str(png),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0 and out.startswith("verdict: FAIL")
    assert "nonconform" in out and "profile:R1" in out
    assert svg.read_text().lstrip().startswith("<?xml") and "<svg" in svg.read_text()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("content", "pattern"),
    [
        (b"", "empty"),
        (
            b"ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
            b"property float z\nend_header\n1 2 3\n",
            "truncated",
        ),
    ],
)
def test_unreadable_scan_exits_2_with_one_line(
    capsys, CLASS, tmp_path: Path, content: bytes, pattern: str
) -> None:
    p = tmp_path / "bad.ply"
    p.write_bytes(content)
    code = main(["inspect", str(p), "--class", str(CLASS), "--side", "right"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("jawqc: error:") and pattern in err


def test_wrong_side_and_bad_class(capsys, CLASS, tmp_path: Path) -> None:
    code = main(
        ["inspect", str(SCANS / "seed-left-good.pcd"), "--class", str(CLASS), "--side", "right"]
    )
    err = capsys.readouterr().err
    assert code == 2 and "--side left" in err and err.count("\n") == 1
    bad = tmp_path / "c.json"
    bad.write_text("{}")
    code = main(
        ["inspect", str(SCANS / "seed-left-good.pcd"), "--class", str(bad), "--side", "left"]
    )
    assert code == 2 and capsys.readouterr().err.startswith("jawqc: error:")


def test_sample_command_writes_scans_and_truth(CLASS, tmp_path: Path) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "service.cli",
            "sample",
            "--side",
            "left",
            "--state",
            "bad-profile",
            "--points",
            "8000",
            "--formats",
            "ply,obj",
            "-o",
            str(tmp_path),
            "--class",
            str(CLASS),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert proc.returncode == 0, proc.stderr
    files = json.loads(proc.stdout)["files"]
    assert {Path(f).name for f in files} == {
        "left-bad-profile.ply",
        "left-bad-profile.obj",
        "left-bad-profile.truth.json",
    }
    truth = json.loads((tmp_path / "left-bad-profile.truth.json").read_text())
    assert truth["face_offsets"]["L1"]["offset_mm"] == 0.2
