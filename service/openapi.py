"""Regenerate (or check) openapi.yaml at the repository root from ``create_app().openapi()``.

python -m service.openapi           # write openapi.yaml
python -m service.openapi --check   # exit 1 when openapi.yaml differs
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path
from typing import Any

import yaml

__all__ = ["OPENAPI_PATH", "current_spec", "main", "render"]

OPENAPI_PATH = Path(__file__).resolve().parents[1] / "openapi.yaml"


def current_spec() -> dict[str, Any]:
    """The OpenAPI document the app serves (settings do not change it; no I/O happens)."""
    from service.main import create_app
    from service.settings import Settings

    with tempfile.TemporaryDirectory() as tmp:
        app = create_app(
            Settings(data_dir=Path(tmp), seed=False, bootstrap_admin=False, job_workers=0)
        )
        spec: dict[str, Any] = app.openapi()
    return spec


def render(spec: dict[str, Any]) -> str:
    return yaml.safe_dump(spec, sort_keys=False, allow_unicode=True, width=100)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m service.openapi", description=__doc__.splitlines()[0]
    )
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    ap.add_argument("--output", type=Path, default=OPENAPI_PATH)
    args = ap.parse_args(argv)
    text = render(current_spec())
    if args.check:
        same = args.output.is_file() and args.output.read_text(encoding="utf-8") == text
        if not same:
            print(f"{args.output} is out of date: run python -m service.openapi", file=sys.stderr)
        return 0 if same else 1
    args.output.write_text(text, encoding="utf-8")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
