"""Pictures drawn from data that ``core`` returns (presentation only; matplotlib, no pyplot).

``service.figures.mechanics``: the toppling graph (paper Fig. 5), the tolerance class over the
part at theta_f (Figs. 1/8) and the motion of the part through the jaws (Fig. 6). Other modules
(e.g. ``overlay``) draw the inspection pictures. Every function returns SVG text; PNG bytes come
from the Agg canvas on request.
"""

from __future__ import annotations

__all__: list[str] = []
