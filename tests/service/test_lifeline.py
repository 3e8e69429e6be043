"""Processes that die with their parent (service/jobs/lifeline.py): the kernel's parent-death
signal and the watchdog fallback, each shown alone with a real SIGKILL of the parent."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

CHILD = """
import os, sys, time
from service.jobs.lifeline import die_with_parent, watch_parent
if sys.argv[1] == "prctl":
    die_with_parent(os.getppid(), interval=3600)  # the watchdog is too slow to matter here
else:
    watch_parent(os.getppid(), interval=0.05)
print("armed", flush=True)
time.sleep(60)
"""
PARENT = """
import subprocess, sys, time
child = subprocess.Popen([sys.executable, "-c", sys.argv[1], sys.argv[2]], stdout=subprocess.PIPE, text=True)
assert child.stdout.readline().strip() == "armed"
print(child.pid, flush=True)
time.sleep(60)
"""


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl and /proc")
@pytest.mark.parametrize("how", ["prctl", "watchdog"])
def test_fault_child_dies_with_its_killed_parent(how: str) -> None:
    parent = subprocess.Popen(
        [sys.executable, "-c", PARENT, CHILD, how], stdout=subprocess.PIPE, text=True, cwd=ROOT
    )
    try:
        assert parent.stdout is not None
        child = int(parent.stdout.readline())
        assert not _gone(child)
        parent.send_signal(signal.SIGKILL)
        parent.wait(10)
        deadline = time.monotonic() + 3
        while not _gone(child) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _gone(child), f"pid {child} outlived its parent ({how})"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        if parent.stdout is not None:
            parent.stdout.close()


def test_child_of_a_parent_already_gone_exits_at_once() -> None:
    """The parent died before the child armed its lifeline: the child ends immediately."""
    code = "import os\nfrom service.jobs.lifeline import die_with_parent\ndie_with_parent(os.getppid() + 1_000_000)\nprint('alive')"
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=30
    )
    assert run.returncode == 70 and "alive" not in run.stdout
