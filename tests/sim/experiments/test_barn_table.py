"""The BARN tables' numbers for hand-counted rows: per-world and per-kind success,
collision and timeout rates, the average time and metric, and the navigation means."""

from __future__ import annotations

import re

import pytest

from sim.experiments.challenge import navigation_table, summarize, summary_table, world_table


def _row(world, status, time=None, metric=None, **extra):
    row = {"barn": {"world": world}, "status": status, "arrival_time": time,
           "nav_metric": metric, "robot": "jackal", "navigator": "dwa", "speed": 2.0,
           "metric_version": 2024}  # fmt: skip
    return row | extra


def _cells(table: str) -> dict[str, list[str]]:
    return {line.split()[0]: line.split()[1:] for line in table.splitlines()[1:]}


def test_each_world_s_rates_time_and_metric_are_its_own_counted_by_hand():
    rows = [
        _row(100, "arrived", 12.0, 0.25), _row(12, "collided", metric=None),
        _row(12, "arrived", 7.0, 0.5), _row(12, "arrived", 9.5, 0.75),
        _row(12, "timeout"), _row(100, "error"), _row(100, "arrived", 13.0, 0.5),
        _row(3, "collided"),
    ]  # fmt: skip
    table = world_table(rows)
    lines = table.splitlines()
    assert lines[0].split() == ["world", "runs", "success", "collided", "timeout", "time",
                                "[s]", "metric"]  # fmt: skip
    # Worlds in the order of their numbers, not of their names or their rows.
    assert [line.split()[0] for line in lines[1:]] == ["world_3", "world_12", "world_100"]
    cells = _cells(table)
    assert cells["world_3"] == ["1", "0.00", "1.00", "0.00", "-", "0.0000"]
    assert cells["world_12"] == ["4", "0.50", "0.25", "0.25", "8.25", "0.3125"]
    assert cells["world_100"] == ["3", "0.67", "0.00", "0.33", "12.50", "0.2500"]
    assert len({len(line) for line in lines}) == 1


def test_every_status_but_arrived_and_collided_is_a_timeout():
    rows = [_row(0, s) for s in ("no_path", "error", "timeout", "lost")] + [{"barn": {"world": 0}}]
    assert _cells(world_table(rows))["world_0"] == ["5", "0.00", "0.00", "1.00", "-", "0.0000"]


def test_kinds_of_run_are_summarised_apart_in_the_order_they_first_appear():
    rows = [
        _row(0, "arrived", 10.0, 0.5),
        _row(0, "arrived", 20.0, 0.5, navigator=None, method="exact"),
        _row(6, "collided"),
        _row(0, "arrived", 30.0, 0.5, speed=1.0),
        _row(6, "arrived", 40.0, 0.5, metric_version=2022),
        _row(0, "timeout", robot="diffbot"),
        _row(0, "arrived", 50.0, 0.5, navigator="", method="exact"),
        _row(12, "arrived", 60.0, 0.5),
    ]
    kinds = [(s.robot, s.navigator, s.speed, s.metric_version, s.runs, s.worlds)
             for s in summarize(rows)]  # fmt: skip
    assert kinds == [
        ("jackal", "dwa", 2.0, 2024, 3, 3),
        ("jackal", "oracle:exact", 2.0, 2024, 2, 1),
        ("jackal", "dwa", 1.0, 2024, 1, 1),
        ("jackal", "dwa", 2.0, 2022, 1, 1),
        ("diffbot", "dwa", 2.0, 2024, 1, 1),
    ]
    dwa, oracle, *_ = summarize(rows)
    assert (dwa.success_rate, dwa.collision_rate, dwa.timeout_rate) == pytest.approx(
        (2 / 3, 1 / 3, 0.0)
    )
    assert dwa.average_time == pytest.approx(35.0)
    assert dwa.average_metric == pytest.approx(1.0 / 3)
    assert oracle.average_time == pytest.approx(35.0) and oracle.success_rate == 1.0


