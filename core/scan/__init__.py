"""Scan metrology: from a point cloud of a machined jaw to PASS / FAIL / INCONCLUSIVE.

Modules, in pipeline order (DESIGN.md §5):

- ``formats``: the scan-format registry and the readers and writers (step 1);
- ``cloud``: voxel cloud, outlier removal, normals: the Open3D adapter (step 2);
- ``nominal``: the nominal jaw of one side from a tolerance class;
- ``registration``: extrusion axis, 2D profile match, datum frame (step 3);
- ``fitting``: deterministic line/plane fits, a fit or a reasoned failure (step 4);
- ``measurement``: faces and measured vertices of an aligned scan (steps 4-5);
- ``uncertainty``: standard and expanded uncertainties (step 5);
- ``judgement``: characteristics and decisions, ISO 14253-1 (DESIGN.md §4);
- ``pipeline``: ``inspect_scan``, the single entry for the CLI and the jobs;
- ``synth``: synthetic scans with a known truth (``jawqc sample``).

It uses ``core.mechanics`` (the class, Problem (1) on the measured jaw), never the reverse.
Open3D is imported lazily, inside the functions that need it.
"""

from __future__ import annotations

__all__: list[str] = []
