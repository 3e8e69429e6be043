"""The ``jawqc`` console script.

Subcommands live in ``service.commands.<name>`` and are imported only when used,
so ``jawqc --help`` stays fast. Exit codes: 0 = completed computation (whatever
the verdict), 2 = malformed input (one line on stderr), 1 = other failure.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

__all__ = ["COMMANDS", "main"]

#: name -> one-line help; the module service.commands.<name> implements it.
COMMANDS: dict[str, str] = {
    "serve": "run the HTTP service (embedded defaults: SQLite under ./var, in-process jobs)",
    "check": "Problem (1): is a jaw design admissible? (design JSON -> diagnostics)",
    "tolerance": "Problem (2): compute the tolerance class [J_min, J_max] of a design",
    "design": "synthesize the maximal admissible jaw design J_max from a part (no jaws given)",
    "inspect": "judge a 3D scan of one machined jaw against a tolerance class (offline)",
    "sample": "write synthetic scans of a jaw design (any state, noise, pose, formats)",
    "batch": "inspect a directory or zip of scans with a manifest offline; write the batch report",
    "report": "fetch a report (inspection, batch, SPC) from a running service",
    "classes": "re-check the service's stored tolerance classes against the running mechanics",
}


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="jawqc",
        description="jawqc: tolerance classes and scan inspection of trapezoidal gripper jaws.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in COMMANDS.items():
        sub.add_parser(name, help=help_text, description=help_text, add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = _build_parser()
    if not args_list or args_list[0] not in COMMANDS:
        parser.parse_args(args_list)  # prints help/usage and exits
        return 2
    name = args_list[0]
    module = importlib.import_module(f"service.commands.{name}")
    sub = argparse.ArgumentParser(prog=f"jawqc {name}", description=COMMANDS[name])
    module.add_arguments(sub)
    args = sub.parse_args(args_list[1:])
    code: int = module.run(args)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
