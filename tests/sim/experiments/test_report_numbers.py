"""The report's numbers for hand-made rows: the summary and BARN tables' cells, the CSV's
contact columns, the worst worlds and the order and names of the kinds of run."""

from __future__ import annotations

import csv
import io
import json
import re

import pytest

from sim.experiments.sweep import ERROR, MethodSummary
from sim.experiments.writers.report import (
    ALL_WORLDS,
    _barn_section,
    _ordered_kinds,
    _summary,
    _summary_row,
    kinds_of,
    report_csv,
    worst_worlds,
)

STYLE = ("#123456", "o")


def _cells(row: str) -> list[str]:
    """The text of each cell of one HTML table row."""
    return [re.sub(r"<[^>]*>", "", cell) for cell in re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", row)]


def _run(world, method="exact", status="arrived", **values):
    return {"id": f"{world}#{method}", "world": world, "method": method, "status": status,
            **values}  # fmt: skip


# --- the worst worlds ---------------------------------------------------------------------------


def test_the_worst_worlds_fail_most_then_are_longest_over_exact_then_come_first_by_name():
    records = [
        _run("a", planned_length=2.0), _run("a", "tangent-graph", planned_length=3.0),
        _run("b", planned_length=2.0), _run("b", "tangent-graph", planned_length=2.2),
        _run("c", planned_length=1.0, status="collided"),
        _run("c", "tangent-graph", planned_length=1.0),
        _run("d", status="no_path"), _run("d", "tangent-graph", status=ERROR),
        _run("e", planned_length=4.0), _run("e", "tangent-graph", planned_length=6.0),
        _run("f", planned_length=2.0),
    ]  # fmt: skip
    # d: 2 failed; c: 1; then by ratio a 1.5 = e 1.5 (by name), b 1.1, f 1.0
    assert worst_worlds(records, ALL_WORLDS) == ["d", "c", "a", "e", "b", "f"]
    assert worst_worlds(records, 3) == ["d", "c", "a"]
    assert worst_worlds(records, 0) == [] and worst_worlds(records, -2) == []
    assert worst_worlds(records, 99) == ["d", "c", "a", "e", "b", "f"]


def test_a_run_without_a_length_ratio_counts_as_no_longer_than_exact():
    # Both worlds failed once; b's failed run was 1.5 times exact's length, a's has none.
    records = [_run("a", status="no_path"), _run("b", planned_length=2.0),
               _run("b", "tangent-graph", status="timeout", planned_length=3.0)]  # fmt: skip
    assert worst_worlds(records, ALL_WORLDS) == ["b", "a"]


def test_a_ratio_below_one_does_not_hide_a_longer_one():
    records = [_run("a", planned_length=2.0), _run("a", "tangent-graph", planned_length=1.5),
               _run("b", planned_length=2.0), _run("b", "tangent-graph", planned_length=1.0),
               _run("b", "shortest-distance", planned_length=2.5)]  # fmt: skip
    assert worst_worlds(records, ALL_WORLDS) == ["b", "a"]


# --- the summary table --------------------------------------------------------------------------


def test_a_summary_row_shows_each_number_at_its_precision():
    summary = MethodSummary(
        "exact", 8, {"arrived": 5, "collided": 1, "timeout": 2}, 3, 9.0, 8.12349, 11.98765,
        length_ratio_mean=1.0004, length_ratio_max=1.25, plan_time_median=0.0012345,
        plan_time_p95=0.02, nav_metric_mean=None,
    )  # fmt: skip
    cells = _cells(_summary_row(summary, {"method": "exact"}, STYLE))
    assert cells == ["exact", "oracle:exact", "8", "62.5%", "1", "2", "0", "0", "3", "1.000",
                     "1.250", "8.123", "11.988", "1.2", "20.0", "–"]  # fmt: skip
    assert len(cells) == 16
    navigated = _cells(_summary_row(summary, {"method": "exact", "navigator": "dwa"}, STYLE))
    assert navigated[1] == "dwa"
    assert _cells(_summary_row(summary, {}, STYLE))[1] == "oracle:?"


def test_the_summary_groups_kinds_by_robot_and_metric_under_a_heading_each():
    records = [
        _run("a", robot="jackal", speed=2.0, metric_version=2024, arrival_time=4.0,
             nav_metric=0.25),
        _run("a", "tangent-graph", robot="jackal", speed=2.0, metric_version=2024,
             status="collided"),
        _run("a", robot="diffbot", speed=0.5, status=ERROR),
        _run("b", robot="diffbot", speed=0.5, arrival_time=6.0),
    ]  # fmt: skip
    kinds = ["J exact", "J tangent", "D exact", "D exact"]
    styles = {"D exact": STYLE, "J exact": STYLE, "J tangent": STYLE}
    table = _summary(records, kinds, styles)
    rows = table.split("<tr")[1:]
    assert _cells(rows[1]) == ["diffbot at 0.5 m/s"]
    # The error run does not name the kind's group: the run that ran does.
    assert _cells(rows[2])[:4] == ["D exact", "oracle:exact", "2", "50.0%"]
    assert _cells(rows[2])[7] == "1" and _cells(rows[2])[11] == "6.000"
    assert _cells(rows[3]) == ["jackal at 2 m/s · BARN metric 2024"]
    assert _cells(rows[4])[:4] == ["J exact", "oracle:exact", "1", "100.0%"]
    assert _cells(rows[4])[-1] == "0.250"
    assert _cells(rows[5])[:5] == ["J tangent", "oracle:tangent-graph", "1", "0.0%", "1"]
    assert len(rows) == 6 and 'colspan="16"' in rows[1]


# --- the BARN table -----------------------------------------------------------------------------


def _barn(world, status, time=None, metric=None, **values):
    return {"barn": {"world": world}, "world": f"world_{world}", "status": status,
            "arrival_time": time, "nav_metric": metric, "robot": "jackal", "navigator": "dwa",
            "speed": 2.0, "metric_version": 2024, **values}  # fmt: skip


def test_the_barn_table_rates_time_and_metric_are_the_challenge_s_counted_by_hand():
    records = [
        _barn(0, "arrived", 10.0, 0.5), _barn(6, "arrived", 12.5, 0.25), _barn(6, "collided"),
        _barn(12, "no_path"), _barn(0, "arrived", 7.0, 0.125, speed=1.25),
        _run("plain", arrival_time=1.0), _barn(18, "arrived", metric_version=None),
    ]  # fmt: skip
    section = _barn_section(records)
    rows = section.split("<tr>")[2:]
    assert len(rows) == 2
    assert _cells(rows[0]) == ["jackal", "dwa", "2.00", "2024", "3", "4", "0.500", "0.250",
                               "0.250", "11.25", "0.1875"]  # fmt: skip
    assert _cells(rows[1]) == ["jackal", "dwa", "1.25", "2024", "1", "1", "1.000", "0.000",
                               "0.000", "7.00", "0.1250"]  # fmt: skip
    assert _barn_section([_run("plain")]) == ""
    assert _barn_section([_barn(0, "arrived", metric_version=None)]) == ""


# --- the CSV and the kinds of run ---------------------------------------------------------------


def test_the_csv_counts_contacts_and_places_the_earliest():
    contacts = [{"time": 3.0, "point": [1.0, 2.0, 0]}, {"time": 1.5, "point": [-1.0, 0.5, 0]},
                {"time": 2.0, "point": [9.0, 9.0, 0]}]  # fmt: skip
    records = [
        _run("a", planned_length=2.0, contacts=contacts, status="collided"),
        _run("a", "tangent-graph", planned_length=3.0, contacts=[]),
        _run("b", "tangent-graph", planned_length=3.0, contacts=[{"point": [4.0, 5.0, 0]}]),
    ]  # fmt: skip
    rows = list(csv.DictReader(io.StringIO(report_csv(records))))
    got = [(r["contacts"], r["first_contact_time"], r["first_contact_x"], r["first_contact_y"],
            r["length_over_exact"]) for r in rows]  # fmt: skip
    assert got == [("3", "1.5", "-1.0", "0.5", "1.0"), ("0", "", "", "", "1.5"),
                   ("1", "", "4.0", "5.0", "")]  # fmt: skip


def test_the_metric_version_names_the_kind_only_when_runs_hold_several():
    one = [_run("a", metric_version=2024), _run("a", "tangent-graph", metric_version=2024)]
    assert kinds_of(one) == ["exact", "tangent-graph"]
    several = [*one, _run("b", metric_version=2022), _run("c", metric_version=None),
               _run("d", status=ERROR, metric_version=2030)]  # fmt: skip
    assert kinds_of(several) == [
        "exact · metric 2024", "tangent-graph · metric 2024", "exact · metric 2022",
        "exact · metric –", "exact · metric 2030",
    ]  # fmt: skip
    with_error = [*one, _run("d", status=ERROR, metric_version=2022)]
    assert kinds_of(with_error) == ["exact", "tangent-graph", "exact"]


def _read_back(records):
    """`records` as a results file gives them: each string its own object, read from JSON."""
    return [json.loads(json.dumps(record)) for record in records]


def test_the_metric_version_names_the_kind_for_two_versions_among_runs_read_from_a_file():
    records = _read_back([_run("a", metric_version=2024),
                          _run("b", status="timeout", metric_version=2022),
                          _run("c", status=ERROR, metric_version=2030)])  # fmt: skip
    assert kinds_of(records) == ["exact · metric 2024", "exact · metric 2022",
                                 "exact · metric 2030"]  # fmt: skip
    one = _read_back([_run("a", metric_version=2024), _run("c", status=ERROR, metric_version=2022)])
    assert kinds_of(one) == ["exact", "exact"]
    only_errors = _read_back([_run("a", status=ERROR, metric_version=2024)])
    assert kinds_of(only_errors) == ["exact"]


def test_a_kind_is_placed_and_summarised_by_a_run_that_ran_when_read_from_a_file():
    records = _read_back(
        [
            _run("a", "exact", status=ERROR, navigator="first-error"),
            _run("b", "exact", robot="z", speed=1.0, navigator="dwa", arrival_time=2.0),
            _run("c", "tangent-graph", robot="m", speed=1.0, arrival_time=3.0),
        ]
    )
    assert _ordered_kinds(records, ["x", "x", "y"]) == ["y", "x"]
    table = _summary(records, ["x", "x", "y"], {"x": STYLE, "y": STYLE})
    named = {_cells(row)[0]: _cells(row)[1] for row in table.split("<tr")[1:] if "<td" in row}
    assert named["x"] == "dwa"
    # A run that timed out is a run that ran.
    timed_out = _read_back(
        [
            _run("a", "exact", status="timeout", navigator="first"),
            _run("b", "exact", navigator="second", arrival_time=2.0),
        ]
    )
    table = _summary(timed_out, ["x", "x"], {"x": STYLE})
    named = {_cells(row)[0]: _cells(row)[1] for row in table.split("<tr")[1:] if "<td" in row}
    assert named["x"] == "first"


def test_kinds_are_ordered_by_robot_speed_metric_then_method_then_name():
    records = [
        _run("a", "exact", robot="b", speed=1.0),
        _run("a", "zeta", robot="a", speed=2.0),
        _run("a", "tangent-graph", robot="a", speed=2.0),
        _run("a", "exact", robot="a", speed=2.0, metric_version=2022),
        _run("a", "exact", robot="a", speed=2.0, metric_version=2024),
        _run("a", "alpha", robot="a", speed=2.0),
        _run("a", "shortest-distance", robot="a", speed=0.5),
        _run("a", "exact", robot="a", speed="fast"),
        _run("a", "exact"),
    ]  # fmt: skip
    kinds = [f"k{n}" for n in range(len(records))]
    assert _ordered_kinds(records, kinds) == [
        "k8", "k7", "k6", "k2", "k5", "k1", "k3", "k4", "k0",
    ]  # fmt: skip


def test_a_kind_is_placed_by_a_run_that_ran_not_by_its_error():
    records = [_run("a", "exact", status=ERROR, robot="z", speed=1.0),
               _run("b", "exact", robot="a", speed=1.0),
               _run("c", "tangent-graph", robot="m", speed=1.0)]  # fmt: skip
    assert _ordered_kinds(records, ["x", "x", "y"]) == ["x", "y"]
    assert _ordered_kinds(records[:1] + records[2:], ["x", "y"]) == ["y", "x"]


@pytest.mark.parametrize("speed", [1, 1.0])
def test_an_integer_speed_orders_as_its_float(speed):
    records = [_run("a", robot="a", speed=speed), _run("a", "tangent-graph", robot="a",
                                                        speed=0.5)]  # fmt: skip
    assert _ordered_kinds(records, ["one", "half"]) == ["half", "one"]


def test_a_timeless_contact_is_the_first_but_not_before_an_earlier_one_at_zero():
    records = [
        _run("a", contacts=[{"time": 0.0, "point": [1.0, 1.0, 0]}, {"point": [2.0, 2.0, 0]}]),
        _run("b", contacts=[{"time": 0.5, "point": [1.0, 1.0, 0]}, {"point": [2.0, 2.0, 0]}]),
    ]
    rows = list(csv.DictReader(io.StringIO(report_csv(records))))
    assert [(r["first_contact_time"], r["first_contact_x"]) for r in rows] == [
        ("0.0", "1.0"), ("", "2.0")
    ]  # fmt: skip


def test_a_row_without_a_status_counts_as_failed_among_the_worst():
    records = [_run("a"), _run("b"), {"id": "b#tangent-graph", "method": "tangent-graph"}]
    assert worst_worlds(records, ALL_WORLDS) == ["b", "a"]


def test_a_kind_is_placed_by_its_first_run_that_did_not_error_whatever_its_status():
    for status in ("timeout", "no_path", "arrived", "collided"):
        records = [_run("a", "exact", status=status, robot="a", speed=1.0),
                   _run("b", "exact", robot="z", speed=1.0),
                   _run("c", "tangent-graph", robot="m", speed=1.0)]  # fmt: skip
        assert _ordered_kinds(records, ["x", "x", "y"]) == ["x", "y"], status


def test_a_run_without_a_metric_version_sorts_before_one_with_any_version():
    records = [_run("a", "tangent-graph", metric_version=0), _run("a", "exact")]
    assert _ordered_kinds(records, ["zero", "none"]) == ["none", "zero"]
    records = [_run("a", metric_version=2022), _run("a")]
    assert _ordered_kinds(records, ["a", "b"]) == ["b", "a"]


def test_the_summary_names_each_kind_s_navigator_by_its_first_run_that_ran():
    records = [
        _run("a", status=ERROR, navigator="first-error"),
        _run("a", status="collided", navigator="dwa"),
        _run("b", navigator="replan:exact", arrival_time=2.0),
    ]
    table = _summary(records, ["k", "k", "k"], {"k": STYLE})
    rows = table.split("<tr")[1:]
    assert _cells(rows[2])[:3] == ["k", "dwa", "3"]


def test_the_summary_s_headings_put_the_two_names_left():
    heads = _summary([_run("a", arrival_time=1.0)], ["k"], {"k": STYLE}).split("</tr>")[0]
    assert heads.count("<th class=l>") == 2
    assert "<th class=l>kind of run</th><th class=l>navigator</th><th>runs</th>" in heads


def test_planning_times_are_in_milliseconds():
    summary = MethodSummary("exact", 1, {"arrived": 1}, 0, 1.0, 1.0, 1.0,
                            plan_time_median=0.1, plan_time_p95=0.25)  # fmt: skip
    cells = _cells(_summary_row(summary, {"method": "exact"}, STYLE))
    assert cells[13:15] == ["100.0", "250.0"]
