"""Machine description and docs/benchmarks.md section writer for the benchmark scripts."""

from __future__ import annotations

import os
import platform
import re
from pathlib import Path

import numpy as np
import scipy
import shapely

__all__ = ["machine", "write_section"]


def machine() -> str:
    """One line: CPU count, model, Python and library versions."""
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
