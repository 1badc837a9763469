"""A sweep's results as the SQLite database of OMPL's benchmark format (``experiments``,
``plannerConfigs``, ``runs``, ``enums``, ``progress``, as ``ompl_benchmark_statistics.py``
writes it), so that Planner Arena opens them.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import sqlite3
from collections import Counter
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sim.core.output import FileKind, PendingFile, file_head
from sim.core.status import STATUSES
from sim.core.text import printable
from sim.errors import OutputError
from sim.experiments.sweep import ERROR, length_ratio_list, run_kinds, world_of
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


def _printable_lines(text: str) -> str:
    """`text` with each of its lines made printable (`sim.core.text.printable`), its line
    breaks kept."""
    return "\n".join(printable(line) for line in text.split("\n"))


def _settings(record: dict[str, Any]) -> str:
    """A planner configuration's ``settings`` as ompl_benchmark_statistics.py stores them:
    each ``name = value`` line followed by ``;``. The planner's settings the row recorded,
    then what drove: the robot, its speed, the navigator and the metric version."""
    pairs = dict(record.get("planner") or {})
    for key in ("robot", "speed", "navigator", "metric_version"):
        if record.get(key) not in (None, ""):
            pairs[key] = record[key]
    return "".join(f"{key} = {value}\n;" for key, value in pairs.items())


def _setup(world: str, records: Sequence[dict[str, Any]]) -> str:
    """An experiment's ``setup``: the world, where it came from, and the commands."""
    first = records[0]
    lines = [f"world = {world}"]
    for key in ("generator", "barn"):
        if key in first:
            lines.append(f"{key} = {json.dumps(first[key], sort_keys=True)}")
    commands = dict.fromkeys(r["command"] for r in records if r.get("command"))
    lines += [f"command = {command}" for command in commands]
    return "\n".join(lines) + "\n"


def write_planner_arena(records: Sequence[dict[str, Any]], path: str | os.PathLike[str]) -> int:
    """Write `records` to a new SQLite database at `path`, whole or not at all.

    One experiment per world, named after it, in the order the worlds first appear: its
    ``version`` is the versions that made its runs (the testbed's, pybullet's, numpy's and
    python's, ``; `` between different ones), its ``date`` the earliest its rows record (or
    now), its ``timelimit`` the planner's time limit [s] if one was set, its ``runcount``
    the most runs of one planner configuration on it, its ``setup`` the world's origin and
    the commands that ran it. Each kind of run (`sim.experiments.sweep.run_kinds`: the
    method, and the robot when there are several) with its settings is a planner
    configuration, whose ``settings`` are the planner's settings the rows recorded and the
    robot, speed, navigator and metric version; each record is one row of ``runs`` with
    `RUN_PROPERTIES`.

    Parameters
    ----------
    records : sequence of dict
        Results rows, as a sweep writes them.
    path : path-like
        The database to write.

    Returns
    -------
    int
        The rows written to ``runs``.

    Raises
    ------
    OutputError
        If the database cannot be written.
    """
    ratios = length_ratio_list(records)
    kinds = run_kinds(records)
    worlds: dict[str, list[int]] = {}
    for index, record in enumerate(records):
        worlds.setdefault(printable(world_of(record)), []).append(index)
    host, cpu = platform.node(), platform.processor() or platform.machine()
    today = datetime.now(UTC).isoformat(timespec="seconds")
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
                    planners: dict[tuple[str, str], int] = {}
                    columns = ", ".join(column for column, _ in RUN_PROPERTIES)
                    marks = ", ".join("?" * (len(RUN_PROPERTIES) + 2))
                    for world, indices in worlds.items():
                        own = [records[k] for k in indices]
                        configs = [
                            (printable(kinds[k]), _printable_lines(_settings(records[k])))
                            for k in indices
                        ]
                        limits = [(r.get("planner") or {}).get("time_limit") for r in own]
                        limits = [v for v in limits if isinstance(v, int | float)]
                        dates = sorted(r["date"] for r in own if isinstance(r.get("date"), str))
                        seed = (own[0].get("generator") or {}).get("seed", 0)
                        total = sum((r.get("wall_time") or 0) + (r.get("plan_time_s") or 0)
                                    for r in own)  # fmt: skip
                        setup = _printable_lines(_setup(world, own))
                        cursor = connection.execute(
                            "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, "
                            "runcount, version, hostname, cpuinfo, date, seed, setup) "
                            "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                            (world, total, float(max(limits, default=0.0)), 0.0,
                             max(Counter(configs).values()), "; ".join(made_with(own)), host,
                             cpu, dates[0] if dates else today, str(seed), setup),
                        )  # fmt: skip
                        experiment = cursor.lastrowid
                        for index, config in zip(indices, configs, strict=True):
                            if config not in planners:
                                planners[config] = connection.execute(
                                    "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
                                    config,
                                ).lastrowid
                            connection.execute(
                                f"INSERT INTO runs (experimentid, plannerid, {columns}) "
                                f"VALUES ({marks})",
                                (experiment, planners[config],
                                 *_run_values(records[index], ratios[index])),
                            )  # fmt: skip
            finally:
                connection.close()
        except sqlite3.Error as err:
            raise OutputError(f"cannot write {os.fspath(path)}: {err}") from err
        pending.commit()
    return len(records)
