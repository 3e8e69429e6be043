"""Regression corpus for work on the mechanics: dump the results of the current tree, compare later.

The corpus: both seeds, 40 scaled/jittered seeds (``tests.support.generators.jitter_seed_design``) and 40
random convex parts with jaws built per MECHANICS.md (``build_jaws_for_part``), all from one
fixed seed (82 designs, about a third admissible, the rest failing in a dozen code sets). For
each design the whole ``to_dict()`` of ``check_admissible`` and of ``tolerance_class`` is kept.
``check`` compares the current tree with a dump: floats within ``--rel`` x max(1, |value|),
everything else exactly; quasi-vertex crossings at one instant may come in either order.

    .venv/bin/python benchmarks/regress_mechanics.py dump  [--baseline PATH]   # before a change
    .venv/bin/python benchmarks/regress_mechanics.py check [--baseline PATH]   # after it

Exit 0 when there is no difference, 1 otherwise (differences are printed). Prints only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def corpus() -> list[tuple[str, str]]:
    """(name, design JSON text) of the 82 designs."""
    from tests.support.generators import build_jaws_for_part, jitter_seed_design, random_convex_part

    out = [
        (f, (ROOT / "samples" / "seed" / f).read_text())
        for f in ("design.json", "design-paper-labels.json")
    ]
    rng = np.random.default_rng(7)
    for k in range(40):
        d = jitter_seed_design(
            rng,
            scale=float(rng.uniform(0.5, 2.0)),
            jitter=float(rng.choice([0.0, 0.5, 2.0, 5.0])),
            inset=float(rng.choice([0.0, 0.05])),
        )
        out.append((f"jitter{k}", json.dumps(d)))
    for k in range(40):
        part = random_convex_part(rng, n=int(rng.integers(5, 14)))
        out.append((f"random{k}", json.dumps(build_jaws_for_part(part, rng))))
    return out


def result(text: str) -> dict[str, Any]:
    """JSON-ready results of Problem (1) and (2) on one design (an exception is a result too)."""
    from core.mechanics.admissibility import check_admissible
    from core.mechanics.design import parse_design
    from core.mechanics.tolerance_class import tolerance_class

    d = parse_design(text)
    out: dict[str, Any] = {"check": check_admissible(d).to_dict()}
    try:
        out["tolerance"] = tolerance_class(d).to_dict()
    except Exception as e:
        out["tolerance"] = {"error": type(e).__name__}
    return json.loads(json.dumps(out, default=str))


def normalise(d: Any) -> Any:
    """Quasi-vertex crossings sorted by (theta to 1e-6 deg, vertex)."""
    if isinstance(d, dict):
        out = {k: normalise(v) for k, v in d.items()}
        if isinstance(out.get("crossings"), list):
            out["crossings"] = sorted(
                out["crossings"], key=lambda c: (round(c["theta_deg"], 6), c["vertex"])
            )
        return out
    if isinstance(d, list):
        return [normalise(x) for x in d]
    return d


def compare(a: Any, b: Any, path: str, rel: float, errs: list[str]) -> None:
    """Append a line to ``errs`` for every difference between a (old) and b (new)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            errs.append(f"{path}: keys differ {sorted(set(a) ^ set(b))}")
            return
        for k in a:
            compare(a[k], b[k], f"{path}/{k}", rel, errs)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            errs.append(f"{path}: length {len(a)} != {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            compare(x, y, f"{path}/{i}", rel, errs)
    elif isinstance(a, float) and isinstance(b, int | float) and not isinstance(b, bool):
        if not abs(a - b) <= rel * max(1.0, abs(a)):
            errs.append(f"{path}: {a!r} != {b!r}")
    elif a != b:
        errs.append(f"{path}: {a!r} != {b!r}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("mode", choices=("dump", "check"))
    ap.add_argument("--baseline", type=Path, default=Path("/tmp/jawqc-mechanics-baseline.json"))
    ap.add_argument("--rel", type=float, default=1e-6)
    args = ap.parse_args(argv)
    res = {}
    for name, text in corpus():
        try:
            res[name] = result(text)
        except Exception as e:
            res[name] = {"exception": f"{type(e).__name__}: {e}"}
    if args.mode == "dump":
        args.baseline.write_text(json.dumps(res, sort_keys=True))
        adm = sum(1 for v in res.values() if v.get("check", {}).get("admissible"))
        print(f"wrote {args.baseline}: {len(res)} designs ({adm} admissible)")
        return 0
    old = json.loads(args.baseline.read_text())
    errs: list[str] = []
    compare(normalise(old), normalise(res), "", args.rel, errs)
    for e in errs[:40]:
        print(e)
    print(f"{len(res)} designs, {len(errs)} differences")
    return 1 if errs else 0


if __name__ == "__main__":
    raise SystemExit(main())
