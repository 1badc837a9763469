"""What every hostile case asserts, and the two ways a case is run.

In this process (`in_process`), through `sim.cli.main` with pytest's captured streams: the
cheap cases, refused before they could allocate much; their Python allocations are traced
and bounded by `IN_PROCESS_PEAK_MB`. In a child process (`child`), where the memory a
command takes must be measured (`benchmarks/_measure.py`): bounded by `CHILD_PEAK_MB`.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
import tracemalloc
from dataclasses import dataclass
from pathlib import Path

from benchmarks._measure import measured
from sim.cli import main
from tests import ROOT

#: Python allocations [MB] a case run in this process may peak at: a refused input is
#: refused before it is read whole, drawn or simulated.
IN_PROCESS_PEAK_MB = 64
#: Resident memory [MB] a child process may peak at when it refuses its input: the
#: interpreter, numpy, the planner and PyBullet take about 100 MB.
CHILD_PEAK_MB = 300
#: What a run may peak at [MB] on top of that, for each physics step: its trace keeps 72
#: bytes a step, and the metrics computed from it at the end a few times that.
RUN_BYTES_PER_STEP = 250
#: The peak [MB] of a run without its steps, as `RUN_BYTES_PER_STEP` adds to it.
RUN_BASE_MB = 200


@dataclass(frozen=True, slots=True)
class Outcome:
    """How a command ended: its exit `code`, `stdout`, `stderr`, peak memory [MB] (traced
    Python allocations in this process, resident size for a child) and the bound [MB] that
    peak must keep."""

    code: int
    stdout: str
    stderr: str
    peak_mb: float
    bound_mb: float


def in_process(argv: list[str], capsys, traced: bool = True) -> Outcome:
    """`testbed ARGV` run through `sim.cli.main` in this process, its allocations traced
    unless not `traced` (tracing slows drawing and simulating down several times; the peak
    is then 0)."""
    capsys.readouterr()
    if traced:
        tracemalloc.start()
    try:
        code = main([os.fspath(arg) for arg in argv])
        peak = tracemalloc.get_traced_memory()[1] if traced else 0
    finally:
        if traced:
            tracemalloc.stop()
    captured = capsys.readouterr()
    return Outcome(code, captured.out, captured.err, peak / 1e6, IN_PROCESS_PEAK_MB)


def child(argv: list[str], cwd: Path, timeout: float = 120.0, on_start=None) -> Outcome:
    """`testbed ARGV` run as ``python -m sim`` from this checkout in `cwd`, measured."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = measured([sys.executable, "-m", "sim", *map(os.fspath, argv)], cwd, timeout=timeout,
                    env=env, on_start=on_start)  # fmt: skip
    return Outcome(done.code, done.stdout, done.stderr, done.peak_mb, CHILD_PEAK_MB)


# Files larger than this are compared by size and modification time, not by their bytes.
_HASHED_BYTES = 32_000_000


def snapshot(folder: Path) -> dict[str, tuple]:
    """Every file under `folder` (hidden ones too, such as a temporary file left behind) by
    its path relative to it: a digest of its bytes, or its size and modification time."""
    files = {}
    for path in sorted(folder.rglob("*")):
        if path.is_symlink() or not path.is_file():
            continue
        status = path.stat()
        if status.st_size > _HASHED_BYTES:
            files[os.fsdecode(path.relative_to(folder))] = (status.st_size, status.st_mtime_ns)
        else:
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
            files[os.fsdecode(path.relative_to(folder))] = (status.st_size, digest)
    return files


def one_line(stderr: str) -> str:
    """The one line `stderr` holds, which must not be a traceback."""
    assert "Traceback" not in stderr, stderr
    assert stderr.endswith("\n") and stderr.count("\n") == 1, repr(stderr[-2000:])
    return stderr[:-1]


def assert_refused(
    outcome: Outcome, code: int, pattern: str, before: dict[str, tuple], folder: Path
) -> str:
    """`outcome` is a refusal: exit `code`, one line on stderr matching `pattern` (a regular
    expression, searched), nothing on stdout, every file under `folder` as in `before` (none
    changed, none added), and a peak memory within its bound. Returns the line."""
    assert outcome.code == code, (outcome.code, outcome.stderr[-2000:])
    line = one_line(outcome.stderr)
    assert line.startswith("testbed"), line
    assert re.search(pattern, line), (pattern, line)
    assert outcome.stdout == "", outcome.stdout
    assert snapshot(folder) == before
    assert outcome.peak_mb < outcome.bound_mb, (outcome.peak_mb, outcome.bound_mb)
    return line
