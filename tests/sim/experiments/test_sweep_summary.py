"""The sweep summary's numbers for hand-made rows: statuses, contacts, arrival statistics
against a percentile written here, length over exact's, planning times and the metric."""

from __future__ import annotations

import json
import math
import re

import pytest

from sim.experiments.sweep import (
    ERROR,
    MethodSummary,
    length_ratio_list,
    length_ratios,
    summarize,
    summary_table,
)


def _percentile(values, q):
    """The q-th percentile with linear interpolation between the closest ranks."""
    ordered = sorted(values)
    position = (len(ordered) - 1) * q / 100
    low = math.floor(position)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (position - low)


def _run(world, method="exact", status="arrived", **values):
    return {"id": f"{world}#{method}", "world": world, "method": method, "status": status,
            **values}  # fmt: skip


def test_the_percentile_here_is_the_textbook_one():
    assert _percentile([1, 2, 3, 4, 10], 50) == 3
    assert _percentile([1, 2, 3, 4, 10], 95) == pytest.approx(4 + 0.8 * 6)
    assert _percentile([7], 95) == 7


ARRIVALS = [4.0, 1.0, 9.0, 2.5, 6.0, 3.0]
PLAN_TIMES = [0.004, 0.001, 0.010, 0.002]


@pytest.fixture
def records():
    rows = [
        _run(f"w{k}", arrival_time=t, contacts=[{}] * (k % 3), planned_length=2.0 + k,
             plan_time_s=PLAN_TIMES[k] if k < len(PLAN_TIMES) else None,
             nav_metric=0.1 * k if k % 2 else None)
        for k, t in enumerate(ARRIVALS)
    ]  # fmt: skip
    rows += [
        _run("w6", status="collided", arrival_time=99.0, contacts=[{}], planned_length=1.0),
        _run("w7", status="timeout", arrival_time=None, contacts=None),
        _run("w8", status="no_path", planned_length=None),
    ]
    tangent = [
        _run("w0", "tangent-graph", planned_length=3.0, arrival_time=5.0, plan_time_s=0.5),
        _run("w1", "tangent-graph", status=ERROR),
        _run("w2", "tangent-graph", status="collided", planned_length=8.0),
        _run("w8", "tangent-graph", status="no_path", planned_length=None, plan_time_s=0.25),
        _run("w9", "tangent-graph", status="timeout", planned_length=2.0),
    ]
    return rows + tangent


def test_each_method_counts_its_statuses_contacts_and_arrival_times(records):
    exact, tangent = summarize(records)
    assert (exact.method, exact.runs, tangent.method, tangent.runs) == (
        "exact", 9, "tangent-graph", 5
    )  # fmt: skip
    assert exact.statuses == {"arrived": 6, "collided": 1, "timeout": 1, "no_path": 1}
    assert tangent.statuses == {"arrived": 1, ERROR: 1, "collided": 1, "no_path": 1,
                                "timeout": 1}  # fmt: skip
    assert exact.contacts == 0 + 1 + 2 + 0 + 1 + 2 + 1 and tangent.contacts == 0
    # The collided run's arrival time is not an arrival.
    assert exact.arrival_mean == pytest.approx(sum(ARRIVALS) / len(ARRIVALS))
    assert exact.arrival_median == pytest.approx(_percentile(ARRIVALS, 50))
    assert exact.arrival_p95 == pytest.approx(_percentile(ARRIVALS, 95))
    assert tangent.arrival_mean == tangent.arrival_median == tangent.arrival_p95 == 5.0
    assert exact.success_rate == pytest.approx(6 / 9) and tangent.rate(ERROR) == 0.2
    assert exact.rate("timeout") == pytest.approx(1 / 9) and exact.rate("lost") == 0.0


def test_planning_times_and_the_metric_cover_only_the_runs_that_have_them(records):
    exact, tangent = summarize(records)
    assert exact.plan_time_median == pytest.approx(_percentile(PLAN_TIMES, 50))
    assert exact.plan_time_p95 == pytest.approx(_percentile(PLAN_TIMES, 95))
    assert tangent.plan_time_median == pytest.approx(0.375)
    assert tangent.plan_time_p95 == pytest.approx(0.25 + 0.95 * 0.25)
    assert exact.nav_metric_mean == pytest.approx((0.1 + 0.3 + 0.5) / 3)
    assert tangent.nav_metric_mean is None


def test_lengths_are_over_exact_s_on_the_same_world_where_both_found_a_path(records):
    ratios = length_ratio_list(records)
    exact_lengths = {f"w{k}": 2.0 + k for k in range(6)} | {"w6": 1.0}
    expected = [1.0] * 7 + [None, None] + [3.0 / 2.0, None, 8.0 / 4.0, None, None]
    assert ratios == pytest.approx(expected)
    by_id = length_ratios(records)
    assert by_id == pytest.approx(
        {f"{w}#exact": 1.0 for w in exact_lengths} | {"w0#tangent-graph": 1.5,
                                                       "w2#tangent-graph": 2.0}
    )  # fmt: skip
    exact, tangent = summarize(records)
    assert (exact.length_ratio_mean, exact.length_ratio_max) == (1.0, 1.0)
    assert tangent.length_ratio_mean == pytest.approx(1.75)
    assert tangent.length_ratio_max == pytest.approx(2.0)


def test_a_zero_length_is_no_reference_and_has_no_ratio():
    rows = [
        _run("w", planned_length=0.0),
        _run("w", "tangent-graph", planned_length=2.0),
        _run("v", planned_length=2.0),
        _run("v", "tangent-graph", planned_length=0.0),
    ]
    assert length_ratio_list(rows) == [None, None, 1.0, None]


