"""One command run in a child process and measured: exit code, output, wall time and peak memory.

The peak memory is ``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss`` of a small Python
process whose one child is the command. On Linux a process's peak starts from the resident
size of the process that started it, so the command is not started from this one, which may
be large (a test session, a benchmark that made big files), but from the small one.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

# ru_maxrss is in kilobytes on Linux.
_MAXRSS_UNIT = 1024

# The small process: runs the command (argv[2:]), passes Ctrl-C and SIGTERM on to it, writes
# its peak to the file argv[1] and exits as it did (128 + N if signal N ended it).
_STARTER = """
import resource, signal, subprocess, sys
child = subprocess.Popen(sys.argv[2:])
for number in (signal.SIGINT, signal.SIGTERM):
    signal.signal(number, lambda n, frame: child.send_signal(n))
code = child.wait()
with open(sys.argv[1], "w") as report:
    report.write(str(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss))
sys.exit(code if code >= 0 else 128 - code)
"""


@dataclass(frozen=True, slots=True)
class Measured:
    """How a child process ended: its exit `code` (128 + N if signal N ended it), what it
    printed, its wall time [s] and its peak resident memory [bytes]."""

    code: int
    stdout: str
    stderr: str
    seconds: float
    peak_bytes: int

    @property
    def peak_mb(self) -> float:
        """Peak resident memory [MB]."""
        return self.peak_bytes / 1e6


def measured(
    argv: Sequence[str],
    cwd: str | os.PathLike[str],
    *,
    timeout: float = 300.0,
    env: dict[str, str] | None = None,
    on_start: Callable[[subprocess.Popen], None] | None = None,
) -> Measured:
    """Run `argv` in `cwd` (with environment `env`, default this one) and measure it; killed
    after `timeout` [s].

    `on_start`, if given, is called with the `subprocess.Popen` of the small process once it
    runs (to signal it, which passes the signal on); the measurement waits for it to end.
    """
    with (
        tempfile.TemporaryFile() as out,
        tempfile.TemporaryFile() as err,
        tempfile.TemporaryDirectory() as scratch,
    ):
        report = Path(scratch) / "peak"
        started = time.perf_counter()
        starter = [sys.executable, "-c", _STARTER, str(report), *argv]
        process = subprocess.Popen(starter, cwd=Path(cwd), stdout=out, stderr=err, env=env)
        killer = threading.Timer(timeout, process.kill)
        killer.start()
        try:
            if on_start is not None:
                on_start(process)
            code = process.wait()
        finally:
            killer.cancel()
        seconds = time.perf_counter() - started
        out.seek(0)
        err.seek(0)
        kilobytes = report.read_text() if report.exists() else "0"
        return Measured(
            code=code,
            stdout=out.read().decode("utf-8", "replace"),
            stderr=err.read().decode("utf-8", "replace"),
            seconds=seconds,
            peak_bytes=int(kilobytes) * _MAXRSS_UNIT,
        )
