"""The operator page in a real browser: key, upload, verdict and overlay (headless Chromium)."""

from __future__ import annotations

import json
import shutil
import subprocess
import time
from pathlib import Path
from typing import TYPE_CHECKING

import httpx
import pytest

from tests.integration.test_serve_e2e import _free_port, _serve, _stop, _wait_ready

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

HERE = Path(__file__).resolve().parent

pytestmark = pytest.mark.browser


def _devtools_port(profile: Path, proc: subprocess.Popen[bytes]) -> int:
    f = profile / "DevToolsActivePort"
    for _ in range(200):
        if f.exists() and f.read_text().strip():
            return int(f.read_text().split()[0])
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    pytest.fail("chromium did not start")


def test_operator_page_uploads_and_shows_verdict(
    tmp_path: Path, seed_tclass: ToleranceClass
) -> None:
    chromium, node = shutil.which("chromium"), shutil.which("node")
    if chromium is None or node is None:
        pytest.skip("needs Debian chromium and node")
    from tests.service.conftest import synth_scan_bytes

    scan = tmp_path / "SN-page.ply"
    scan.write_bytes(synth_scan_bytes(seed_tclass, tmp=tmp_path))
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
             f"--user-data-dir={profile}", "--remote-debugging-port=0", f"{base}/"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        devtools = _devtools_port(profile, browser)
        out = subprocess.run(
            [node, "--experimental-websocket", "--no-warnings", str(HERE / "operator_page.mjs"),
             str(devtools), key, str(scan)],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert out.returncode == 0, out.stderr
        seen = json.loads(out.stdout.strip().splitlines()[-1])
        assert seen["classes"] == 1
        assert seen["verdict"] in ("PASS", "FAIL", "INCONCLUSIVE"), seen
        assert seen["overlay"] is True, seen
        listed = httpx.get(f"{base}/v1/inspections", headers={"X-API-Key": key}).json()
        assert listed["count"] == 1 and listed["data"][0]["serial"] == "SN-page"
        assert listed["data"][0]["verdict"].upper() == seen["verdict"]
    finally:
        if browser is not None:
            browser.terminate()
            browser.wait(timeout=10)
        _stop(server)
