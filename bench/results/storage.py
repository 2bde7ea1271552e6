"""How results reach the disk: files replaced atomically (never seen half-written), made durable in groups.

A file is written beside its target and renamed into place, so that every reader sees the old file or the
whole new one, and a finished file survives the death of any process (it is the kernel's once renamed). That
it also survives a power cut or an OS crash takes a flush to the device; one fsync per file costs 0.3 ms here
(and often 4 ms), more than a whole run's bookkeeping may, so the results are flushed in groups instead: one
`sync_filesystem` call makes every file written before it durable, whatever their number.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO


def write_text_replacing(path: Path, text: str) -> None:
    """Write text (UTF-8) to a temporary file beside path and rename it into place (no fsync: see the module)."""
    with open_replacing(path) as handle:
        handle.write(text)


@contextlib.contextmanager
def open_replacing(path: Path) -> Iterator[IO[str]]:
    """A text file (UTF-8, newline '\\n') to write path's new content into, renamed into place when the block
    ends without an error (and removed if it raises): for content written in pieces, e.g. a large summary."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as handle:
            yield handle
        os.chmod(tmp, 0o644)  # mkstemp makes it private; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def sync_filesystem(path: Path) -> None:
    """Flush everything written so far on path's filesystem to its device: Linux's syncfs(2) (that filesystem
    only), else sync(2) where the platform has it (every filesystem). Renames included, so a file renamed into
    place before this call survives a power cut afterwards."""
    syncfs = _syncfs()
    if syncfs is not None:
        fd = os.open(path, os.O_RDONLY)
        try:
            if syncfs(fd) == 0:
                return
        finally:
            os.close(fd)
    if hasattr(os, "sync"):
        os.sync()


def _syncfs():
    """libc's syncfs, or None (not Linux, or no C library to ask)."""
    try:
        return getattr(ctypes.CDLL(None, use_errno=True), "syncfs", None)
    except (OSError, TypeError):
        return None
