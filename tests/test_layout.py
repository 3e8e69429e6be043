"""Repository-level guarantees: the dependency rule, the CLI surface, the CI entry."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _check_imports(root: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(ROOT / "tools" / "check_imports.py"), "--root", str(root)],
        capture_output=True,
        text=True,
    )


def test_the_tree_keeps_the_import_rules() -> None:
    """tools/check_imports.py (also in the lint step) finds nothing in the repository."""
    proc = _check_imports(ROOT)
    assert proc.returncode == 0, proc.stdout


def test_import_rules_catch_private_and_unexported_names(tmp_path: Path) -> None:
    """The checker flags a private module, a private name and a name missing from __all__,
    and lets a test white-box a private kernel."""
    (tmp_path / "core" / "pkg").mkdir(parents=True)
    (tmp_path / "core" / "__init__.py").write_text("__all__ = []\n")
    (tmp_path / "core" / "pkg" / "__init__.py").write_text("__all__ = []\n")
    (tmp_path / "core" / "pkg" / "_kernel.py").write_text("__all__ = ['fast']\ndef fast(): ...\n")
    (tmp_path / "core" / "pkg" / "mod.py").write_text(
        "__all__ = ['public']\ndef public(): ...\ndef other(): ...\ndef _hidden(): ...\n"
    )
    (tmp_path / "service").mkdir()
    (tmp_path / "service" / "use.py").write_text(
        "from core.pkg import _kernel\n"
        "from core.pkg._kernel import fast\n"
        "from core.pkg.mod import _hidden, other, public\n"
    )
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "test_k.py").write_text(
        "from core.pkg._kernel import fast\nfrom core.pkg.mod import _hidden, public\n"
    )
    proc = _check_imports(tmp_path)
    assert proc.returncode == 1
    lines = sorted(proc.stdout.splitlines())
    assert lines == [
        "service/use.py:1: core.pkg._kernel is private to package core.pkg",
        "service/use.py:2: core.pkg._kernel is private to package core.pkg",
        "service/use.py:3: imports private name _hidden from core.pkg.mod",
        "service/use.py:3: other is not in core.pkg.mod.__all__",
    ]


def test_layer_contracts_are_declared() -> None:
    """The import-linter contracts of docs/dev/architecture.md are configured (the lint step
    runs them); a broken contract is a lint failure, shown by running lint-imports here."""
    import tomllib

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    names = {c["name"] for c in cfg["contracts"]}
    assert {
        "core never imports service",
        "core.mechanics never imports core.scan",
        "core is a pure library: no web, database, schema or plotting packages",
        "library code never imports the test support",
        "private kernels of core.mechanics stay inside it",
    } <= names
    lint = Path(sys.executable).with_name("lint-imports")
    proc = subprocess.run([str(lint), "--no-cache"], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-2000:]


def test_cli_help_lists_every_subcommand() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "service.cli", "--help"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for name in ("serve", "check", "tolerance", "inspect", "sample", "batch", "report"):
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
