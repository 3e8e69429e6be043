"""Cold start of ``jawqc inspect`` on the 100k-point sample (issue 12; target <= 0.8 s).

Each run is a fresh interpreter: ``python -m service.cli inspect samples/scans/
seed-right-good.ply --class samples/scans/seed-class.json --side right`` with the tree under
test first on ``PYTHONPATH``. Its wall time and its CPU time (user + system, from ``wait4``'s
resource usage of the child) are recorded; so is a bare ``python -c pass`` (the interpreter's
own start) and ``python -X importtime`` of the same command (the sum of every module's own
import time). Trees given with ``--tree`` (e.g. a worktree of the commit before a change) are
measured in the same rounds, interleaved, so they see the same machine. The VM's CPU steal
over the runs (``/proc/stat``, the ``st`` column of ``vmstat``) and the load average are
reported beside the figures: on the shared 2 cores, wall times are upper bounds and the CPU
time is the steadier figure. Byte-code caching is on in the children (the agents' shells set
``PYTHONDONTWRITEBYTECODE=1``, which makes every start compile jawqc's ~100 modules from source,
~0.8 s of CPU that an installed service never pays); the warm-up run writes the caches.

    .venv/bin/python benchmarks/bench_cold_start.py [--tree BEFORE=/path] [--rounds 7] [--write]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _common import host, publish, utc_now

ROOT = Path(__file__).resolve().parents[1]
SECTION = "## Cold start of jawqc inspect (bench_cold_start.py)"
ARGS = [
    "-m",
    "service.cli",
    "inspect",
    "samples/scans/seed-right-good.ply",
    "--class",
    "samples/scans/seed-class.json",
    "--side",
    "right",
]


def _cpu_times() -> tuple[int, int]:
    """(all jiffies, steal jiffies) of the machine so far (/proc/stat's ``cpu`` line)."""
    f = [int(x) for x in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    return sum(f[:8]), f[7]


def _run(tree: Path, argv: list[str], stderr: int | None = None) -> tuple[float, float, bytes]:
    """(wall s, CPU s of the child, its stderr) of ``python argv`` with ``tree`` first."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = str(tree)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, *argv],
        cwd=tree,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE if stderr is None else stderr,
    )
    err = proc.stderr.read() if proc.stderr else b""
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise SystemExit(f"{tree}: exit {proc.returncode}: {err.decode()[-400:]}")
    return wall, usage.ru_utime + usage.ru_stime, err


def _import_sum(tree: Path) -> float:
    """Seconds of ``-X importtime`` (the sum of every module's own time) of the command."""
    _, _, err = _run(tree, ["-X", "importtime", *ARGS])
    own = re.findall(rb"import time:\s+(\d+) \|", err)
    return sum(int(x) for x in own) / 1e6


def _points() -> str:
    sys.path.insert(0, str(ROOT))
    from core.scan.formats import count_points

    return f"{count_points(ROOT / ARGS[3]):,}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", action="append", default=[], metavar="NAME=PATH")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--write", action="store_true", help="update docs/benchmarks.md")
    a = ap.parse_args()
    trees = [(n, Path(p).resolve()) for n, p in (t.split("=", 1) for t in a.tree)]
    trees.append(("this tree", ROOT))
    for _, tree in trees:  # warm-up: byte-compile, page cache
        _run(tree, ARGS)
    load0 = os.getloadavg()
    cpu0 = _cpu_times()
    wall: dict[str, list[float]] = {n: [] for n, _ in trees}
    cpu: dict[str, list[float]] = {n: [] for n, _ in trees}
    imp: dict[str, list[float]] = {n: [] for n, _ in trees}
    bare_w: list[float] = []
    bare_c: list[float] = []
    for _ in range(a.rounds):
        w, c, _ = _run(ROOT, ["-c", "pass"])
        bare_w.append(w)
        bare_c.append(c)
        for name, tree in trees:
            w, c, _ = _run(tree, ARGS)
            wall[name].append(w)
            cpu[name].append(c)
            imp[name].append(_import_sum(tree))
    cpu1 = _cpu_times()
    load1 = os.getloadavg()
    steal = 100.0 * (cpu1[1] - cpu0[1]) / max(1, cpu1[0] - cpu0[0])
    med = statistics.median
    lines = [
        SECTION,
        "",
        f"{utc_now()}, {host()}. `jawqc inspect samples/scans/seed-right-good.ply` ({_points()} "
        f"points, binary PLY; exit 0, verdict pass), each run a fresh interpreter with byte-code "
        f"caches written by a warm-up run, {a.rounds} rounds "
        "with the trees interleaved. CPU = user + system time of the child (wait4). Load "
        f"average {load0[0]:.1f} before and {load1[0]:.1f} after; CPU steal over the runs "
        f"{steal:.0f} % (/proc/stat, vmstat's st). Wall times on the shared 2 cores are upper "
        "bounds; the CPU time is the steadier figure. Target: <= 0.8 s.",
        "",
        "| tree | wall median s | wall min s | CPU median s | CPU min s | imports s (-X importtime, median) |",
        "|---|---|---|---|---|---|",
    ]
    for name, _ in trees:
        lines.append(
            f"| {name} | {med(wall[name]):.2f} | {min(wall[name]):.2f} | {med(cpu[name]):.2f} | "
            f"{min(cpu[name]):.2f} | {med(imp[name]):.2f} |"
        )
    lines.append(
        f"| `python -c pass` | {med(bare_w):.2f} | {min(bare_w):.2f} | {med(bare_c):.2f} | "
        f"{min(bare_c):.2f} | - |"
    )
    return publish(SECTION, lines, a.write)


if __name__ == "__main__":
    raise SystemExit(main())
