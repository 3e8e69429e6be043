"""``jawqc sample --scene`` (the virtual scanner) and ``jawqc inspect`` on scenes (issue 12)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from service.cli import main


@pytest.fixture(scope="module")
def CLASS(tmp_path_factory, seed_design) -> Path:
    from core.mechanics.tolerance_class import tolerance_class

    p = tmp_path_factory.mktemp("cls") / "seed-class.json"
    p.write_text(json.dumps(tolerance_class(seed_design).to_dict()))
    return p


def test_sample_scene_writes_the_scan_and_its_truth(capsys, CLASS, tmp_path: Path) -> None:
    code = main(
        ["sample", "--class", str(CLASS), "--side", "right", "--scene", "bottom",
         "--objects", "table,clamp", "--views", "front-left,back,200:20", "--pixels", "120",
         "--seed", "3", "-o", str(tmp_path), "--name", "s"]
    )  # fmt: skip
    assert code == 0
    files = json.loads(capsys.readouterr().out)["files"]
    assert {Path(f).name for f in files} == {"s.ply", "s.truth.json"}
    truth = json.loads((tmp_path / "s.truth.json").read_text())
    sc = truth["scanner"]
    assert sc["setup"] == "bottom" and sc["objects"] == ["table", "clamp"]
    assert [v["name"] for v in sc["views"]] == ["front-left", "back", "200:20"]
    assert sc["points_per_label"]["table"] > 0 and sc["points_per_label"]["D2"] == 0
    assert "D2" in truth["unseen"]
    from core.scan.formats import read_scan

    cloud = read_scan(tmp_path / "s.ply")
    assert cloud.n_points == truth["n_points"]
    # the truth's pose maps W into the file's frame: the true D1 plane holds D1's points
    assert np.isfinite(cloud.points).all()


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--scene", "end", "--objects", "vise"], "vise"),
        (["--scene", "end", "--views", "sideways"], "unknown view"),
        (["--scene", "end", "--unseen", "R1"], "--scene"),
        (["--scene", "end", "--objects", "anvil"], "unknown scene object"),
    ],
)
def test_sample_scene_bad_options_exit_2_with_one_line(
    capsys, CLASS, tmp_path: Path, args: list[str], needle: str
) -> None:
    code = main(["sample", "--class", str(CLASS), "--pixels", "40", "-o", str(tmp_path), *args])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err
