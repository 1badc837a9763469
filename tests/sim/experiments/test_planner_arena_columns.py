"""Every column of the Planner Arena database for hand-made rows: the runs' values, the
experiments' totals, limits, counts and dates, and the status enum read back by a join."""

from __future__ import annotations

import json
import sqlite3

import pytest

from sim.errors import OutputError
from sim.experiments.writers.planner_arena import (
    ARENA_DATABASE,
    RUN_PROPERTIES,
    write_planner_arena,
)

GENERATOR = {"seed": 7, "disks": [2, 4]}
JACKAL = {"robot": "jackal", "speed": 2.0, "navigator": "", "metric_version": 2024}


def _records():
    first = {
        "world": "A", "method": "exact", "planned_length": 2.0, "status": "arrived",
        "plan_time_s": 0.01, "arrival_time": 5.0, "ideal_time": 4.0, "contacts": [{}, {}],
        "min_clearance": 0.05, "nav_metric": 0.2, "wall_time": 1.5,
        "planner": {"time_limit": 2}, "date": "2025-01-03T00:00:00+00:00",
        "generator": GENERATOR, "versions": {"diffbot-testbed": "1"}, "command": "c1", **JACKAL,
    }  # fmt: skip
    second = {
        "world": "A", "method": "tangent-graph", "planned_length": 3.0, "status": "collided",
        "plan_time_s": 0.02, "arrival_time": None, "ideal_time": 6.0, "contacts": [{}],
        "min_clearance": -0.01, "wall_time": 2.5, "planner": {"time_limit": 5},
        "date": "2025-01-02T00:00:00+00:00", "versions": {"diffbot-testbed": "2"},
        "command": "c2", **JACKAL,
    }  # fmt: skip
    third = {
        "world": "A", "method": "tangent-graph", "planned_length": None, "status": "no_path",
        "planner": {"time_limit": 5}, "date": "2025-01-04T00:00:00+00:00", "command": "c1",
        **JACKAL,
    }  # fmt: skip
    fourth = {
        "id": "B#exact", "method": "exact", "planned_length": 1.0, "status": "lost",
        "plan_time_s": 0.5, "planner": {"time_limit": "soon"}, **JACKAL,
    }  # fmt: skip
    fifth = {"world": "B", "method": "tangent-graph", "planned_length": 4.0, **JACKAL}
    return [first, second, third, fourth, fifth]


@pytest.fixture(scope="module")
def database(tmp_path_factory):
    path = tmp_path_factory.mktemp("arena") / "arena.db"
    assert write_planner_arena(_records(), path) == 5
    return path


def _query(path, sql):
    with sqlite3.connect(path) as connection:
        return connection.execute(sql).fetchall()


def test_each_run_holds_its_row_s_values_and_its_length_over_exact_s(database):
    columns = ", ".join(f"runs.{c}" for c, _ in RUN_PROPERTIES if c != "status")
    rows = _query(
        database,
        f"SELECT {columns}, enums.description, runs.experimentid, runs.plannerid FROM runs "
        "JOIN enums ON enums.name = 'status' AND enums.value = runs.status ORDER BY runs.id",
    )
    # time, solved, solution_length, arrival, ideal, contacts, clearance, over exact, metric
    assert rows == [
        (0.01, 1, 2.0, 5.0, 4.0, 2, 0.05, 1.0, 0.2, "arrived", 1, 1),
        (0.02, 1, 3.0, None, 6.0, 1, -0.01, 1.5, None, "collided", 1, 2),
        (None, 0, None, None, None, 0, None, None, None, "no_path", 1, 2),
        (0.5, 1, 1.0, None, None, 0, None, 1.0, None, "error", 2, 3),
        (None, 1, 4.0, None, None, 0, None, 4.0, None, "error", 2, 4),
    ]


def test_the_status_enum_numbers_every_status_from_zero():
    from sim.core.status import STATUSES
    from sim.experiments.writers.planner_arena import STATUS_ENUM

    assert STATUS_ENUM[-1] == "error" and STATUS_ENUM[:-1] == tuple(STATUSES)


def test_the_enum_table_lists_each_status_once_in_order(database):
    rows = _query(database, "SELECT name, value, description FROM enums ORDER BY value")
    descriptions = [d for _, _, d in rows]
    assert [v for _, v, _ in rows] == list(range(len(rows)))
    assert {n for n, _, _ in rows} == {"status"}
    assert len(set(descriptions)) == len(rows) and descriptions[-1] == "error"
    assert {"arrived", "collided", "timeout", "no_path"} <= set(descriptions)


