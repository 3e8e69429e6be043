"""jawqc core: mechanics of trapezoidal-module gripper jaws and scan inspection.

A small typed scientific library (numpy/scipy/shapely/open3d only). It never
imports ``service``. Open3D is imported lazily by the scan modules.
"""

from __future__ import annotations

from core.errors import JawqcError
from core.tolerances import DEFAULT_TOL, Tolerances

__all__ = ["DEFAULT_TOL", "JawqcError", "Tolerances"]
