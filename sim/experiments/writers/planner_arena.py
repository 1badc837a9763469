"""A sweep's results as the SQLite database of OMPL's benchmark format (``experiments``,
``plannerConfigs``, ``runs``, ``enums``, ``progress``, as ``ompl_benchmark_statistics.py``
writes it), so that Planner Arena opens them.
"""

from __future__ import annotations

import contextlib
import os
import platform
import sqlite3
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sim.core.output import FileKind, PendingFile, file_head
from sim.core.status import STATUSES
from sim.core.text import printable
from sim.errors import OutputError
from sim.experiments.sweep import ERROR, length_ratios, world_of
from sim.versions import made_with

__all__ = ["ARENA_DATABASE", "RUN_PROPERTIES", "STATUS_ENUM", "write_planner_arena"]

#: The run statuses as the ``status`` enum, in value order.
STATUS_ENUM = (*STATUSES, ERROR)

#: Columns added to ``runs``: OMPL's own first (``time`` is the planning time [s]), then this
#: testbed's, with their SQL types as OMPL declares them.
RUN_PROPERTIES = (
    ("time", "REAL"),
    ("solved", "BOOLEAN"),
    ("solution_length", "REAL"),
    ("status", "ENUM"),
    ("arrival_time", "REAL"),
    ("ideal_time", "REAL"),
    ("contacts", "INTEGER"),
    ("min_clearance", "REAL"),
    ("length_over_exact", "REAL"),
    ("nav_metric", "REAL"),
)

# The tables as ompl_benchmark_statistics.py creates them.
_SCHEMA = """
CREATE TABLE experiments
    (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),
    totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,
    version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT,
    date DATETIME, seed VARCHAR(24), setup TEXT);
CREATE TABLE plannerConfigs
    (id INTEGER PRIMARY KEY AUTOINCREMENT,
    name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums
    (name VARCHAR(512), value INTEGER, description TEXT,
    PRIMARY KEY (name, value));
CREATE TABLE runs
    (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress
    (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
"""


_SQLITE_HEADER = b"SQLite format 3\x00"


def _is_arena(path: Path) -> bool:
    if file_head(path, len(_SQLITE_HEADER)) != _SQLITE_HEADER:
        return False
    try:
        uri = Path(os.path.abspath(path)).as_uri() + "?mode=ro"
        with contextlib.closing(sqlite3.connect(uri, uri=True)) as connection:
            rows = connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
            tables = {row[0] for row in rows}
    except sqlite3.Error:  # a damaged or encrypted database is not ours to replace
        return False
    return {"experiments", "plannerConfigs", "runs"} <= tables


#: What ``report --planner-arena`` writes, for it to tell whether it may replace a file.
ARENA_DATABASE = FileKind("a Planner Arena database (SQLite with experiments and runs)", _is_arena)


def _run_values(record: dict[str, Any], ratio: float | None) -> tuple[Any, ...]:
    status = record.get("status", ERROR)
    return (
        record.get("plan_time_s"),
        int(record.get("planned_length") is not None),
        record.get("planned_length"),
        STATUS_ENUM.index(status) if status in STATUS_ENUM else STATUS_ENUM.index(ERROR),
        record.get("arrival_time"),
        record.get("ideal_time"),
        len(record.get("contacts") or ()),
        record.get("min_clearance"),
        ratio,
        record.get("nav_metric"),
    )


def write_planner_arena(
    records: Sequence[dict[str, Any]], path: str | os.PathLike[str], name: str
) -> int:
    """Write `records` to a new SQLite database at `path`, whole or not at all.

    One experiment, `name`, holds every run; its ``version`` is the versions that made the
    runs (the testbed's, pybullet's, numpy's and python's, as their records hold them, ``; ``
    between different ones). Each method is a planner configuration; each record is one row
    of ``runs`` with `RUN_PROPERTIES`.

    Returns
    -------
    int
        The rows written to ``runs``.

    Raises
    ------
    OutputError
        If the database cannot be written.
    """
    ratios = length_ratios(records)
    worlds = sorted({printable(world_of(r)) for r in records})
    total = sum((r.get("wall_time") or 0) + (r.get("plan_time_s") or 0) for r in records)
    version = "; ".join(made_with(records))
    with PendingFile(path) as pending:
        try:
            connection = sqlite3.connect(pending.temporary)
            try:
                with connection:
                    connection.executescript(_SCHEMA)
                    for column, kind in RUN_PROPERTIES:
                        connection.execute(f"ALTER TABLE runs ADD {column} {kind}")
                    connection.executemany(
                        "INSERT INTO enums VALUES (?, ?, ?)",
                        [("status", value, text) for value, text in enumerate(STATUS_ENUM)],
                    )
                    cursor = connection.execute(
                        "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, "
                        "runcount, version, hostname, cpuinfo, date, seed, setup) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (printable(name), total, 0.0, 0.0, len(worlds), version, platform.node(),
                         platform.processor() or platform.machine(),
                         datetime.now(UTC).isoformat(timespec="seconds"), "0",
                         "worlds: " + ", ".join(worlds)),
                    )  # fmt: skip
                    experiment = cursor.lastrowid
                    planners: dict[str, int] = {}
                    columns = ", ".join(column for column, _ in RUN_PROPERTIES)
                    marks = ", ".join("?" * (len(RUN_PROPERTIES) + 2))
                    for record in records:
                        method = printable(record.get("method", "?"))
                        if method not in planners:
                            planners[method] = connection.execute(
                                "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
                                (method, ""),
                            ).lastrowid
                        connection.execute(
                            f"INSERT INTO runs (experimentid, plannerid, {columns}) "
                            f"VALUES ({marks})",
                            (experiment, planners[method],
                             *_run_values(record, ratios.get(record.get("id")))),
                        )  # fmt: skip
            finally:
                connection.close()
        except sqlite3.Error as err:
            raise OutputError(f"cannot write {os.fspath(path)}: {err}") from err
        pending.commit()
    return len(records)
