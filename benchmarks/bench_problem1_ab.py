"""Problem (1) on the seed, this tree against another checkout, in the same conditions.

Alternates fresh child processes of ``--before`` (a checkout, e.g. a detached worktree of the
commit before a change) and of this tree; each times ``check_admissible(seed)`` and the
trajectory stage alone (its arguments captured from one check) as the minimum over ``--calls``
calls (the minimum is the figure least disturbed by other processes on shared cores), and
records the load average and the CPU steal share (vmstat) beside each pair. Writes the section
"bench_problem1_ab" of docs/benchmarks.md.

    .venv/bin/python benchmarks/bench_problem1_ab.py --before /tmp/old-checkout [--rounds 2]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

from _common import machine, utc_now, write_section

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, time
from core.mechanics.design import parse_design
import core.mechanics.admissibility as adm
d = parse_design(open("samples/seed/design.json").read())
cap = {}
real = adm.trajectory_clearances
def spy(*a, **k):
    cap["a"] = (a, k)
    return real(*a, **k)
adm.trajectory_clearances = spy
adm.check_admissible(d)
adm.trajectory_clearances = real
a, k = cap["a"]
def best(f, n):
    out = 1e9
    for _ in range(n):
        t0 = time.perf_counter(); f(); out = min(out, time.perf_counter() - t0)
    return out * 1e3
print(json.dumps({"traj": best(lambda: real(*a, **k), N), "check": best(lambda: adm.check_admissible(d), N)}))
"""


def steal() -> str:
    try:
        out = subprocess.run(["vmstat", "1", "3"], capture_output=True, text=True).stdout
    except OSError:
        return "n/a"
    lines = out.splitlines()
    head = lines[1].split()
    rows = [ln.split() for ln in lines[3:]]
    return "/".join(r[head.index("st")] for r in rows)


def run(tree: Path, calls: int) -> dict[str, float]:
    import json

    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run(
        [sys.executable, "-c", _CHILD.replace("N)", f"{calls})")],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    res: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", type=Path, required=True)
    ap.add_argument("--label", default="before")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--calls", type=int, default=1500)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    rows = []
    for k in range(args.rounds):
        for name, tree in ((args.label, args.before), ("this tree", ROOT)):
            la = os.getloadavg()[0]
            st = steal()
            r = run(tree, args.calls)
            rows.append((k + 1, name, r["check"], r["traj"], la, st))
            print(rows[-1], flush=True)
    lines = [
        "## Problem (1) on the seed, before / after (bench_problem1_ab.py)",
        "",
        f"Measured {utc_now()} on {machine()}.",
        "",
        f"Method: `benchmarks/bench_problem1_ab.py --before <{args.label}> --rounds {args.rounds} "
        f"--calls {args.calls}`: fresh processes of both checkouts alternately; minimum over "
        f"{args.calls} calls in process after one warm-up check (ms). Load average (1 min) and "
        "vmstat `st` (CPU steal %, three 1-s samples) taken just before each process: under "
        "this load the figures are upper bounds, and only pairs taken together compare.",
        "",
        "| round | tree | check_admissible(seed) min ms | trajectory stage min ms | load | steal % |",
        "|---|---|---|---|---|---|",
        *[f"| {k} | {n} | {c:.3f} | {t:.3f} | {la:.1f} | {st} |" for k, n, c, t, la, st in rows],
    ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section(ROOT / "docs" / "benchmarks.md", "bench_problem1_ab", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