def test_the_navigation_means_skip_runs_that_did_not_measure_them():
    extra = [
        {"cycle_time_mean": 0.010, "cycle_time_p99": 0.030, "near_obstacle_share": 0.2,
         "speed_smoothness": 1.0, "replans": 3, "map_error": {"missed": 2, "invented": 5}},
        {"cycle_time_mean": 0.020, "cycle_time_p99": 0.050, "near_obstacle_share": 0.0,
         "speed_smoothness": 0.0, "replans": 0, "map_error": {"missed": 0, "invented": 0}},
        {"cycle_time_mean": None, "map_error": None},
        {},
    ]  # fmt: skip
    (summary,) = summarize([_row(0, "arrived", 5.0, 1.0, **e) for e in extra])
    assert summary.cycle_time == pytest.approx(0.015)
    assert summary.cycle_time_p99 == pytest.approx(0.040)
    assert summary.near_obstacle_share == pytest.approx(0.1)
    assert summary.speed_smoothness == pytest.approx(0.5)
    assert summary.replans == pytest.approx(1.5)
    assert (summary.map_missed, summary.map_invented) == pytest.approx((1.0, 2.5))
    (bare,) = summarize([_row(0, "arrived", 5.0, 1.0)])
    assert bare.cycle_time is bare.cycle_time_p99 is bare.near_obstacle_share is None
    assert bare.speed_smoothness is bare.replans is bare.map_missed is bare.map_invented is None

    line = navigation_table([summary, bare]).splitlines()
    assert line[0].split()[:5] == ["robot", "navigator", "m/s", "cycle", "[ms]"]
    assert line[1].split() == ["jackal", "dwa", "2", "15", "40", "0.100", "0.500", "1.5", "1.0",
                               "2.5"]  # fmt: skip
    assert line[2].split() == ["jackal", "dwa", "2", *["-"] * 7]


def test_the_summary_table_shows_each_rate_time_and_metric_at_its_precision():
    rows = [
        _row(0, "arrived", 7.0, 0.123456),
        _row(6, "collided"),
        _row(12, "timeout"),
        _row(0, "arrived", 8.0, 0.5, speed=None, robot="diffbot", cycle_time_mean=0.00123),
    ]
    jackal, diffbot = summarize(rows)
    lines = summary_table([jackal, diffbot], width=None).splitlines()
    assert lines[1].split() == ["robot", "navigator", "m/s", "metric", "worlds", "runs",
                                "success", "collision", "timeout", "time", "[s]", "metric",
                                "cycle", "[ms]"]  # fmt: skip
    assert lines[2].split() == ["jackal", "dwa", "2", "2024", "3", "3", "0.333", "0.333",
                                "0.333", "7.00", "0.0412", "-"]  # fmt: skip
    assert lines[3].split() == ["diffbot", "dwa", "-", "2024", "1", "1", "1.000", "0.000",
                                "0.000", "8.00", "0.5000", "1.23"]  # fmt: skip
    without_cycle = summary_table([jackal], width=None).splitlines()
    assert "cycle" not in without_cycle[1] and len(without_cycle) == 3


def _left_out_in_turn(summaries) -> list[str]:
    """The columns the summary table leaves out as its width shrinks, in that order."""
    full = max(map(len, summary_table(summaries, width=None).splitlines()))
    order: list[str] = []
    for width in range(full, 0, -1):
        table = summary_table(summaries, width=width)
        note = re.search(r"left out to fit (\d+) characters: (.*); --wide", table)
        if width == full:
            assert note is None
            continue
        assert note is not None and int(note[1]) == width
        assert all(len(line) <= width for line in table.splitlines()[:-1]) or width < 20
        order += [head for head in note[2].split(", ") if head not in order]
    return order


def test_the_narrower_the_table_the_more_columns_go_least_telling_first():
    (plain,) = summarize([_row(0, "arrived", 7.0, 0.5)])
    assert _left_out_in_turn([plain]) == [
        "worlds", "runs", "metric", "average time [s]", "average metric", "rate timeout",
        "rate collision", "rate success", "m/s",
    ]  # fmt: skip
    (timed,) = summarize([_row(0, "arrived", 7.0, 0.5, cycle_time_mean=0.01)])
    assert _left_out_in_turn([timed]) == [
        "worlds", "runs", "metric", "cycle [ms]", "average time [s]", "average metric",
        "rate timeout", "rate collision", "rate success", "m/s",
    ]  # fmt: skip


def _under(lines, head, value, right):
    """Whether `value` stands under the heading `head` in every row, flush right or left."""
    start = lines[0].index(head) if head in lines[0] else lines[1].index(head)
    width = len(head)
    cell = value.rjust(width) if right else value.ljust(width)
    return all(line[start : start + width] == cell for line in lines if value in line)


def test_names_stand_flush_left_and_numbers_flush_right():
    rows = [_row(3, "collided"), _row(12, "arrived", 5.0, 0.5, navigator="oracle:exact")]
    world = world_table(rows).splitlines()
    assert _under(world, "runs", "1", right=True)
    assert world[1].startswith("world_3 ")
    summaries = summarize(rows)
    summary = summary_table(summaries, width=None).splitlines()
    assert _under(summary[1:], "navigator", "dwa", right=False)
    assert _under(summary[1:], "runs", "1", right=True)
    navigation = navigation_table(summaries).splitlines()
    assert _under(navigation, "navigator", "dwa", right=False)
    assert _under(navigation, "m/s", "2", right=True)
    assert _under(navigation, "replans", "-", right=True)
