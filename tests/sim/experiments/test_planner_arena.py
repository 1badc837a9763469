"""The Planner Arena database: one experiment per world, planner configurations with their
settings, and runs of two robots kept apart."""

from __future__ import annotations

import sqlite3

import pytest

from sim.experiments.sweep import generated_worlds, make_jobs, run_job
from sim.experiments.worlds.generate import WorldSpec
from sim.experiments.writers.planner_arena import write_planner_arena


@pytest.fixture(scope="module")
def records():
    worlds = generated_worlds(WorldSpec(seed=4, disks=(2, 4)), 2)
    rows = [run_job(job) for job in make_jobs(worlds, ["exact", "tangent-graph"])]
    for k, row in enumerate(rows):
        row["date"] = f"2025-06-0{1 + k}T12:00:00+00:00"
        row["command"] = "testbed sweep --generate 2 --seed 4 --disks 2 4"
    return rows


def _query(db, sql):
    with sqlite3.connect(db) as connection:
        return connection.execute(sql).fetchall()


def test_each_world_is_one_experiment_holding_its_runs(records, tmp_path):
    db = tmp_path / "arena.db"
    assert write_planner_arena(records, db) == 4
    experiments = _query(db, "SELECT id, name, runcount, date, seed, setup FROM experiments")
    worlds = list(dict.fromkeys(r["world"] for r in records))
    assert [name for _, name, *_ in experiments] == worlds
    for _, name, runcount, date, seed, setup in experiments:
        own = [r for r in records if r["world"] == name]
        assert runcount == 1  # one run of each method on each world
        assert date == min(r["date"] for r in own) and seed == "4"
        assert setup.splitlines()[0] == f"world = {name}"
        assert "command = testbed sweep --generate 2 --seed 4 --disks 2 4" in setup
    runs = _query(
        db,
        "SELECT experiments.name, plannerConfigs.name, runs.solution_length FROM runs JOIN "
        "experiments ON runs.experimentid = experiments.id JOIN plannerConfigs ON "
        "runs.plannerid = plannerConfigs.id ORDER BY runs.id",
    )
    order = sorted(records, key=lambda r: worlds.index(r["world"]))
    assert runs == [(r["world"], r["method"], r["planned_length"]) for r in order]


def test_a_planner_configuration_s_settings_are_what_it_planned_with(records, tmp_path):
    db = tmp_path / "arena.db"
    write_planner_arena(records, db)
    configs = dict(_query(db, "SELECT name, settings FROM plannerConfigs"))
    assert sorted(configs) == ["exact", "tangent-graph"]
    exact = next(r for r in records if r["method"] == "exact")
    expected = (
        f"clearance = 0.02\n;inflation = {exact['planner']['inflation']!r}\n;"
        "resolution = 0.005\n;turn_radius = 0.3\n;robot = diffbot\n;speed = 0.5\n;"
        "navigator = oracle:exact\n;"
    )
    assert configs["exact"] == expected


def test_runs_of_two_robots_with_one_id_are_two_planner_configurations(records, tmp_path):
    other = [{**r, "robot": "jackal", "speed": 2.0} for r in records]
    db = tmp_path / "arena.db"
    write_planner_arena([*records, *other], db)
    configs = [name for (name,) in _query(db, "SELECT name FROM plannerConfigs ORDER BY id")]
    assert configs == ["exact · diffbot 0.5 m/s", "tangent-graph · diffbot 0.5 m/s",
                       "exact · jackal 2 m/s", "tangent-graph · jackal 2 m/s"]  # fmt: skip
    counts = _query(db, "SELECT experimentid, COUNT(*) FROM runs GROUP BY experimentid")
    assert counts == [(1, 4), (2, 4)]
    # Each robot's length over exact's is over its own exact path: 1 for exact.
    ratios = _query(db, "SELECT plannerConfigs.name, runs.length_over_exact FROM runs JOIN "
                        "plannerConfigs ON runs.plannerid = plannerConfigs.id")  # fmt: skip
    assert all(ratio == 1.0 for name, ratio in ratios if name.startswith("exact"))


def test_older_rows_without_settings_or_dates_still_write(records, tmp_path):
    bare = [{k: v for k, v in r.items() if k not in ("planner", "date", "command")}
            for r in records]  # fmt: skip
    db = tmp_path / "arena.db"
    assert write_planner_arena(bare, db) == 4
    settings = [s for (s,) in _query(db, "SELECT settings FROM plannerConfigs")]
    assert settings[0] == "robot = diffbot\n;speed = 0.5\n;navigator = oracle:exact\n;"
    dates = [d for (d,) in _query(db, "SELECT date FROM experiments")]
    assert all(len(d) == 25 and d.endswith("+00:00") for d in dates)
