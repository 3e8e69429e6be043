"""Problem (1) on large parts (issue 10 item 6): colliding and admissible designs, n = 5 ... 500.

* The issue's case: ``build_jaws_for_part(random_convex_part(6, n=300, shape="dome"), 6,
  modules=60)`` (contacts identified; collides on jaw R at 3.55 deg after ~6,000 events):
  ``check_admissible`` and ``to_dict()`` (the quasi-vertex diagnostic is computed there), wall and
  CPU time, and the peak RSS (VmHWM) of a fresh process that imports, parses and checks it, with
  its RSS before the check. Targets: <= 0.5 s and <= 200 MB.
* Colliding designs: for each n the first seeds whose dome part with n // 5 modules per jaw
  (contacts identified) reaches the trajectory stage and fails TRAJ_COLLISION.
* Admissible designs: a small design the check admits (a random convex part with 1-3 modules per
  jaw, seeds scanned) whose free edges (neither the base e1 nor an edge carrying a segment) are
  refined into arcs bulging outward by 1e-3 of the edge length until the part has n vertices;
  kept only if the refined design is admissible too.
* Growth exponent: least-squares slope of log t against log n over the table.

Every figure is the minimum (and median) over ``--repeat`` calls in process after a warm-up
call. The load average and the CPU steal share (vmstat ``st``, sampled over the run) are written
beside the figures: the VM's cores are shared, so figures measured under load are upper bounds.

    .venv/bin/python benchmarks/bench_trajectory.py [--repeat 5] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from _common import machine, utc_now, write_section

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from core.mechanics.admissibility import check_admissible  # noqa: E402
from core.mechanics.design import parse_design  # noqa: E402
from tests.reference.corpus import refined_design as refined  # noqa: E402
from tests.support.generators import build_jaws_for_part, random_convex_part  # noqa: E402

NS = (5, 10, 20, 50, 100, 200, 300, 500)
ISSUE_CASE = "build_jaws_for_part(random_convex_part(6, n=300, shape='dome'), 6, modules=60)"

_CHILD = """
import json, resource, sys, time
sys.path.insert(0, {root!r})
from core.mechanics.admissibility import check_admissible
from core.mechanics.design import parse_design
from tests.support.generators import build_jaws_for_part, random_convex_part

def rss(key):
    for line in open("/proc/self/status"):
        if line.startswith(key):
            return int(line.split()[1]) / 1024.0
    return float("nan")

d = parse_design(build_jaws_for_part(random_convex_part(6, n=300, shape="dome"), 6, modules=60))
before = rss("VmRSS:")
w0, c0 = time.perf_counter(), time.process_time()
tree = check_admissible(d).to_dict()
w1, c1 = time.perf_counter(), time.process_time()
print(json.dumps({{"rss_before": before, "hwm": rss("VmHWM:"), "wall": w1 - w0, "cpu": c1 - c0,
                  "failures": tree["failures"]}}))
