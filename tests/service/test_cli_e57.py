"""``jawqc inspect`` on an E57 file with several scans (issue 12): merged by default, one
chosen with ``--scan-index``, a missing index refused with one line."""

from __future__ import annotations

import json
from pathlib import Path

from service.cli import main

SCANS = Path(__file__).resolve().parents[2] / "samples" / "scans"
E57 = SCANS / "seed-right-good.e57"
CLASS = SCANS / "seed-class.json"


def _inspect(capsys, *extra: str) -> tuple[int, str, str]:
    code = main(["inspect", str(E57), "--class", str(CLASS), "--side", "right", *extra])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_views_are_merged_and_judged_like_the_ply(capsys) -> None:
    code, out, _ = _inspect(capsys)
    doc = json.loads(out)
    assert code == 0 and doc["verdict"] == "pass"
    assert doc["n_points"] == 37743  # both scans (the PLY sample's points)


def test_a_scan_index_that_does_not_exist_exits_2_with_one_line(capsys) -> None:
    code, _, err = _inspect(capsys, "--scan-index", "2")
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("jawqc: error:")
    assert "scan index 2 does not exist" in err and "holds 2 scans" in err


def test_one_view_alone_is_read_by_index(capsys) -> None:
    """View 1 is half the jaw: only its points are inspected (the verdict is the pipeline's:
    with datum D2 unseen it falls back, DESIGN.md §4)."""
    from core.scan.formats import count_points

    code, out, _ = _inspect(capsys, "--scan-index", "1")
    doc = json.loads(out)
    assert code == 0 and doc["verdict"] in ("pass", "fail", "inconclusive")
    assert doc["n_points"] == count_points(E57, scan_index=1) < 37743
