"""Array aliases and literal types shared by core modules (shapes in the names), and the
read-only float64 array constructor their immutable results use."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "AlignmentMode",
    "AlignmentUsed",
    "Array",
    "Points2D",
    "Points3D",
    "Side",
    "Vec2",
    "readonly",
]

Array = NDArray[np.float64]
#: (n, 2) float64, mm, in the frame named by the variable.
Points2D = NDArray[np.float64]
#: (n, 3) float64, mm.
Points3D = NDArray[np.float64]
#: (2,) float64, mm.
Vec2 = NDArray[np.float64]
#: jaw side: "right" = R (toppling jaw, +x), "left" = L (pushing jaw, -x).
Side = Literal["right", "left"]
#: how a scan is to be put into the W frame (``core.scan.pipeline.InspectOptions.alignment``):
#: the datum frame D1|D2|D3 with its fallbacks (default), a best fit on the non-functional
#: faces, or the station's fixture frame (DESIGN.md §5.3; core.scan.alignment).
AlignmentMode = Literal["datum", "best-fit", "fixture"]
#: how it was put there (the result's ``alignment``): both datum faces, a datum replaced by
#: its simulator (the surface plate it rests on), the fixture frame, or the best fit.
AlignmentUsed = Literal["datum", "datum+simulator", "fixture", "best-fit"]


def readonly(a: Any, *, copy: bool = True) -> Array:
    """float64 array of ``a`` with writing disabled (fields of frozen result objects).

    ``copy=True`` always copies (the caller's array stays writable and unshared);
    ``copy=False`` reuses ``a``'s memory when it is already contiguous float64.
    """
    out = np.array(a, dtype=np.float64) if copy else np.ascontiguousarray(a, dtype=np.float64)
    out.setflags(write=False)
    return out
