"""Silence what C libraries (pybullet, its EGL plugin) print on the process's own streams."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

__all__ = ["silenced"]


def _c_flush():
    try:
        import ctypes

        libc = ctypes.CDLL(None)
        return lambda: libc.fflush(None)
    except (OSError, AttributeError):
        return lambda: None


@contextlib.contextmanager
def silenced(*streams: int) -> Iterator[None]:
    """Discard what is written to the file descriptors `streams` (1, 2) meanwhile.

    Python's own buffers and C's stdio are flushed first, so nothing written before is lost
    and nothing written inside leaks out afterwards.
    """
    try:
        saved = [os.dup(fd) for fd in streams]
    except OSError:
        yield
        return
    flush = _c_flush()
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(AttributeError, ValueError, OSError):
                stream.flush()
        flush()
        for fd in streams:
            os.dup2(devnull, fd)
        yield
    finally:
        flush()
        for fd, copy in zip(streams, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
