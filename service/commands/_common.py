"""Helpers shared by the ``jawqc`` subcommands."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

__all__ = ["cli_error", "write_atomic"]


def cli_error(message: object, code: int = 2) -> int:
    """Print ``jawqc: error: <message>`` (whitespace collapsed to one line) to stderr.

    Returns ``code``, the exit status: 2 for unusable input (the default), 1 for a refusal.
    """
    print(f"jawqc: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def write_atomic(path: Path, body: bytes) -> None:
    """Write ``body`` to ``path`` through a temporary file in the same directory and a rename
    (a reader never sees half a report; a failed write leaves no temp file)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(body)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
