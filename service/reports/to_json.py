"""JSON documents: an admissibility check, an inspection, a tolerance class.

Each function returns the document as text ending with a newline, exactly as the ``jawqc``
commands print or write it (``--format json``, the class file of ``jawqc tolerance -o``).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from core.mechanics.tolerance_class import ToleranceClass

__all__ = ["check_json", "class_document", "class_file_json", "class_json", "inspection_json"]


def check_json(result: dict[str, Any]) -> str:
    """The Problem (1) tree (``AdmissibilityResult.to_dict()``); non-finite numbers refused."""
    return json.dumps(result, indent=2, allow_nan=False) + "\n"


def inspection_json(doc: dict[str, Any]) -> str:
    """An inspection result (``InspectionResult.to_dict()``), keys in the pipeline's order."""
    return json.dumps(doc, indent=2) + "\n"


def class_document(tclass: ToleranceClass) -> dict[str, Any]:
    """The class file's content plus the J_max diagnostics tree under ``check``."""
    out = tclass.to_dict()
    out["check"] = tclass.check.to_dict()
    return out


def class_json(tclass: ToleranceClass) -> str:
    """:func:`class_document` with sorted keys (``jawqc tolerance --format json``)."""
    return json.dumps(class_document(tclass), indent=2, sort_keys=True) + "\n"


def class_file_json(tclass: ToleranceClass) -> str:
    """The tolerance-class file (``ToleranceClass.to_dict()``, sorted keys) that ``jawqc
    inspect --class`` and ``ToleranceClass.from_dict`` read."""
    return json.dumps(tclass.to_dict(), indent=2, sort_keys=True) + "\n"
