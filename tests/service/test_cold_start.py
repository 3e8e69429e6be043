"""Import hygiene of the inspect path (issue 12, cold start of ``jawqc inspect``).

Each check runs in a fresh interpreter and looks at its ``sys.modules``: what one test
imported cannot hide what another path imports. The expensive packages that a headless
inspection never needs (Open3D's visualisation with plotly/dash/flask, matplotlib,
scipy.optimize) must not be imported by ``jawqc inspect`` on a point scan, nor by importing
the pipeline. (The time itself is a benchmark: benchmarks/bench_cold_start.py.)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "samples" / "scans" / "seed-right-good.ply"
CLASS = ROOT / "samples" / "scans" / "seed-class.json"

#: packages a headless ``jawqc inspect`` must never import
HEAVY = (
    "open3d.visualization",
    "plotly",
    "dash",
    "flask",
    "matplotlib",
    "scipy.optimize",
    "sklearn",
    "pandas",
)


def _modules_after(code: str) -> tuple[set[str], str]:
    """Run ``code`` in a fresh interpreter; its loaded module names and its stdout."""
    probe = (
        f"import json, sys\n{code}\nsys.stdout.write('\\n@@' + json.dumps(sorted(sys.modules)))\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), *sys.path])}
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=300,
        check=True,
    ).stdout
    body, _, mods = out.rpartition("\n@@")
    return set(json.loads(mods)), body


def _heavy(mods: set[str]) -> list[str]:
    return sorted(m for m in mods if any(m == h or m.startswith(h + ".") for h in HEAVY))


def test_importing_the_pipeline_and_the_inspect_command_loads_no_heavy_package() -> None:
    mods, _ = _modules_after(
        "import core.scan.pipeline, core.scan.formats, core.mechanics.tolerance_class\n"
        "import service.cli, service.commands.inspect"
    )
    assert _heavy(mods) == []
    assert "open3d" not in mods  # Open3D is loaded where it is used, not at import


def test_jawqc_inspect_of_the_sample_loads_no_heavy_package_and_judges_it() -> None:
    mods, out = _modules_after(
        "from service.cli import main\n"
        f"code = main(['inspect', {str(SAMPLE)!r}, '--class', {str(CLASS)!r}, '--side', 'right'])\n"
        "assert code == 0, code"
    )
    assert _heavy(mods) == []
    assert "open3d.pybind" in mods  # the fit ran on Open3D's compiled core
    assert json.loads(out)["verdict"] == "pass"


def test_the_headless_core_and_a_later_full_open3d_import_share_one_library() -> None:
    _, out = _modules_after(
        "import numpy as np\n"
        "from core.scan._open3d import open3d_core\n"
        "core = open3d_core()\n"
        "pc = core.geometry.PointCloud(core.utility.Vector3dVector(np.eye(3)))\n"
        "assert 'open3d.visualization' not in sys.modules\n"
        "import open3d\n"
        "print(open3d.pybind is core, open3d.geometry.PointCloud is core.geometry.PointCloud,\n"
        "      len(open3d.geometry.PointCloud(pc).points))"
    )
    assert out.split() == ["True", "True", "3"]
