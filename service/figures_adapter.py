"""Pictures for the API, drawn by service.figures from stored data (cached per revision/id).

Core computes the data dicts (toppling_graph_data, motion snapshots, overlay_data); the
figures package draws them. Classes are immutable, so their SVGs are cached by revision.
"""

from __future__ import annotations

import threading
from typing import Any

from service.jobs.tasks import load_class_doc
from service.problems import ProblemError

__all__ = ["class_figure_svg", "overlay_svg", "toppling_graph_svg"]


_cache: dict[tuple[str, str], bytes] = {}
_lock = threading.Lock()
_render_lock = threading.Lock()  # matplotlib (rc_context) is not thread-safe


def _cached(kind: str, revision: str, build: Any) -> bytes:
    with _lock:
        hit = _cache.get((kind, revision))
    if hit is None:
        with _render_lock:
            hit = build()
        with _lock:
            if len(_cache) > 64:
                _cache.clear()
            _cache[(kind, revision)] = hit
    return hit


def toppling_graph_svg(revision: str, doc: dict[str, Any]) -> bytes:
    return _cached("graph", revision, lambda: _toppling_graph_svg(revision, doc))


def class_figure_svg(revision: str, doc: dict[str, Any]) -> bytes:
    return _cached("class", revision, lambda: _class_figure_svg(revision, doc))


def _toppling_graph_svg(revision: str, doc: dict[str, Any]) -> bytes:
    from core.mechanics.admissibility import toppling_graph_data
    from service.figures import mechanics

    tc = load_class_doc(revision, doc)
    if tc.toppling_vertex is None:
        raise ProblemError(
            409,
            "no-toppling-graph",
            "No toppling graph",
            "the class's J_max has no toppling vertex",
        )
    data = toppling_graph_data(tc.design)
    return _svg_bytes(mechanics.toppling_graph_svg(data))


def _class_figure_svg(revision: str, doc: dict[str, Any]) -> bytes:
    from service.figures import mechanics

    tc = load_class_doc(revision, doc)
    return _svg_bytes(mechanics.class_figure_svg(tc))


def overlay_svg(inspection_id: str, data: dict[str, Any], result: dict[str, Any] | None) -> bytes:
    from service.figures import overlay

    with _render_lock:
        return _svg_bytes(overlay.overlay_svg(data))


def _svg_bytes(svg: str | bytes) -> bytes:
    return svg.encode("utf-8") if isinstance(svg, str) else svg
