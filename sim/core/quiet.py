"""Silence, or capture, what C libraries (pybullet, its EGL plugin) print on the process's own
streams."""

from __future__ import annotations

import contextlib
import importlib
import os
import sys
import tempfile
from collections.abc import Iterator

__all__ = ["captured", "import_pybullet", "silenced"]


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


@contextlib.contextmanager
def captured(*streams: int) -> Iterator[list[str]]:
    """What is written to the file descriptors `streams` (1, 2) meanwhile, kept off them.

    Yields a list that, once the block ends, holds the text written (decoded as UTF-8,
    undecodable bytes replaced) as its one item.
    """
    text: list[str] = []
    with tempfile.TemporaryFile() as sink:
        saved = [os.dup(fd) for fd in streams]
        try:
            with silenced(*streams):
                for fd in streams:
                    os.dup2(sink.fileno(), fd)
                yield text
        finally:
            for fd, copy in zip(streams, saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)
        sink.seek(0)
        text.append(sink.read().decode("utf-8", "replace"))


def import_pybullet():
    """Import pybullet without the build-time banner it prints on stderr, so that a
    command's diagnostics stay one line."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    with silenced(2):
        return importlib.import_module("pybullet")
