"""Import rules that import-linter cannot express (run by ``./dev.sh test`` in the lint step).

1. Every name imported from a ``core`` module is in that module's ``__all__`` (or is one of its
   submodules). ``__all__`` is read from the source (AST), nothing is imported.
2. Library code (``core``, ``service``) and the benchmarks never import an underscore name of
   another module, and never a private (``_name``) module of another package.
3. Tests may white-box a private kernel (underscore names, private modules); rule 1 still
   holds for every public name they import.

Exit 0 when clean; otherwise one line per violation (``path:line: message``) and exit 1.
"""

from __future__ import annotations

import ast
import sys
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # set by main(--root) for the checker's own tests
SCANNED = ("core", "service", "benchmarks", "tests", "tools")


def module_file(mod: str) -> Path | None:
    base = ROOT.joinpath(*mod.split("."))
    if base.with_suffix(".py").is_file():
        return base.with_suffix(".py")
    if (base / "__init__.py").is_file():
        return base / "__init__.py"
    return None


@cache
def exported(mod: str) -> frozenset[str] | None:
    """The names in ``mod.__all__`` (None when the module has no literal ``__all__``)."""
    path = module_file(mod)
    if path is None:
        return None
    tree = ast.parse(path.read_text(), str(path))
    for node in tree.body:
        targets: list[ast.expr] = []
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return frozenset(ast.literal_eval(value))
    return None


def module_of(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def package_of(mod: str, is_pkg: bool) -> str:
    return mod if is_pkg else mod.rpartition(".")[0]


def check_file(path: Path) -> list[str]:
    out: list[str] = []
    me = module_of(path)
    my_pkg = package_of(me, path.name == "__init__.py")
    in_tests = path.relative_to(ROOT).parts[0] == "tests"
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        mods: list[tuple[str, list[str]]] = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            mods.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            mods.extend((a.name, []) for a in node.names)
        for mod, names in mods:
            if mod.split(".")[0] != "core":
                continue
            where = f"{path.relative_to(ROOT)}:{node.lineno}"
            parts = mod.split(".")
            private = [i for i, p in enumerate(parts) if p.startswith("_")]
            if private and not in_tests:
                owner = ".".join(parts[: private[0]])
                if my_pkg != owner:
                    out.append(f"{where}: {mod} is private to package {owner}")
            for name in names:
                if module_file(f"{mod}.{name}") is not None:  # a submodule
                    if name.startswith("_") and not in_tests and my_pkg != mod:
                        out.append(f"{where}: {mod}.{name} is private to package {mod}")
                    continue
                if name.startswith("_"):
                    if not in_tests:
                        out.append(f"{where}: imports private name {name} from {mod}")
                    continue
                names_all = exported(mod)
                if names_all is None:
                    out.append(f"{where}: {mod} has no literal __all__ (imported: {name})")
                elif name not in names_all:
                    out.append(f"{where}: {name} is not in {mod}.__all__")
    return out


def main(argv: list[str] | None = None) -> int:
    global ROOT
    args = sys.argv[1:] if argv is None else argv
    if args[:1] == ["--root"] and len(args) == 2:
        ROOT = Path(args[1]).resolve()
        exported.cache_clear()
    problems: list[str] = []
    for top in SCANNED:
        for path in sorted((ROOT / top).rglob("*.py")):
            if ".venv" in path.parts:
                continue
            problems.extend(check_file(path))
    for p in problems:
        print(p)
    if problems:
        print(f"check_imports: {len(problems)} violation(s)", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
