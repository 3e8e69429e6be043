"""Where Problem (1) spends its time *inside* one check (not stage by stage in isolation).

Each stage function that ``core.mechanics.admissibility.check_admissible`` calls is wrapped with a timer,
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

STAGE_LABELS = {
    "validate_design": "validation §1 (steps 1-6, snapping, plates)",
    "resolve_contacts": "contacts §2.5 + §1.7 (identification, uniqueness)",
    "contact_kinematics": "kinematics §2-§3 (regimes, switches)",
    "toppling_check": "toppling §5-§6 (grid 64/regime, friction corners, m_jam)",
    "pushing_check": "pushing §7",
    "initiation_check": "initiation §5.5",
    "trajectory_clearances": "trajectory §8 (both jaws in one sweep)",
    "_final": "form closure + EPS_FINAL §9",
    "_length": "segment lengths §1",
}
STAGES = tuple(STAGE_LABELS)


def breakdown(
    design: Any, repeat: int, warmup: int = 20
) -> tuple[dict[str, list[float]], list[float]]:
    """Per-check seconds of every stage in ``STAGES`` and of the whole check, ``repeat`` runs
    after ``warmup`` warm-up runs. The stage functions of ``core.mechanics.admissibility`` are wrapped with a timer
    for the duration of the call and restored afterwards."""
    import core.mechanics.admissibility as adm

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

    saved = {name: getattr(adm, name) for name in STAGES if hasattr(adm, name)}
    total: list[float] = []
    try:
        for name, fn in saved.items():
            setattr(adm, name, timed(name, fn))
        for k in range(repeat + warmup):
            spent.clear()
            t0 = time.perf_counter()
            adm.check_admissible(design)
            dt = time.perf_counter() - t0
            if k >= warmup:
                total.append(dt)
                for name in saved:
                    per_check[name].append(spent.get(name, 0.0))
    finally:
        for name, fn in saved.items():
            setattr(adm, name, fn)
    return dict(per_check), total


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=400)
    ap.add_argument("--design", type=Path, default=ROOT / "samples" / "seed" / "design.json")
    args = ap.parse_args(argv)

    from core.mechanics.design import parse_design

    design = parse_design(args.design.read_text())
    per_check, total = breakdown(design, args.repeat)
    print(f"{'stage (inside the check)':28s} median ms")
    acc = 0.0
    for name, xs in per_check.items():
        m = statistics.median(xs) * 1e3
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
