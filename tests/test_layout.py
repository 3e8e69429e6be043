"""Repository-level guarantees: the dependency rule, the CLI surface, the CI entry."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN_IN_CORE = ("service", "fastapi", "sqlalchemy", "matplotlib", "starlette", "pydantic")


def _imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("path", sorted((ROOT / "core").rglob("*.py")), ids=lambda p: p.name)
def test_core_never_imports_web_db_or_plotting(path: Path) -> None:
    bad = _imported_modules(path) & set(FORBIDDEN_IN_CORE)
    assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}; core must stay a pure library"


def test_cli_help_lists_every_subcommand() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "service.cli", "--help"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for name in ("serve", "check", "tolerance", "inspect", "sample"):
        assert name in out, f"`jawqc --help` does not list {name!r}"


def test_cli_unknown_command_exits_nonzero() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "service.cli", "frobnicate"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "invalid choice" in proc.stderr


def test_ci_runs_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "./dev.sh test" in readme
    assert "./dev.sh test" in ci


def test_every_subcommand_module_exists() -> None:
    from service.cli import COMMANDS

    for name in COMMANDS:
        assert (ROOT / "service" / "commands" / f"{name}.py").is_file(), f"jawqc {name} missing"
