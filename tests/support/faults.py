"""Real storage faults for the fault tests: a full file system, a read-only directory or file.

As root (the CI runs ``./dev.sh test`` as root) the faults are made by the kernel: a small
``tmpfs`` mounted by the test and filled, and read-only bind mounts (root ignores file modes,
never ``EROFS``). Without root the same faults are approximated with file modes (read-only)
or, for a full disk, the test injects ``ENOSPC`` (see :func:`can_mount`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

__all__ = ["can_mount", "fill", "read_only", "tmpfs"]

IS_ROOT = os.geteuid() == 0


def _run(*cmd: str) -> bool:
    return subprocess.run(cmd, capture_output=True, timeout=30).returncode == 0


def can_mount(probe_dir: Path) -> bool:
    """True when this process may mount file systems (root with CAP_SYS_ADMIN);
    ``JAWQC_TESTS_NO_MOUNT=1`` forces the fallbacks (to test them as root)."""
    if not IS_ROOT or os.environ.get("JAWQC_TESTS_NO_MOUNT") == "1":
        return False
    probe_dir.mkdir(parents=True, exist_ok=True)
    if not _run("mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(probe_dir)):
        return False
    _run("umount", str(probe_dir))
    return True


@contextlib.contextmanager
def tmpfs(path: Path, size_bytes: int) -> Iterator[Path]:
    """A fresh tmpfs of ``size_bytes`` at ``path`` (unmounted afterwards, lazily if busy)."""
    path.mkdir(parents=True, exist_ok=True)
    if not _run("mount", "-t", "tmpfs", "-o", f"size={size_bytes}", "tmpfs", str(path)):
        raise RuntimeError(f"cannot mount a tmpfs at {path}")
    try:
        yield path
    finally:
        if not _run("umount", str(path)):
            _run("umount", "-l", str(path))


def fill(directory: Path, *, leave: int = 0) -> Path:
    """Write a filler file in ``directory`` until the file system has at most ``leave`` bytes
    free (0: until ``ENOSPC``); returns the filler (delete it to free the space)."""
    filler = directory / "filler"
    block = b"\xa5" * (1 << 20)
    with open(filler, "wb", buffering=0) as fh:
        for size in (1 << 20, 4096, 1):
            while True:
                st = os.statvfs(directory)
                if leave and st.f_bavail * st.f_frsize - size < leave:
                    break
                try:
                    fh.write(block[:size])
                except OSError as exc:
                    if exc.errno != errno.ENOSPC:
                        raise
                    break
    return filler


@contextlib.contextmanager
def read_only(path: Path) -> Iterator[None]:
    """Make ``path`` (a directory or a file) read-only for this process and its children.

    Root: a read-only bind mount over it (``EROFS`` for every new open; descriptors opened
    before keep writing, as on a real remount). Otherwise: file modes (``EACCES``)."""
    if IS_ROOT:
        if not _run("mount", "--bind", str(path), str(path)):
            raise RuntimeError(f"cannot bind-mount {path}")
        try:
            if not _run("mount", "-o", "remount,bind,ro", str(path)):
                raise RuntimeError(f"cannot remount {path} read-only")
            yield
        finally:
            if not _run("umount", str(path)):
                _run("umount", "-l", str(path))
        return
    paths = [path, *path.rglob("*")] if path.is_dir() else [path]
    modes = {p: p.stat().st_mode for p in paths}
    for p in paths:
        p.chmod(0o555 if p.is_dir() else 0o444)
    try:
        yield
    finally:
        for p, mode in modes.items():
            p.chmod(mode)
