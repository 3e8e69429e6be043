"""Every registered scan format through the HTTP API gives the CLI's verdict (issue 11 item 1).

The service keeps an upload in a temp file without an extension, so these tests prove the
readers go by the declared format, never by the file name: every file of ``samples/scans`` is
uploaded (multipart, real app on SQLite) and must reach the verdict ``jawqc inspect`` gives it
with ``samples/scans/seed-class.json``; so must the OBJ and PLY meshes of the STL sample's solid,
written by ``jawqc sample`` (no OBJ or PLY mesh is shipped).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest

from core.mechanics.tolerance_class import ToleranceClass
from core.scan.formats import SCAN_FORMATS, format_for_path
from service.cli import main
from tests.service.conftest import Svc, install_class

ROOT = Path(__file__).resolve().parents[2]
SCANS = ROOT / "samples" / "scans"
CLASS = SCANS / "seed-class.json"
SAMPLE_SCANS = sorted(p.name for p in SCANS.iterdir() if format_for_path(p) is not None)
#: the README's command for seed-right-good, written as the mesh variants no sample ships
MESH_VARIANTS = ("obj", "ply-mesh")


@pytest.fixture(scope="module")
def meshes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("meshes")
    args = ["sample", "--class", str(CLASS), "-o", str(out), "--points", "30000", "--side",
            "right", "--state", "good", "--outliers", "0.005", "--support-plane", "--seed", "1",
            "--name", "seed-right-good", "--formats", ",".join(MESH_VARIANTS)]  # fmt: skip
    assert main(args) == 0
    return {"obj": out / "seed-right-good.obj", "ply-mesh": out / "seed-right-good.mesh.ply"}


def _side(scan: Path) -> str:
    return "left" if "left" in scan.name else "right"


def _cli_verdict(scan: Path, capsys: pytest.CaptureFixture[str]) -> str:
    code = main(["inspect", str(scan), "--class", str(CLASS), "--side", _side(scan)])
    out = capsys.readouterr().out
    assert code == 0, out
    return str(json.loads(out)["verdict"])


def _finished(svc: Svc, r: Any) -> dict[str, Any]:
    """The inspection a POST created, waiting for its job when it was queued (202)."""
    body: dict[str, Any] = r.json()
    if r.status_code == 202:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and body["state"] in ("queued", "running"):
            time.sleep(0.1)
            body = svc.client.get(f"/v1/inspections/{body['id']}", headers=svc.h()).json()
    return body


def test_the_scans_cover_every_registered_format(meshes: dict[str, Path]) -> None:
    """Samples plus the generated meshes exercise each format's reader, and each kind of
    content (PLY: binary points, ASCII points, a mesh)."""
    scans = [SCANS / n for n in SAMPLE_SCANS] + list(meshes.values())
    assert {format_for_path(p).name for p in scans} == {f.name for f in SCAN_FORMATS}  # type: ignore[union-attr]


def test_the_sample_class_is_the_seed_class(seed_tclass: Any) -> None:
    """samples/scans/seed-class.json is the class the conftest computes from the seed design."""
    assert ToleranceClass.from_dict(CLASS.read_bytes()).revision == seed_tclass.revision


@pytest.mark.parametrize("scan", [*SAMPLE_SCANS, *MESH_VARIANTS])
def test_upload_gives_the_cli_verdict(
    svc: Svc, meshes: dict[str, Path], scan: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = meshes[scan] if scan in meshes else SCANS / scan
    expected = _cli_verdict(path, capsys)
    rev = install_class(svc.runtime, ToleranceClass.from_dict(CLASS.read_bytes()))
    r = svc.client.post(
        "/v1/inspections",
        files={"scan": (path.name, path.read_bytes())},
        data={"class_revision": rev, "side": _side(path), "serial": path.stem},
        headers=svc.h("operator"),
    )
    assert r.status_code in (201, 202), r.text
    body = _finished(svc, r)
    assert body["state"] == "completed", body.get("problem")
    assert body["verdict"] == expected
    assert body["scan"]["format"] == format_for_path(path).name  # type: ignore[union-attr]
    if "good" in path.name:
        assert expected == "pass"  # the STL of issue 11 item 1 (and its OBJ/PLY twins) pass


def test_raw_mesh_body_is_read_as_its_media_type(svc: Svc) -> None:
    """A raw STL body (``model/stl``, no file name, no ``format``) is read as STL: the media
    type names the format through the registry."""
    from service.api.uploads import RAW_MEDIA_TYPES

    assert (
        RAW_MEDIA_TYPES["model/stl"] == "stl"
        and RAW_MEDIA_TYPES["application/octet-stream"] is None
    )
    rev = install_class(svc.runtime, ToleranceClass.from_dict(CLASS.read_bytes()))
    r = svc.client.post(
        "/v1/inspections",
        params={"class_revision": rev, "side": "right"},
        content=(SCANS / "seed-right-good.stl").read_bytes(),
        headers=svc.h("operator") | {"Content-Type": "model/stl"},
    )
    assert r.status_code in (201, 202), r.text
    body = _finished(svc, r)
    assert (body["state"], body["verdict"], body["scan"]["format"]) == ("completed", "pass", "stl")


def test_operator_page_accepts_every_registered_extension(svc: Svc) -> None:
    from core.scan.formats import file_extensions

    page = svc.client.get("/").text
    assert f'accept="{",".join(file_extensions())}"' in page and "{{" not in page


def test_pcd_with_a_fractional_size_is_a_422_naming_the_line(svc: Svc) -> None:
    """Issue 11 item 9: was a ValueError (500)."""
    data = (SCANS / "seed-left-good.pcd").read_bytes().replace(b"SIZE 4 4 4\n", b"SIZE 4 4 4.5\n")
    rev = install_class(svc.runtime, ToleranceClass.from_dict(CLASS.read_bytes()))
    r = svc.client.post(
        "/v1/inspections",
        files={"scan": ("jaw-17.pcd", data)},
        data={"class_revision": rev, "side": "left"},
        headers=svc.h("operator"),
    )
    assert r.status_code == 422, r.text
    problem = r.json()
    assert problem["type"] == "urn:jawqc:problem:scan-format"
    assert "jaw-17.pcd: malformed PCD header line 'SIZE 4 4 4.5'" in problem["detail"]
