"""Block-wise parsers of a scan's point block (issue 12: memory-bounded reading).

Both fill one preallocated (n, 3) float64 array, the only allocation that grows with the file;
everything else is one block (:data:`BLOCK_BYTES` of the file) at a time. Peak memory for n
points is therefore the 24 n bytes of the result plus a constant (measured in
benchmarks/bench_readers.py, docs/benchmarks.md "Reading large scans").

* :func:`binary_xyz`: fixed-size binary records (PLY's vertex element with any extra
  properties: normals, colour, intensity, ...), read with ``numpy.fromfile`` from an open file
  record block by record block, the x, y, z fields converted into the result. (Not a memory
  map: a file truncated while mapped would end the process with SIGBUS; a short read here is a
  reasoned error.)
* :func:`ascii_xyz`: whitespace-separated numbers, ``k`` per record (ASCII PLY's vertex
  element); each block is cut after its last white space so no number is split, parsed by
  ``numpy.fromstring`` (C, no per-line Python objects), and the x, y, z columns of its complete
  records copied into the result. Records are tokens, not lines, as PLY readers read them.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from core.errors import ScanFormatError
from core.typed import Array

__all__ = ["BLOCK_BYTES", "ascii_xyz", "binary_xyz"]

#: bytes of the file handled at a time
BLOCK_BYTES = 1 << 22
_WHITE = b" \t\n\r\x0b\x0c"
_MAX_TOKEN = 1 << 16  # a "number" longer than this is not one


def _fail(name: str, exc: OSError) -> ScanFormatError:
    return ScanFormatError(f"{name}: cannot read the file ({exc.strerror or exc})")


def binary_xyz(
    path: Path, name: str, offset: int, dtype: np.dtype[np.void], n: int, what: str
) -> Array:
    """(n, 3) float64 of the ``x``, ``y``, ``z`` fields of ``n`` records of ``dtype`` at
    ``offset``; ScanFormatError naming ``what`` (e.g. "PLY") when the file ends early."""
    out = np.empty((n, 3), dtype=np.float64)
    per = max(1, BLOCK_BYTES // max(1, dtype.itemsize))
    done = 0
    try:
        with open(path, "rb") as fh:
            fh.seek(offset)
            while done < n:
                rec = np.fromfile(fh, dtype=dtype, count=min(per, n - done))
                for j, axis in enumerate("xyz"):
                    out[done : done + len(rec), j] = rec[axis]
                done += len(rec)
                if len(rec) == 0:
                    break
    except OSError as exc:
        raise _fail(name, exc) from None
    if done < n:
        raise ScanFormatError(f"{name}: truncated {what}: {done} of {n} vertices")
    return out


def _numbers(text: bytes, name: str, first: int, what: str) -> Array:
    """The numbers of ``text`` (whitespace separated); ScanFormatError naming the first bad
    token and the record (``first`` = 0-based record of the text's start) it is in."""
    if not text or text.isspace():  # (numpy parses white space alone as [-1.0])
        return np.zeros(0, dtype=np.float64)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return np.fromstring(text.decode("ascii"), dtype=np.float64, sep=" ")
    except (ValueError, UnicodeDecodeError, DeprecationWarning):
        pass
    for i, tok in enumerate(text.split()):
        try:
            float(tok)
        except ValueError:
            shown = tok[:20].decode("ascii", "replace")
            raise ScanFormatError(
                f"{name}: malformed {what} data: {shown!r} is not a number (value {i + 1} "
                f"from vertex {first + 1})"
            ) from None
    raise ScanFormatError(f"{name}: malformed {what} data near vertex {first + 1}")


def ascii_xyz(
    path: Path, name: str, offset: int, n: int, k: int, cols: tuple[int, int, int], what: str
) -> Array:
    """(n, 3) float64 of the columns ``cols`` of ``n`` records of ``k`` numbers from ``offset``.

    Raises ScanFormatError when the file ends before ``n`` complete records (truncated: how
    many were read and how many values the last one has) or a token is not a number.
    """
    out = np.empty((n, 3), dtype=np.float64)
    sel = list(cols)
    filled = 0
    pending = np.zeros(0, dtype=np.float64)  # values of a record split across blocks
    carry = b""
    try:
        with open(path, "rb") as fh:
            fh.seek(offset)
            while filled < n:
                block = fh.read(BLOCK_BYTES)
                buf = carry + block
                if block:
                    cut = max(buf.rfind(c) for c in _WHITE)
                    if cut < 0:  # no white space yet: one long token
                        carry = buf
                        if len(carry) > _MAX_TOKEN:
                            raise ScanFormatError(f"{name}: malformed {what} data (no separators)")
                        continue
                    text, carry = buf[:cut], buf[cut:]
                else:
                    text, carry = buf, b""
                vals = _numbers(text, name, filled, what)
                if len(pending):
                    vals = np.concatenate([pending, vals])
                m = min(len(vals) // k, n - filled)
                if m:
                    out[filled : filled + m] = vals[: m * k].reshape(m, k)[:, sel]
                filled += m
                pending = vals[m * k :] if filled < n else pending[:0]
                if not block:
                    break
    except OSError as exc:
        raise _fail(name, exc) from None
    if filled < n:
        part = f"; the last has {len(pending)} of {k} values" if len(pending) else ""
        raise ScanFormatError(f"{name}: truncated {what}: {filled} of {n} vertices{part}")
    return out
