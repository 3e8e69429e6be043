"""Array aliases and literal types shared by core modules (shapes in the names)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["Array", "Points2D", "Points3D", "Side", "Vec2"]

Array = NDArray[np.float64]
#: (n, 2) float64, mm, in the frame named by the variable.
Points2D = NDArray[np.float64]
#: (n, 3) float64, mm.
Points3D = NDArray[np.float64]
#: (2,) float64, mm.
Vec2 = NDArray[np.float64]
#: jaw side: "right" = R (toppling jaw, +x), "left" = L (pushing jaw, -x).
Side = Literal["right", "left"]
