"""Child processes that die with their parent (no heavy imports: a spawned child imports this
module first, so the lifeline is in place before numpy, SQLAlchemy or FastAPI load)."""

from __future__ import annotations

import ctypes
import logging
import os
import signal
import sys
import threading
import time

__all__ = ["die_with_parent", "watch_parent"]

_log = logging.getLogger("jawqc.jobs")

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def watch_parent(parent_pid: int, *, interval: float = 0.5) -> threading.Thread:
    """Start a daemon thread that ends this process (``os._exit``) once ``parent_pid`` is no
    longer its parent (the parent died and the process was re-parented)."""

    def run() -> None:
        while True:
            time.sleep(interval)
            if os.getppid() != parent_pid:
                os._exit(70)

    t = threading.Thread(target=run, name="jawqc-parent-watch", daemon=True)
    t.start()
    return t


def die_with_parent(parent_pid: int, *, interval: float = 0.5) -> None:
    """Child initializer: this process dies with ``parent_pid``.

    On Linux the kernel sends SIGKILL when the parent goes (``prctl(PR_SET_PDEATHSIG)``; the
    "parent" is the thread that spawned the child, so fit processes are spawned by their job
    thread, which lives as long as the pool). Everywhere a watchdog thread polls the parent
    pid every ``interval`` seconds; a parent that died before the signal was armed ends the
    child at once.
    """
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
                _log.warning("prctl(PR_SET_PDEATHSIG) failed: errno %d", ctypes.get_errno())
        except (OSError, AttributeError):
            _log.warning("prctl is not available; the parent watchdog alone ends this process")
    if os.getppid() != parent_pid:
        os._exit(70)
    watch_parent(parent_pid, interval=interval)
