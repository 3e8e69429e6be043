"""E57 uploads (issue 12): the ``scan_index`` field chooses one scan of a multi-scan file, in
the request (synchronous) and in the job (queued) alike; it is kept with the inspection; a
scan index the file does not have is a 422 naming how many scans it holds."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from core.mechanics.tolerance_class import ToleranceClass
from core.scan.formats import count_points, read_scan, write_e57
from tests.service.conftest import Svc, install_class, start

SCANS = Path(__file__).resolve().parents[2] / "samples" / "scans"
CLASS = SCANS / "seed-class.json"


@pytest.fixture(scope="module")
def twin(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Scan 0: the good right jaw; scan 1: the same jaw 600 mm away, turned 90 deg, thinned.
    Each alone is a jaw; merged they are two jaws."""
    pts = np.asarray(read_scan(SCANS / "seed-right-good.ply").points)
    q90 = (np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4))
    path = tmp_path_factory.mktemp("e57") / "twin.e57"
    return write_e57(path, [(pts, (1, 0, 0, 0), (0, 0, 0)), (pts[::2], q90, (600.0, 0, 0))])


def _install(svc: Svc) -> str:
    return install_class(svc.runtime, ToleranceClass.from_dict(CLASS.read_bytes()))


def _post(svc: Svc, rev: str, path: Path, **data: Any) -> Any:
    return svc.client.post(
        "/v1/inspections",
        files={"scan": (path.name, path.read_bytes())},
        data={"class_revision": rev, "side": "right", **data},
        headers=svc.h("operator"),
    )


def _finished(svc: Svc, r: Any) -> dict[str, Any]:
    body: dict[str, Any] = r.json()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and body["state"] in ("queued", "running"):
        time.sleep(0.2)
        body = svc.client.get(f"/v1/inspections/{body['id']}", headers=svc.h()).json()
    return body


def test_one_scan_is_inspected_in_the_request(svc: Svc, twin: Path) -> None:
    rev = _install(svc)
    r = _post(svc, rev, twin, scan_index="1")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["scan_index"] == 1 and body["state"] == "completed"
    assert body["verdict"] == "pass"
    assert body["result"]["n_points"] == count_points(twin, scan_index=1)


def test_one_scan_is_inspected_by_the_job(settings_factory: Any, twin: Path) -> None:
    for svc in start(settings_factory(sync_max_points=1000)):
        rev = _install(svc)
        r = _post(svc, rev, twin, scan_index="0")
        assert r.status_code == 202, r.text
        body = _finished(svc, r)
        assert body["state"] == "completed", body.get("problem")
        assert body["scan_index"] == 0 and body["verdict"] == "pass"
        assert body["result"]["n_points"] == count_points(twin, scan_index=0)


def test_without_scan_index_every_scan_is_merged(svc: Svc) -> None:
    rev = _install(svc)
    r = _post(svc, rev, SCANS / "seed-right-good.e57")
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["scan_index"] is None and body["verdict"] == "pass"
    assert body["result"]["n_points"] == count_points(SCANS / "seed-right-good.e57")


def test_a_missing_scan_is_a_422_naming_the_scans(svc: Svc, twin: Path) -> None:
    rev = _install(svc)
    r = _post(svc, rev, twin, scan_index="5")
    assert r.status_code == 422
    assert r.headers["content-type"].startswith("application/problem+json")
    assert "scan index 5 does not exist" in r.json()["detail"]
    assert "holds 2 scans" in r.json()["detail"]
    r = _post(svc, rev, SCANS / "seed-right-good.ply", scan_index="1")
    assert r.status_code == 422 and "holds one scan" in r.json()["detail"]
    r = _post(svc, rev, twin, scan_index="-1")
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "scan_index"
