"""Where Problem (1) spends its time *inside* one check (not stage by stage in isolation).

Each stage function that ``core.admissibility.check_admissible`` calls is wrapped with a timer,
the whole check runs ``--repeat`` times on the seed, and the median per-check time of every
stage is printed with the median and min of the whole check. Stages timed alone in a loop look
faster than they are inside the check (warm caches); this is the breakdown that adds up.

    .venv/bin/python benchmarks/profile_problem1.py [--repeat N] [--design PATH]

Prints only (the figures of record are written by bench_problem1.py).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STAGES = (
    "validate_design",
    "resolve_contacts",
    "contact_kinematics",
    "toppling_check",
    "pushing_check",
    "initiation_check",
    "trajectory_clearances",
    "_final",
    "_length",
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=400)
    ap.add_argument("--design", type=Path, default=ROOT / "samples" / "seed" / "design.json")
    args = ap.parse_args(argv)

    import core.admissibility as adm
    from core.design import parse_design

    design = parse_design(args.design.read_text())
    spent: dict[str, float] = defaultdict(float)
    per_check: dict[str, list[float]] = defaultdict(list)

    def timed(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*a: Any, **k: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent[name] += time.perf_counter() - t0

        return wrapper

    for name in STAGES:
        if hasattr(adm, name):
            setattr(adm, name, timed(name, getattr(adm, name)))
    total: list[float] = []
    for k in range(args.repeat + 20):
        spent.clear()
        t0 = time.perf_counter()
        adm.check_admissible(design)
        dt = time.perf_counter() - t0
        if k >= 20:
            total.append(dt)
            for name in STAGES:
                per_check[name].append(spent.get(name, 0.0))
    print(f"{'stage (inside the check)':28s} median ms")
    acc = 0.0
    for name in STAGES:
        m = statistics.median(per_check[name]) * 1e3
        acc += m
        print(f"  {name:26s} {m:8.3f}")
    print(f"  {'sum of stages':26s} {acc:8.3f}")
    print(
        f"whole check: median {statistics.median(total) * 1e3:.3f} ms, "
        f"min {min(total) * 1e3:.3f} ms ({args.repeat} runs)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