def test_each_experiment_sums_its_times_and_takes_the_largest_limit_and_earliest_date(
    database,
):
    rows = _query(
        database,
        "SELECT name, totaltime, timelimit, memorylimit, runcount, date, seed, setup "
        "FROM experiments ORDER BY id",
    )
    (a, total_a, limit_a, memory_a, count_a, date_a, seed_a, setup_a) = rows[0]
    (b, total_b, limit_b, memory_b, count_b, date_b, seed_b, setup_b) = rows[1]
    assert (a, b) == ("A", "B") and len(rows) == 2
    assert total_a == pytest.approx(1.5 + 0.01 + 2.5 + 0.02) and total_b == pytest.approx(0.5)
    assert (limit_a, limit_b) == (5.0, 0.0) and memory_a == memory_b == 0.0
    # tangent-graph ran twice on A with one setting; every configuration once on B.
    assert (count_a, count_b) == (2, 1)
    assert date_a == "2025-01-02T00:00:00+00:00"
    assert len(date_b) == 25 and date_b.endswith("+00:00")
    assert (seed_a, seed_b) == ("7", "0")
    generator = json.dumps(GENERATOR, sort_keys=True)
    assert setup_a == f"world = A\ngenerator = {generator}\ncommand = c1\ncommand = c2\n"
    assert setup_b == "world = B\n"


@pytest.mark.parametrize(("processor", "cpu"), [("Test CPU 3000", "Test CPU 3000"), ("", "m68k")])
def test_each_experiment_names_the_host_and_its_processor_or_else_its_machine(
    tmp_path, monkeypatch, processor, cpu
):
    monkeypatch.setattr("platform.node", lambda: "bench-7")
    monkeypatch.setattr("platform.processor", lambda: processor)
    monkeypatch.setattr("platform.machine", lambda: "m68k")
    path = tmp_path / "arena.db"
    write_planner_arena(_records(), path)
    assert _query(path, "SELECT hostname, cpuinfo FROM experiments") == [("bench-7", cpu)] * 2


def test_versions_name_each_distinct_set_once_in_the_order_met(database):
    (version_a,), (version_b,) = _query(database, "SELECT version FROM experiments ORDER BY id")
    parts = version_a.split("; ")
    assert len(parts) == 3 and parts[2] == "unrecorded versions"
    assert "1" in parts[0] and "2" in parts[1]
    assert version_b == "unrecorded versions"


def test_a_configuration_s_settings_are_its_planner_s_then_what_drove(database):
    rows = _query(database, "SELECT id, name, settings FROM plannerConfigs ORDER BY id")
    drove = "robot = jackal\n;speed = 2.0\n;metric_version = 2024\n;"
    assert rows == [
        (1, "exact", "time_limit = 2\n;" + drove),
        (2, "tangent-graph", "time_limit = 5\n;" + drove),
        (3, "exact", "time_limit = soon\n;" + drove),
        (4, "tangent-graph", drove),
    ]


# --- what may be replaced ------------------------------------------------------------------------


def _sqlite(path, *tables):
    with sqlite3.connect(path) as connection:
        for table in tables:
            connection.execute(f"CREATE TABLE {table} (id INTEGER)")
    return path


def test_only_a_database_with_the_arena_s_three_tables_is_one(database, tmp_path):
    assert ARENA_DATABASE.matches(database)
    assert ARENA_DATABASE.matches(_sqlite(tmp_path / "a.db", "experiments", "plannerConfigs",
                                          "runs"))  # fmt: skip
    assert not ARENA_DATABASE.matches(_sqlite(tmp_path / "b.db", "experiments", "runs"))
    assert not ARENA_DATABASE.matches(_sqlite(tmp_path / "c.db", "other"))


def test_a_file_that_is_not_a_whole_sqlite_database_is_not_one(database, tmp_path):
    text = tmp_path / "notes.db"
    text.write_text("experiments plannerConfigs runs\n")
    assert not ARENA_DATABASE.matches(text)
    damaged = tmp_path / "damaged.db"
    damaged.write_bytes(database.read_bytes()[:16] + b"\xff" * 200)
    assert not ARENA_DATABASE.matches(damaged)
    named = tmp_path / "with ? and # in its name.db"
    named.write_bytes(database.read_bytes())
    assert ARENA_DATABASE.matches(named)


def test_a_value_sqlite_cannot_store_is_an_output_error_and_no_file(tmp_path):
    (row, *_) = _records()
    with pytest.raises(OutputError, match=r"cannot write .*bad\.db"):
        write_planner_arena([{**row, "nav_metric": {"not": "a number"}}], tmp_path / "bad.db")
    assert not (tmp_path / "bad.db").exists()
