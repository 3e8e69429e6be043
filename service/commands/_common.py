"""Helpers shared by the ``jawqc`` subcommands."""

from __future__ import annotations

import sys

__all__ = ["cli_error"]


def cli_error(message: object, code: int = 2) -> int:
    """Print ``jawqc: error: <message>`` (whitespace collapsed to one line) to stderr.

    Returns ``code``, the exit status: 2 for unusable input (the default), 1 for a refusal.
    """
    print(f"jawqc: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code
