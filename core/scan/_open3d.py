"""Open3D's compiled core without its visualisation package (cold start, issue 12).

``import open3d`` runs ``open3d/__init__.py``, which imports ``open3d.visualization`` and with
it plotly, dash, flask and werkzeug: about 1.6 s of a ``jawqc inspect`` cold start on this VM,
for code a headless inspection never calls. Everything core uses (``geometry``, ``utility``,
``io``, ``t.geometry``) lives in the compiled extension ``open3d/pybind*.so``. :func:`open3d_core`
loads that extension by itself, under its own name ``open3d.pybind``, and returns it: its
``geometry``, ``utility``, ``io`` and ``t`` attributes are the very objects ``open3d.geometry``
etc. are (the package's ``__init__`` re-exports them from ``open3d.pybind``). A later
``import open3d`` anywhere in the process finds ``open3d.pybind`` in ``sys.modules`` and reuses
it (one copy of the library, the same classes), so mixing both is safe. When ``open3d`` is
already imported, or the extension cannot be located (another build layout), the full package
is imported and its ``pybind`` returned.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from functools import cache
from pathlib import Path
from types import ModuleType

__all__ = ["open3d_core"]

_NAME = "open3d.pybind"


def _extension() -> Path | None:
    """The path of Open3D's compiled ``pybind`` extension, or None when it is not found."""
    spec = importlib.util.find_spec("open3d")
    if spec is None or not spec.submodule_search_locations:
        return None
    for where in spec.submodule_search_locations:
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            candidate = Path(where) / f"pybind{suffix}"
            if candidate.is_file():
                return candidate
    return None


@cache
def open3d_core() -> ModuleType:
    """Open3D's compiled module (``geometry``, ``utility``, ``io``, ``t``), loaded headless.

    Returns the module ``open3d.pybind``; use it as ``open3d`` (``o3d = open3d_core()``, then ``o3d.geometry.PointCloud``).
    """
    loaded = sys.modules.get(_NAME)
    if loaded is not None:
        return loaded
    so = None if "open3d" in sys.modules else _extension()
    if so is None:
        import open3d

        return open3d.pybind
    os.environ["TCM_ENABLE"] = "1"  # as open3d/__init__.py sets it before loading the library
    loader = importlib.machinery.ExtensionFileLoader(_NAME, os.fspath(so))
    spec = importlib.util.spec_from_file_location(_NAME, so, loader=loader)
    if spec is None:  # pragma: no cover - spec_from_file_location with a loader always gives one
        import open3d

        return open3d.pybind
    module = importlib.util.module_from_spec(spec)
    sys.modules[_NAME] = module
    try:
        loader.exec_module(module)
    except BaseException:
        del sys.modules[_NAME]
        raise
    return module