def test_each_robot_and_speed_is_its_own_reference():
    rows = [
        _run("w", planned_length=2.0, robot="a", speed=1.0, arrival_time=1.0),
        _run("w", planned_length=4.0, robot="a", speed=2.0, arrival_time=1.0),
        _run("w", "tangent-graph", planned_length=5.0, robot="a", speed=2.0, arrival_time=1.0),
        _run("w", "tangent-graph", planned_length=5.0, robot="b", speed=1.0, arrival_time=1.0),
        {"id": "w#tangent-graph", "method": "tangent-graph", "planned_length": 3.0,
         "robot": "a", "speed": 1.0},
    ]  # fmt: skip
    assert length_ratio_list(rows) == [1.0, 1.0, 1.25, None, 1.5]
    assert [s.method for s in summarize(rows)] == [
        "exact · a 1 m/s", "exact · a 2 m/s", "tangent-graph · a 2 m/s",
        "tangent-graph · b 1 m/s", "tangent-graph · a 1 m/s",
    ]  # fmt: skip


def test_given_kinds_group_the_rows_and_must_be_one_per_row(records):
    kinds = ["odd" if k % 2 else "even" for k in range(len(records))]
    even, odd = summarize(records, kinds)
    assert (even.method, even.runs, odd.method, odd.runs) == ("even", 7, "odd", 7)
    with pytest.raises(ValueError, match="need one per record, got 2 for 14"):
        summarize(records, ["a", "b"])


def test_no_runs_is_a_rate_of_zero():
    empty = MethodSummary("x", 0, {}, 0, None, None, None)
    assert empty.success_rate == 0.0 and empty.rate("collided") == 0.0
    none_arrived = MethodSummary("x", 4, {"collided": 3, "timeout": 1}, 0, None, None, None)
    assert none_arrived.success_rate == 0.0 and none_arrived.rate("no_path") == 0.0
    assert none_arrived.rate("collided") == 0.75


def test_rows_read_from_json_find_their_reference_as_written_ones_do(records):
    assert length_ratio_list(json.loads(json.dumps(records))) == length_ratio_list(records)
    assert length_ratio_list(json.loads(json.dumps(records)))[7:] == pytest.approx(
        [None, None, 1.5, None, 2.0, None, None]
    )


def test_the_table_shows_each_number_at_its_precision(records):
    exact, tangent = summarize(records)
    lines = summary_table([exact, tangent], width=None).splitlines()
    assert lines[0].split() == ["arrival", "[s]", "length/exact", "plan", "[ms]", "nav"]
    assert lines[1].split() == [
        "method", "runs", "arrived", "collided", "timeout", "no_path", "error", "success",
        "contacts", "mean", "median", "p95", "mean", "max", "median", "p95", "metric",
    ]  # fmt: skip
    mean = sum(ARRIVALS) / len(ARRIVALS)
    assert lines[2].split() == [
        "exact", "9", "6", "1", "1", "1", "0", "66.7%", "7", f"{mean:.3f}",
        f"{_percentile(ARRIVALS, 50):.3f}", f"{_percentile(ARRIVALS, 95):.3f}", "1.000",
        "1.000", f"{1e3 * _percentile(PLAN_TIMES, 50):.1f}",
        f"{1e3 * _percentile(PLAN_TIMES, 95):.1f}", f"{0.3:.3f}",
    ]  # fmt: skip
    assert lines[3].split() == [
        "tangent-graph", "5", "1", "1", "1", "1", "1", "20.0%", "0", "5.000", "5.000",
        "5.000", "1.750", "2.000", "375.0", "487.5", "-",
    ]  # fmt: skip
    assert "metric" not in summary_table([tangent], width=None)


def _left_out_at_each_width(summaries) -> list[list[str]]:
    """The columns the table leaves out at each width, from the full one down to where
    only the three kept columns stay."""
    full = max(map(len, summary_table(summaries, width=None).splitlines()))
    found = []
    for width in range(full, 29, -1):
        table = summary_table(summaries, width=width)
        note = re.search(
            r"left out to fit (\d+) characters: (.*); --wide", " ".join(table.splitlines())
        )
        if width == full:
            assert note is None
            continue
        assert note is not None and int(note[1]) == width
        assert all(len(line) <= width for line in table.splitlines())
        found.append(note[2].split(", "))
    return found


def _first_to_go(summaries, order):
    """Each width leaves out the first columns of `order`, and the narrowest all of them."""
    every = _left_out_at_each_width(summaries)
    for heads in every:
        assert set(heads) == set(order[: len(heads)]), heads
    assert set(every[-1]) == set(order)


def test_the_narrower_the_table_the_more_columns_go_least_telling_first():
    rows = [_run("w0", arrival_time=1.0), _run("w1", status="collided"),
            _run("w2", status="no_path")]  # fmt: skip
    _first_to_go(summarize(rows), [
        "plan [ms] p95", "length/exact max", "arrival [s] p95", "arrival [s] mean", "arrived",
        "contacts", "error", "plan [ms] median", "length/exact mean", "arrival [s] median",
        "no_path", "timeout", "collided",
    ])  # fmt: skip
    _first_to_go(summarize([_run("w0", arrival_time=1.0, nav_metric=0.5)]), [
        "plan [ms] p95", "length/exact max", "arrival [s] p95", "arrival [s] mean", "arrived",
        "contacts", "error", "no_path", "plan [ms] median", "length/exact mean",
        "arrival [s] median", "nav metric", "timeout", "collided",
    ])  # fmt: skip
