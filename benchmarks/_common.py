"""Helpers shared by the benchmark scripts: machine lines, timestamp, docs/benchmarks.md sections.

The scripts run as ``.venv/bin/python benchmarks/<script>.py``, so this module is imported as
``_common`` (the script's folder is ``sys.path[0]``).

Two section conventions live in docs/benchmarks.md: :func:`replace_section` owns the text from a
level-2 heading to the next one; :func:`write_section` owns a block between
``<!-- BEGIN name -->`` / ``<!-- END name -->`` markers.
"""

from __future__ import annotations

import datetime as dt
import math
import os
import platform
import re
import statistics
import time
from collections.abc import Callable
from pathlib import Path

__all__ = [
    "DOC",
    "host",
    "machine",
    "publish",
    "replace_section",
    "time_calls",
    "timing_row",
    "utc_now",
    "write_section",
]

DOC = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"


def host() -> str:
    """``node (machine, N cores, Python X.Y.Z)`` of the machine the figures were measured on."""
    return (
        f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()})"
    )


def time_calls(fn: Callable[[], object], repeat: int) -> list[float]:
    """Wall time of ``repeat`` calls of ``fn`` in ms (``time.perf_counter``), after one warm-up."""
    fn()  # warm-up (imports, caches)
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t0) * 1e3)
    return out


def timing_row(name: str, ms: list[float], digits: int = 3) -> str:
    """A Markdown row ``| name | median | p90 | min | n |`` of timings in ms."""
    s = sorted(ms)
    p90 = s[min(len(s) - 1, math.ceil(0.9 * len(s)) - 1)]
    f = f".{digits}f"
    return f"| {name} | {statistics.median(ms):{f}} | {p90:{f}} | {min(ms):{f}} | {len(ms)} |"


def utc_now() -> str:
    """The current time as ``YYYY-MM-DD HH:MM UTC``."""
    return dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")


def replace_section(section: str, text: str, doc: Path = DOC) -> None:
    """Replace the ``section`` heading up to the next level-2 heading of ``doc`` by ``text``.

    ``text`` starts with the ``section`` heading itself. A missing section is appended after a
    blank line; a missing file starts as ``# Benchmarks``. The file always ends with a newline.
    """
    cur = doc.read_text(encoding="utf-8") if doc.exists() else "# Benchmarks\n"
    if section in cur:
        start = cur.index(section)
        nxt = cur.find("\n## ", start + len(section))
        cur = cur[:start] + text + ("" if nxt < 0 else cur[nxt:])
    else:
        cur = cur.rstrip("\n") + "\n\n" + text
    doc.write_text(cur if cur.endswith("\n") else cur + "\n", encoding="utf-8")


def publish(section: str, lines: list[str], write: bool) -> int:
    """Print the section ``lines`` and, when ``write``, put them into docs/benchmarks.md
    (:func:`replace_section`); returns the script's exit status 0."""
    text = "\n".join(lines)
    print(text)
    if write:
        replace_section(section, text)
    return 0


def machine() -> str:
    """One line: CPU count, model, Python and library versions, load average."""
    import numpy as np
    import scipy
    import shapely

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:  # pragma: no cover
        pass
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return (
        f"{os.cpu_count()} cores ({cpu}), CPython {platform.python_version()}, numpy "
        f"{np.__version__}, scipy {scipy.__version__}, shapely {shapely.__version__}; load "
        f"average {load} when the table was written (the cores are shared: timings include "
        "contention)"
    )


def write_section(doc: Path, name: str, body: str) -> None:
    """Replace (or append) the block between ``<!-- BEGIN name -->`` and ``<!-- END name -->``."""
    begin, end = f"<!-- BEGIN {name} -->", f"<!-- END {name} -->"
    text = doc.read_text() if doc.exists() else "# Benchmarks\n"
    block = f"{begin}\n{body.rstrip()}\n{end}"
    heading = body.lstrip().splitlines()[0]
    if begin in text and end in text:
        text = re.sub(re.escape(begin) + r".*?" + re.escape(end), lambda _: block, text, flags=re.S)
    elif heading.startswith("#") and heading in text:
        # markers lost by another writer: replace from our heading to our END marker (if it
        # follows) or to the next level-2 heading
        i = text.index(heading)
        j_end = text.find(end, i)
        j_next = text.find("\n## ", i + len(heading))
        if j_end != -1 and (j_next == -1 or j_end < j_next):
            j = j_end + len(end)
        else:
            j = len(text) if j_next == -1 else j_next
        text = text[:i] + block + text[j:]
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    doc.write_text(text)
