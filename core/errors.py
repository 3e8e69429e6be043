"""The jawqc error tree. Every error raised by ``core`` derives from JawqcError.

::

    JawqcError
    ├── DesignError            malformed design / class JSON (not JSON, unknown key,
    │   │                      wrong type, non-finite number); CLI exit 2, API 422
    │   └── ClassFileError     a tolerance-class file that is malformed or whose
    │                          revision hash does not match its content
    ├── GeometryError          a computation met geometry it cannot handle
    ├── ScanError              a scan that cannot be used at all
    │   ├── ScanFormatError    unreadable, truncated, empty or unknown format
    │   ├── ScanValueError     NaN / inf coordinates
    │   ├── InsufficientPointsError  too few points
    │   ├── ScanUnitsError     extents fit metres (or inches), not millimetres
    │   ├── ScanExtentError    extents cannot be this jaw
    │   └── ScanSideError      the scan shows the other jaw side
    ├── AlignmentError         the scan could not be aligned to the nominal jaw
    └── FitError               a fit failed where a value was required

Validation *codes* of MECHANICS.md §1 (INPUT_PART, ...) are not errors: they are
completed computations whose result is ``admissible: false``.
No HTTP status lives here; ``service/problems.py`` maps each class to one.
"""

from __future__ import annotations

__all__ = [
    "AlignmentError",
    "ClassFileError",
    "DesignError",
    "FitError",
    "GeometryError",
    "InsufficientPointsError",
    "JawqcError",
    "ScanError",
    "ScanExtentError",
    "ScanFormatError",
    "ScanSideError",
    "ScanUnitsError",
    "ScanValueError",
]


class JawqcError(Exception):
    """Root of all jawqc errors. ``str(err)`` is a one-line message for a user."""


class DesignError(JawqcError, ValueError):
    """A design document is malformed. ``path`` names the offending field (JSON pointer)."""

    def __init__(self, message: str, path: str = "") -> None:
        super().__init__(f"{path}: {message}" if path else message)
        self.path = path
        self.detail = message


class ClassFileError(DesignError):
    """A tolerance-class document is malformed or its revision hash does not match."""


class GeometryError(JawqcError, ValueError):
    """Geometry a computation cannot handle (degenerate input past validation)."""


class ScanError(JawqcError):
    """A scan that cannot be read or used at all."""


class ScanFormatError(ScanError):
    """Unreadable, truncated or empty file, or an unknown format."""


class ScanValueError(ScanError):
    """Non-finite (NaN/inf) coordinates."""


class InsufficientPointsError(ScanError):
    """Fewer points than the pipeline needs."""


class ScanUnitsError(ScanError):
    """Extents match the jaw in another unit (metres, inches): say which."""


class ScanExtentError(ScanError):
    """Extents that cannot be this jaw in any unit."""


class ScanSideError(ScanError):
    """The scan shows the other jaw side than the one requested."""


class AlignmentError(JawqcError):
    """The scan could not be aligned to the nominal jaw."""


class FitError(JawqcError):
    """A fit failed where a value was required (otherwise fits return FailedFit)."""