"""


class Steal:
    """vmstat sampled in the background: steal and idle shares (%) over the run."""

    def __init__(self) -> None:
        try:
            self.proc: subprocess.Popen[str] | None = subprocess.Popen(
                ["vmstat", "-n", "1"], stdout=subprocess.PIPE, text=True
            )
        except OSError:
            self.proc = None

    def stop(self) -> tuple[float, float, float]:
        """(median steal %, max steal %, median idle %) of the samples (NaN without vmstat)."""
        if self.proc is None:
            return math.nan, math.nan, math.nan
        self.proc.terminate()
        out, _ = self.proc.communicate()
        lines = out.splitlines()
        head = lines[1].split() if len(lines) > 1 else []
        rows = [ln.split() for ln in lines[2:] if ln.split() and ln.split()[0].isdigit()]
        rows = rows[1:]  # the first line averages since boot
        if not rows or "st" not in head or "id" not in head:
            return math.nan, math.nan, math.nan
        st = [float(r[head.index("st")]) for r in rows]
        idle = [float(r[head.index("id")]) for r in rows]
        return statistics.median(st), max(st), statistics.median(idle)


def conditions(steal: Steal) -> str:
    st_med, st_max, idle = steal.stop()
    la = os.getloadavg()
    return (
        f"load average {la[0]:.1f} / {la[1]:.1f} / {la[2]:.1f}, CPU steal median {st_med:.0f} % "
        f"(max {st_max:.0f} %), idle {idle:.0f} %"
    )


def timed(fn: Any, repeat: int) -> tuple[float, float, float]:
    """(min wall, median wall, min CPU) seconds of ``repeat`` calls after one warm-up call."""
    fn()
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return min(walls), statistics.median(walls), min(cpus)


def colliding(n: int, want: int = 2, max_seeds: int = 30) -> list[tuple[str, dict[str, Any]]]:
    out = []
    for s in range(max_seeds):
        try:
            doc = build_jaws_for_part(
                random_convex_part(s, n=n, shape="dome"), s, modules=max(1, n // 5)
            )
        except Exception:  # GeometryError: no usable chain for this part
            continue
        r = check_admissible(parse_design(doc))
        if r.trajectory is not None and "TRAJ_COLLISION" in r.failures:
            out.append((f"dome seed {s}", doc))
            if len(out) == want:
                break
    return out


def admissible_base(max_seeds: int = 400) -> list[tuple[str, dict[str, Any]]]:
    """Small admissible designs with free edges (random parts, seeds scanned)."""
    out = []
    for s in range(max_seeds):
        try:
            doc = build_jaws_for_part(random_convex_part(s, n=8), s)
        except Exception:
            continue
        if check_admissible(parse_design(doc)).admissible and refined(doc, 40) is not None:
            d40 = refined(doc, 40)
            if d40 is not None and check_admissible(parse_design(d40)).admissible:
                out.append((f"random seed {s}", doc))
                if len(out) == 2:
                    break
    return out


def fit(ns: list[int], ts: list[float]) -> float:
    if len(ns) < 2:
        return math.nan
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    steal = Steal()
    # ---- the issue's case, in process
    doc = build_jaws_for_part(random_convex_part(6, n=300, shape="dome"), 6, modules=60)
    d = parse_design(doc)
    res = check_admissible(d)
    tr = res.to_dict()["trajectory"]
    chk = timed(lambda: check_admissible(d), args.repeat)
    full = timed(lambda: check_admissible(d).to_dict(), args.repeat)
    events = res.trajectory.right.events if res.trajectory is not None else 0
    # ---- memory in a fresh process
    child = subprocess.run(
        [sys.executable, "-c", _CHILD.format(root=str(ROOT))],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
    )
    mem = json.loads(child.stdout.strip().splitlines()[-1])
    cond_issue = conditions(steal)
    # ---- tables
    steal = Steal()
    rows_c: list[tuple[int, str, int, str, float, float, float]] = []
    for n in NS:
        for name, dc in colliding(n):
            dd = parse_design(dc)
            r = check_admissible(dd)
            ev = (
                sum(j.events for j in (r.trajectory.right, r.trajectory.left))
                if r.trajectory
                else 0
            )
            t = timed(lambda dd=dd: check_admissible(dd).to_dict(), args.repeat)
            fail = r.trajectory.fail_theta_deg if r.trajectory else None
            rows_c.append((n, name, ev, f"{fail:.2f}" if fail is not None else "-", *t))
            print("colliding", n, name, ev, t, flush=True)
    cond_c = conditions(steal)
    steal = Steal()
    rows_a: list[tuple[int, str, int, float, float, float]] = []
    bases = admissible_base()
    seed_doc = json.loads((ROOT / "samples" / "seed" / "design.json").read_text())
    for n in NS:
        cands = [(nm, refined(base, n)) for nm, base in bases]
        if n == len(seed_doc["part"]["vertices"]):
            cands.append(("seed (samples/seed/design.json)", seed_doc))
        for name, dn in cands:
            if dn is None:
                continue
            dd = parse_design(dn)
            r = check_admissible(dd)
            if not r.admissible:
                print("refined design not admissible", n, name, r.failures, flush=True)
                continue
            ev = (
                sum(j.events for j in (r.trajectory.right, r.trajectory.left))
                if r.trajectory
                else 0
            )
            t = timed(lambda dd=dd: check_admissible(dd).to_dict(), args.repeat)
            rows_a.append((n, name, ev, *t))
            print("admissible", n, name, ev, t, flush=True)
    cond_a = conditions(steal)

    def exp_of(rows: list[Any], col: int) -> float:
        per_n: dict[int, list[float]] = {}
        for row in rows:
            per_n.setdefault(row[0], []).append(row[col])
        ns = sorted(per_n)
        return fit(ns, [statistics.median(per_n[k]) for k in ns])

    ok_t = chk[0] <= 0.5 and full[0] <= 0.5
    ok_m = mem["hwm"] <= 200.0
    lines = [
        "## Trajectory on large parts (bench_trajectory.py)",
        "",
        f"Measured {utc_now()} on {machine()}.",
        "",
        f"Issue 10 item 6 case `{ISSUE_CASE}`: {', '.join(res.failures)}; jaw R collides from "
        f"{tr['fail_theta_deg']:.3f} deg (first interval {tr['intervals']['right']}, blocking "
        f"{tr['blocking']['right']}), {events} events on jaw R. Conditions: {cond_issue}.",
        "",
        "| quantity | min | median | CPU (min) | target |",
        "|---|---|---|---|---|",
        f"| check_admissible (s) | {chk[0]:.3f} | {chk[1]:.3f} | {chk[2]:.3f} | ≤ 0.5 s |",
        f"| check_admissible + to_dict() with the quasi-vertex diagnostic (s) | {full[0]:.3f} | "
        f"{full[1]:.3f} | {full[2]:.3f} | ≤ 0.5 s |",
        f"| peak RSS of a fresh process: imports + parse + check + to_dict (MB) | "
        f"{mem['hwm']:.0f} | | | ≤ 200 MB |",
        f"| RSS before the check (imports + parsed design, MB) | {mem['rss_before']:.0f} | | | |",
        f"| the check in that process: wall / CPU (s) | {mem['wall']:.3f} | | {mem['cpu']:.3f} | |",
        "",
        f"Targets: time {'met' if ok_t else 'not met'}, memory {'met' if ok_m else 'not met'} "
        "(the time figures are upper bounds at this load). Before the change (same VM, "
        "2026-12-21 21:19 UTC, load average 0.8 rising to 7, steal 12-22 %): 270.7 s and "
        "1,064 MB peak RSS for check_admissible alone (the issue measured ~50 s on an idle VM); "
        "to_dict() then took another ~100 s (quasi-vertex diagnostic, profiled at load 10).",
        "",
        f"Colliding designs (dome parts, n // 5 modules per jaw, contacts identified; check + "
        f"to_dict). Conditions: {cond_c}.",
        "",
        "| n | design | events (both jaws) | fail θ (deg) | min s | median s | CPU min s |",
        "|---|---|---|---|---|---|---|",
        *[
            f"| {n} | {nm} | {ev} | {fl} | {a:.4f} | {b:.4f} | {c:.4f} |"
            for n, nm, ev, fl, a, b, c in rows_c
        ],
        "",
        f"Fitted growth exponent (log t vs log n, median of the minima per n): "
        f"{exp_of(rows_c, 4):.2f} (wall), {exp_of(rows_c, 6):.2f} (CPU).",
        "",
        "Admissible designs (a small admissible random design whose free edges are refined into "
        "outward arcs of sagitta 1e-3 of the edge length up to n vertices, kept where the check "
        f"still admits it; check + to_dict). Conditions: {cond_a}.",
        "",
        "| n | base design | events (both jaws) | min s | median s | CPU min s |",
        "|---|---|---|---|---|---|",
        *[f"| {n} | {nm} | {ev} | {a:.4f} | {b:.4f} | {c:.4f} |" for n, nm, ev, a, b, c in rows_a],
        "",
        f"Fitted growth exponent: {exp_of(rows_a, 3):.2f} (wall), {exp_of(rows_a, 5):.2f} (CPU).",
    ]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section(ROOT / "docs" / "benchmarks.md", "bench_trajectory", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
