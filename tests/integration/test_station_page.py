"""The operator station page in Debian's headless Chromium, flow by flow (issue 14).

One ``jawqc serve`` (with its seed class) and one browser; ``station_page.mjs`` drives the
page over the DevTools protocol: sign-in, a single upload that passes, a failing scan whose
nonconforming characteristic is on screen, a PDF report download, a batch with every verdict,
the history filtered and a row opened with the keyboard. Screenshots are written to
``tests/artifacts/station_page/`` (git-ignored) for a person to look at.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import httpx
import pytest

from tests.integration.test_operator_page import _devtools_port
from tests.integration.test_serve_e2e import _free_port, _serve, _stop, _wait_ready

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SAMPLES = ROOT / "samples" / "scans"
ARTIFACTS = ROOT / "tests" / "artifacts" / "station_page"

pytestmark = pytest.mark.browser


def test_station_page_flows(tmp_path: Path) -> None:
    chromium, node = shutil.which("chromium"), shutil.which("node")
    if chromium is None or node is None:
        pytest.skip("needs Debian chromium and node")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    for old in ARTIFACTS.glob("*.png"):
        old.unlink()
    downloads = tmp_path / "downloads"
    downloads.mkdir()
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    log = tmp_path / "serve.log"
    server = _serve(tmp_path / "var", port, log, {})
    browser = None
    try:
        lines = _wait_ready(server, base, log)
        key = next(ln.rsplit(" ", 1)[1] for ln in lines if "bootstrap admin API key" in ln)
        profile = tmp_path / "profile"
        browser = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             f"--user-data-dir={profile}", "--remote-debugging-port=0", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        devtools = _devtools_port(profile, browser)
        out = subprocess.run(
            [node, "--experimental-websocket", "--no-warnings", str(HERE / "station_page.mjs"),
             str(devtools), base, key, str(SAMPLES), str(ARTIFACTS), str(downloads)],
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert out.returncode == 0, out.stderr[-4000:]
        seen = json.loads(out.stdout.strip().splitlines()[-1])

        assert seen["badKey"] == "key not accepted"
        assert seen["classLabels"] and all(" — " in c for c in seen["classLabels"])
        assert "rev " in seen["classLabels"][0]  # named by part and design, revision last

        assert seen["pass"]["banner"] == "PASS" and seen["pass"]["progress"] == 1
        assert "nonconform" not in seen["pass"]["decisions"]
        assert seen["pass"]["downloads"] == ["PDF report", "CSV report", "QIF 3 results"]

        fail = seen["fail"]
        assert fail["banner"] == "FAIL", fail
        assert fail["decisions"][0] == "nonconform"  # nonconforming first
        assert fail["decisions"] == sorted(
            fail["decisions"], key=["nonconform", "inconclusive", "conform"].index
        )
        assert fail["firstRow"] and fail["firstRow"] in fail["failingLine"]
        assert fail["firstRowColour"] not in ("", "rgba(0, 0, 0, 0)")  # coloured
        assert fail["disposition"], fail
        assert seen["failVisible"] is True

        pdfs = list(downloads.glob("*.pdf"))
        assert [p.name for p in pdfs] == ["SN-BAD-1-right.pdf"], seen["downloadNote"]
        assert pdfs[0].read_bytes().startswith(b"%PDF")

        assert dict(seen["batch"]) == {
            "seed-right-good.ply": "pass",
            "seed-left-good.pcd": "pass",
            "seed-right-bad-profile.xyz": "fail",
        }, seen
        assert [row[1] for row in seen["batchManifest"]] == ["right", "left", "right"]
        assert seen["batchReports"] == ["PDF report", "CSV report", "JSON report"]
        assert seen["tabletOverflow"] is False

        assert seen["historyTabByKeyboard"] is True
        assert seen["historyAll"] == 5
        assert sorted(s for s, _ in seen["historyFail"]) == ["SN-BAD-1", "seed-right-bad-profile"]
        assert {v for _, v in seen["historyFail"]} == {"FAIL"}
        assert seen["historyDetail"] == "pass"

        assert seen["innerHTMLUsed"] is False
        assert seen["consoleErrors"] == []
        listed = httpx.get(
            f"{base}/v1/inspections", params={"station": "QC-1"}, headers={"X-API-Key": key}
        ).json()
        assert listed["count"] == 3  # the batch's rows carry the station filled in on the page
        for name in ("01-signed-in", "02-single-pass", "03-single-fail", "04-batch", "05-history"):
            assert (ARTIFACTS / f"{name}.png").stat().st_size > 10_000
    finally:
        if browser is not None:
            browser.terminate()
            browser.wait(timeout=10)
        _stop(server)
