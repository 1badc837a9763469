"""The numbers of ``testbed compare``'s rows, table and findings, pinned by hand-built rows,
a closed-form path around one disk and a planner whose planning times are chosen."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import pytest

import planner
import sim.core.runner
from planner.problem import SearchTree
from sim.core.scenario import parse_scenario
from sim.errors import LimitError
from sim.experiments.compare import (
    CSV_COLUMNS,
    Comparison,
    ComparisonRow,
    _compare_row,
    _RowTask,
    paper_findings,
)


def _row(target=1, method="tangent-graph", **values) -> ComparisonRow:
    fields = dict(
        target=target, position=(4.0, 1.5), method=method, status="arrived",
        path_length=5.0, arrival_time=9.0, ideal_time=8.0, tree_paths=4, tree_nodes=10,
        tree_edges=12, plan_time=0.002, contacts=0, trajectory=None,
    )  # fmt: skip
    fields.update(values)
    return ComparisonRow(**fields)


def _comparison(rows, targets=((4.0, 1.5),), speed=0.8) -> Comparison:
    methods = tuple(dict.fromkeys(row.method for row in rows))
    scenario = SimpleNamespace(robot=SimpleNamespace(speed=speed))
    return Comparison(scenario, tuple(targets), methods, tuple(rows), simulated=True)


def _pair(graph: dict, modified: dict) -> Comparison:
    return _comparison([_row(**graph), _row(method="shortest-distance", **modified)])


@pytest.mark.parametrize(
    ("graph", "modified", "expected"),
    [
        # Equal lengths, arrivals and trees: no longer, no later, but not fewer.
        ({}, {}, (True, True, False, False)),
        # Equal in value, made apart.
        ({"path_length": float("5"), "arrival_time": float("9"), "tree_paths": int("4"),
          "tree_nodes": int("10")}, {}, (True, True, False, False)),
        ({"path_length": 4.0, "arrival_time": 8.0}, {}, (True, True, False, False)),
        ({}, {"path_length": 4.0, "arrival_time": 8.0}, (False, False, False, False)),
        # One in the last place either way.
        ({"path_length": 5.0}, {"path_length": math.nextafter(5.0, 0)},
         (False, True, False, False)),
        ({"arrival_time": math.nextafter(9.0, 10)}, {}, (True, False, False, False)),
        ({"tree_paths": 5, "tree_nodes": 11}, {}, (True, True, True, True)),
        ({}, {"tree_paths": 3}, (True, True, True, False)),
        ({}, {"tree_nodes": 9}, (True, True, False, True)),
        ({"tree_paths": 3, "tree_nodes": 9}, {}, (True, True, False, False)),
        # No path counts as infinitely long: tangent-graph without one is longer.
        ({"path_length": None, "arrival_time": None}, {}, (False, None, False, False)),
        ({}, {"path_length": None, "arrival_time": None}, (True, None, False, False)),
        ({"path_length": None, "arrival_time": None},
         {"path_length": None, "arrival_time": None}, (True, None, False, False)),
    ],
)  # fmt: skip
def test_each_finding_is_its_comparison_at_and_beside_equality(graph, modified, expected):
    (finding,) = paper_findings(_pair(graph, modified))
    got = (finding.shorter_path, finding.earlier_arrival, finding.fewer_paths, finding.fewer_nodes)
    assert got == expected and finding.target == 1


def test_findings_name_the_first_of_the_paper_s_methods_missing():
    with pytest.raises(ValueError, match="no 'tangent-graph' rows"):
        paper_findings(_comparison([_row(method="exact")]))
    with pytest.raises(ValueError, match="no 'shortest-distance' rows"):
        paper_findings(_comparison([_row()]))


def test_findings_are_per_target_in_order_from_one():
    rows = [
        _row(1), _row(1, "shortest-distance", tree_nodes=9),
        _row(2, path_length=7.0), _row(2, "shortest-distance", path_length=6.0),
        _row(3, arrival_time=None), _row(3, "shortest-distance"),
    ]  # fmt: skip
    findings = paper_findings(_comparison(rows, targets=[(1, 0), (2, 0), (3, 0)]))
    assert [f.target for f in findings] == [1, 2, 3]
    assert [f.fewer_nodes for f in findings] == [True, False, False]
    assert [f.shorter_path for f in findings] == [True, False, True]
    assert [f.earlier_arrival for f in findings] == [True, True, None]


def test_the_cruise_speed_is_the_slowest_row_s_or_the_scenario_s():
    rows = [_row(cruise_speed=0.7), _row(2, cruise_speed=0.65), _row(3, cruise_speed=None)]
    assert _comparison(rows, speed=0.8).cruise_speed == 0.65
    assert _comparison([_row(cruise_speed=None)], speed=0.8).cruise_speed == 0.8


def test_a_row_is_found_by_target_and_method_and_only_by_both():
    rows = [_row(1, "exact"), _row(2, "tangent-graph"), _row(2, "exact", path_length=3.0)]
    comparison = _comparison(rows)
    assert comparison.row(2, "exact") is rows[2]
    # Found by value: a name and a number made afresh find it too.
    assert comparison.row(int("2"), "".join(["ex", "act"])) is rows[2]
    far = _comparison([_row(1000, "exact"), _row(int("1000"), "tangent-graph")])
    assert far.row(int("1000"), "exact").method == "exact"
    with pytest.raises(KeyError, match="target 1 and method 'tangent-graph'"):
        comparison.row(1, "tangent-graph")
    with pytest.raises(ValueError, match="status"):
        _row(status="lost")


def test_the_markdown_row_rounds_each_column_as_its_unit_says():
    row = _row(2, "exact", position=(4.0, -1.25), path_length=4.123456, arrival_time=None,
               ideal_time=7.0004999, tree_paths=3, tree_nodes=17, plan_time=0.0123456,
               status="planned")  # fmt: skip
    lines = _comparison([row]).to_markdown().splitlines()
    assert lines[0].count("|") == 12 and lines[1] == "|" + " --- |" * 11
    assert lines[2] == "| T2 | 4 | -1.25 | exact | 4.1235 | – | 7.000 | 3 | 17 | 12.35 | planned |"
    driven = _comparison([dataclasses.replace(row, arrival_time=8.12345, status="arrived")])
    assert driven.to_markdown().splitlines()[2].split(" | ")[5] == "8.123"


def test_the_csv_row_is_every_column_in_full_precision_and_none_empty():
    row = _row(3, "exact", position=(0.1, 2.0), path_length=1 / 3, arrival_time=None,
               ideal_time=2.5, tree_paths=1, tree_nodes=2, tree_edges=5, plan_time=1e-4,
               contacts=None)  # fmt: skip
    lines = _comparison([row]).to_csv().splitlines()
    assert lines[0] == ",".join(CSV_COLUMNS)
    assert lines[1] == f"3,0.1,2.0,exact,arrived,{1 / 3!r},,2.5,1,2,5,0.0001,"
    assert len(lines) == 2


# --- one row planned and driven -------------------------------------------------------------

ONE_DISK = {
    "robot": {"start": [0, 0], "radius": 0.15},
    "goal": {"position": [4, 0]},
    "obstacles": [{"center": [2, 0], "radius": 0.5}],
}


def _around_one_disk(d: float, radius: float) -> float:
    """Shortest length around a disk of `radius` centred between two points `2 d` apart:
    two tangents and the arc between their touching points."""
    return 2 * math.sqrt(d * d - radius * radius) + radius * (math.pi - 2 * math.acos(radius / d))


@pytest.fixture
def scenario():
    return parse_scenario(ONE_DISK, "one.toml")


@pytest.fixture
def timed(monkeypatch):
    """planner.plan with the planning times taken in turn from a list, and a tree of
    3 paths, 7 nodes and 11 edges; the calls are counted."""
    real = planner.plan
    state = SimpleNamespace(times=[], calls=0)

    def plan(*args, **kwargs):
        result = real(*args, **kwargs)
        tree = SearchTree.deferred(lambda: None, nodes=7, edges=11, paths=3)
        state.calls += 1
        return dataclasses.replace(result, plan_time=state.times.pop(0), tree=tree)

    monkeypatch.setattr(planner, "plan", plan)
    return state


@pytest.mark.parametrize(
    ("times", "fastest"),
    [([0.5], 0.5), ([0.5, 0.2], 0.2), ([0.1, 0.3, 0.2], 0.1), ([0.4, 0.3, 0.2], 0.2),
     ([0.3, 0.1, 0.2, 0.4], 0.1)],
)  # fmt: skip
def test_the_planning_time_is_the_fastest_of_the_repeats(scenario, timed, times, fastest):
    timed.times = list(times)
    row = _compare_row(_RowTask(scenario, 4, "exact", len(times), simulate=False))
    assert row.plan_time == fastest and timed.calls == len(times)
    assert (row.tree_paths, row.tree_nodes, row.tree_edges) == (3, 7, 11)
    assert row.target == 4 and row.method == "exact" and row.status == "planned"
    assert row.position == (4.0, 0.0)
    assert row.arrival_time is row.ideal_time is row.contacts is None


def test_the_path_length_is_the_closed_form_around_the_disk(scenario):
    row = _compare_row(_RowTask(scenario, 1, "exact", 1, simulate=False))
    radius = 0.5 + 0.15 + scenario.planner.clearance
    assert row.path_length == pytest.approx(_around_one_disk(2.0, radius), abs=1e-6)
    assert row.cruise_speed == pytest.approx(scenario.robot.speed)
    assert row.warnings == ()


def test_a_driven_row_takes_status_times_contacts_and_warnings_from_the_run(scenario, monkeypatch):
    result = SimpleNamespace(
        status="collided", arrival_time=None, ideal_time=6.25, contacts=[object()] * 3,
        warnings=("cut",),
    )  # fmt: skip
    monkeypatch.setattr(sim.core.runner, "run", lambda scenario, plan: result)
    row = _compare_row(_RowTask(scenario, 1, "tangent-graph", 1, simulate=True))
    assert (row.status, row.arrival_time, row.ideal_time, row.contacts) == (
        "collided", None, 6.25, 3
    )  # fmt: skip
    assert row.warnings == ("cut",)
    result.status, result.arrival_time, result.contacts = "arrived", 7.5, []
    row = _compare_row(_RowTask(scenario, 1, "tangent-graph", 1, simulate=True))
    assert (row.status, row.arrival_time, row.contacts) == ("arrived", 7.5, 0)


def test_a_plan_s_warnings_are_what_its_reference_would_meet_undriven():
    short = parse_scenario({**ONE_DISK, "sim": {"max_time": 2.0}}, "one.toml")
    (warning,) = _compare_row(_RowTask(short, 1, "exact", 1, simulate=False)).warnings
    assert "beyond sim.max_time 2 s" in warning


def test_a_path_of_more_reference_points_than_allowed_is_refused_before_driving():
    tight = parse_scenario({**ONE_DISK, "planner": {"max_reference_points": 10}}, "one.toml")
    with pytest.raises(LimitError, match=r"DDA points .* more than the limit of 10"):
        _compare_row(_RowTask(tight, 1, "exact", 1, simulate=False))
