"""A run's driven trajectory as a file: one row per observation of the run loop, as CSV or
JSON, and read back for the figures that overlay it.

The rows are what the run's `sim.core.observers.TraceRecorder` recorded, so a trace is the
run itself, never a second simulation. Every number is written as the shortest decimal that
reads back as the same float (Python's ``repr``); a missing value (the reference after the
last observation, which no command follows) is an empty CSV cell or a JSON ``null``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim.core.observers import Trace
from sim.core.output import atomic_write_text
from sim.errors import BadInputError

__all__ = [
    "TRACE_COLUMNS",
    "TRACE_FORMATS",
    "TRACE_UNITS",
    "TraceFileError",
    "read_trace",
    "trace_columns",
    "trace_text",
    "write_trace",
]

#: The columns of a trace file, in order.
TRACE_COLUMNS: tuple[str, ...] = (
    "t", "x", "y", "heading", "v", "omega", "wheel_speed_left", "wheel_speed_right",
    "ref_x", "ref_y", "ref_heading", "ref_s", "cross_track",
)  # fmt: skip

#: The unit of each column.
TRACE_UNITS: dict[str, str] = {
    "t": "s", "x": "m", "y": "m", "heading": "rad", "v": "m/s", "omega": "rad/s",
    "wheel_speed_left": "rad/s", "wheel_speed_right": "rad/s", "ref_x": "m", "ref_y": "m",
    "ref_heading": "rad", "ref_s": "m", "cross_track": "m",
}  # fmt: skip

#: The file formats, by extension.
TRACE_FORMATS: tuple[str, ...] = (".csv", ".json")


class TraceFileError(BadInputError):
    """A trace file that cannot be read, or a trace file name of an unknown format."""


def _format(path: str | os.PathLike[str]) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in TRACE_FORMATS:
        raise TraceFileError(f"{os.fspath(path)}: a trace must end in {' or '.join(TRACE_FORMATS)}")
    return suffix


def trace_columns(trace: Trace, trajectory=None) -> dict[str, np.ndarray]:
    """The columns of `TRACE_COLUMNS` from `trace`, each of shape (n + 1,).

    Parameters
    ----------
    trace : sim.core.observers.Trace
        What the run's `TraceRecorder` recorded.
    trajectory : planner.Trajectory, optional
        The planned path: ``cross_track`` is each position's distance [m] to it, exact on
        lines and arcs (`sim.core.runner.cross_track_errors`); NaN without one.
    """
    from sim.core.runner import cross_track_errors

    positions = trace.poses[:, :2]
    if trajectory is not None and len(positions):
        cross = cross_track_errors(trajectory, positions)
    else:
        cross = np.full(len(positions), math.nan)
    references = trace.step_references
    if len(references) != len(positions):
        references = np.full((len(positions), 4), math.nan)
    velocities = trace.velocities.reshape(-1, 2)
    wheels = trace.wheel_speeds.reshape(-1, 2)
    return {
        "t": trace.times,
        "x": trace.poses[:, 0],
        "y": trace.poses[:, 1],
        "heading": trace.poses[:, 2],
        "v": velocities[:, 0],
        "omega": velocities[:, 1],
        "wheel_speed_left": wheels[:, 0],
        "wheel_speed_right": wheels[:, 1],
        "ref_x": references[:, 0],
        "ref_y": references[:, 1],
        "ref_heading": references[:, 2],
        "ref_s": references[:, 3],
        "cross_track": cross,
    }


def _values(column: np.ndarray) -> list[float | None]:
    return [None if not math.isfinite(v) else v for v in np.asarray(column, float).tolist()]


def trace_text(
    columns: Mapping[str, np.ndarray], suffix: str, about: Mapping[str, Any] | None = None
) -> str:
    """`columns` (as `trace_columns` gives them) as the text of a ``.csv`` or ``.json`` file.

    The CSV is a header of `TRACE_COLUMNS` and one row per observation. The JSON is an
    object: the keys of `about` (such as the scenario, method, status and contacts), then
    ``units`` and ``columns``, each column a list of numbers.

    Examples
    --------
    >>> columns = {name: np.array([0.1, 0.30000000000000004]) for name in TRACE_COLUMNS}
    >>> print(trace_text(columns, ".csv").splitlines()[1].split(",")[:2])
    ['0.1', '0.1']
    """
    values = {name: _values(columns[name]) for name in TRACE_COLUMNS}
    if suffix == ".json":
        document = {**(about or {}), "units": TRACE_UNITS, "columns": values}
        return json.dumps(document, allow_nan=False) + "\n"
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(TRACE_COLUMNS)
    # repr, through str: the shortest decimal that reads back as the same float.
    for row in zip(*values.values(), strict=True):
        writer.writerow("" if value is None else repr(value) for value in row)
    return buffer.getvalue()


def write_trace(
    path: str | os.PathLike[str],
    trace: Trace,
    trajectory=None,
    about: Mapping[str, Any] | None = None,
) -> int:
    """Write `trace` to `path` (``.csv`` or ``.json``), whole or not at all; returns the rows.

    Raises
    ------
    TraceFileError
        If `path` ends in neither ``.csv`` nor ``.json``.
    sim.errors.OutputError
        If the file cannot be written.
    """
    suffix = _format(path)
    columns = trace_columns(trace, trajectory)
    atomic_write_text(path, trace_text(columns, suffix, about))
    return len(columns["t"])


def read_trace(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """The columns of the trace file at `path`, by name (NaN for an empty cell).

    Only ``x`` and ``y`` are required, so that any CSV with those columns can be drawn.

    Raises
    ------
    TraceFileError
        If the file cannot be read, or is not a trace.
    """
    name = os.fspath(path)
    suffix = _format(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise TraceFileError(f"{name}: cannot read: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise TraceFileError(f"{name}: not a trace: not UTF-8 text") from error
    try:
        if suffix == ".json":
            document = json.loads(text)
            raw = document.get("columns") if isinstance(document, dict) else None
            if not isinstance(raw, dict):
                raise TraceFileError(f'{name}: not a trace: no "columns" object')
            table: dict[str, Sequence[Any]] = raw
        else:
            rows = list(csv.reader(io.StringIO(text)))
            if not rows:
                raise TraceFileError(f"{name}: not a trace: the file is empty")
            header, body = rows[0], rows[1:]
            table = {head: [row[k] if k < len(row) else "" for row in body]
                     for k, head in enumerate(header)}  # fmt: skip
        for required in ("x", "y"):
            if required not in table:
                raise TraceFileError(f"{name}: not a trace: no column {required!r}")
        return {key: _numbers(values) for key, values in table.items()}
    except ValueError as error:
        if isinstance(error, TraceFileError):
            raise
        raise TraceFileError(f"{name}: not a trace: {error}") from error


def _numbers(values: Sequence[Any]) -> np.ndarray:
    return np.array([math.nan if v in ("", None) else float(v) for v in values], dtype=float)
