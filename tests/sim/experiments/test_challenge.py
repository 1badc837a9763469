"""The BARN challenge as its run.py runs it: the verdict, clock and metric against a replay of
the script's loop on the run's own trace, the metric versions, world selection, repeated
runs, and rows that always name what ran."""

from __future__ import annotations

import importlib.util
import json
import math
import sys

import numpy as np
import pytest

from sim.cli import main
from sim.experiments.challenge import (
    StartJitter,
    barn_jobs,
    check_record,
    select_worlds,
    summarize,
    summary_table,
    world_table,
)
from sim.experiments.sweep import SweepError, sweep
from sim.experiments.worlds.barn import TEST_SPLIT, BarnProtocol, bundled_worlds
from tests import ROOT

_spec = importlib.util.spec_from_file_location("barn_replay", ROOT / "tools/barn/replay.py")
replay_tool = importlib.util.module_from_spec(_spec)
sys.modules["barn_replay"] = replay_tool  # a dataclass looks its module up
_spec.loader.exec_module(replay_tool)

WORLDS = bundled_worlds()


def _cases():
    """Five runs: two at the Jackal's speed, one slow enough that the metric is below its
    ceiling, one under the 2022 metric, one with a jittered start."""
    yield pytest.param(0, 2.0, 2024, None, id="world_0 at 2 m/s")
    yield pytest.param(249, 2.0, 2024, None, id="world_249 at 2 m/s")
    yield pytest.param(100, 0.45, 2024, None, id="world_100 at 0.45 m/s")
    yield pytest.param(220, 0.3, 2022, None, id="world_220 at 0.3 m/s, 2022")
    yield pytest.param(0, 1.0, 2024, StartJitter(0.08, 0.1, seed=3), id="world_0 jittered")


@pytest.mark.parametrize(("world", "speed", "version", "jitter"), _cases())
def test_the_verdict_clock_and_metric_are_run_py_s_replayed_on_the_trace(
    world, speed, version, jitter
):
    (job,) = barn_jobs(
        WORLDS, [world], "exact", protocol=BarnProtocol(version), jitter=jitter,
        overrides={"robot.speed": speed},
    )  # fmt: skip
    scenario = job.world.load()
    result, times, positions = replay_tool.recorded_run(scenario)
    metric = scenario.metric
    again = replay_tool.replay(
        times, positions, [c.time for c in result.contacts], scenario.robot.start,
        scenario.goal.position, metric.optimal_time, metric.lower_clip,
    )  # fmt: skip
    assert {"arrived": "succeeded"}.get(result.status, result.status) == again.status
    assert result.clock_start == pytest.approx(again.start_time, abs=1e-12)
    if again.status == "succeeded":
        assert result.arrival_time == pytest.approx(again.time, abs=1e-12)
    assert result.nav_metric == pytest.approx(again.metric, abs=1e-12)
    # The formula itself, from the path file's length: t_opt = length / 2 m/s.
    t_opt = WORLDS[world].reference_length / 2.0
    lower = {2024: 2, 2022: 4}[version]
    if again.status == "succeeded":
        expected = t_opt / np.clip(result.arrival_time, lower * t_opt, 8 * t_opt)
        assert result.nav_metric == pytest.approx(expected, rel=1e-12)
    # The clock starts at the first 0.01 s poll at least 0.1 m from the start, from the
    # physics' own poses, and the time is a whole number of 0.1 s polls after it.
    index = times.index(result.clock_start)
    assert math.dist(positions[index], scenario.robot.start) >= 0.1
    earlier = [i for i, t in enumerate(times) if t <= result.clock_start - 0.01 + 1e-9]
    assert all(math.dist(positions[i], scenario.robot.start) < 0.1 for i in earlier)


def test_the_slow_run_scores_below_the_ceiling_and_the_fast_one_at_it():
    slow, fast = (
        barn_jobs(WORLDS, [100], "exact", overrides={"robot.speed": s})[0].world.load()
        for s in (0.45, 2.0)
    )
    slow_result, _, _ = replay_tool.recorded_run(slow)
    fast_result, _, _ = replay_tool.recorded_run(fast)
    assert 0.0 < slow_result.nav_metric < 0.5
    assert fast_result.nav_metric == 0.5


def test_the_2022_metric_halves_the_ceiling(tmp_path, capsys):
    scores = {}
    for version in (2024, 2022):
        out = tmp_path / f"{version}.jsonl"
        code = main([
            "barn", "--worlds", "0", "--metric", str(version), "--out", str(out),
            "--no-progress", "--workers", "1",
        ])  # fmt: skip
        assert code == 0
        (row,) = [json.loads(line) for line in out.read_text().splitlines()]
        assert row["metric_version"] == version and row["status"] == "arrived"
        scores[version] = row["nav_metric"]
    assert scores == {2024: 0.5, 2022: 0.25}
    printed = capsys.readouterr().out
    assert "world_0" in printed and "2022" in printed


@pytest.mark.parametrize(
    ("changed", "named"),
    [(["--robot", "diffbot"], "robot"), (["--metric", "2022"], "metric_version"),
     (["--set", "robot.speed=1.5"], "speed")],
)  # fmt: skip
def test_resume_refuses_the_runs_of_another_robot_speed_or_metric(tmp_path, capsys, changed, named):
    out = tmp_path / "r.jsonl"
    common = ["barn", "--worlds", "0", "--out", str(out), "--no-progress", "--workers", "1"]
    assert main(common) == 0
    before = out.read_bytes()
    capsys.readouterr()
    assert main([*common, "--resume", *changed]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1 and "Traceback" not in error
    assert f"cannot resume: its run world_0/run_0#exact was made with {named}" in error
    assert out.read_bytes() == before


def test_the_test_split_is_every_sixth_world():
    assert tuple(range(0, 295, 6)) == TEST_SPLIT and len(TEST_SPLIT) == 50
    assert select_worlds("test", range(300)) == list(TEST_SPLIT)
    assert select_worlds("all", [5, 1, 3]) == [1, 3, 5]
    assert select_worlds("3-5,1,3", range(10)) == [3, 4, 5, 1]


@pytest.mark.parametrize(
    ("selection", "message"),
    [("test", "50 worlds asked for are not in this set"), ("5-3", "runs backwards"),
     ("x", "indices such as")],
)  # fmt: skip
def test_a_selection_the_set_cannot_give_is_refused(selection, message, capsys, tmp_path):
    code = main(["barn", "--worlds", selection, "--out", str(tmp_path / "r.jsonl")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1
    assert not (tmp_path / "r.jsonl").exists()


def test_repeated_runs_need_something_that_makes_them_differ(capsys, tmp_path):
    out = tmp_path / "r.jsonl"
    assert main(["barn", "--worlds", "0", "--runs", "3", "--out", str(out)]) == 2
    assert "--start-jitter" in capsys.readouterr().err and not out.exists()
    jitter = StartJitter(0.05, 0.05, seed=11)
    jobs = barn_jobs(WORLDS, [0], "exact", runs=3, jitter=jitter)
    starts = [job.world.load().robot.start for job in jobs]
    assert len(set(starts)) == 3
    for job, start in zip(jobs, starts, strict=True):
        dx, dy, turn = job.world.jitter
        assert math.hypot(dx, dy) <= 0.05 and abs(turn) <= 0.05
        assert start == pytest.approx((-2.25 + dx, 3.0 + dy))
    again = barn_jobs(WORLDS, [0], "exact", runs=3, jitter=jitter)
    assert [job.world.jitter for job in again] == [job.world.jitter for job in jobs]


def test_a_row_must_name_its_robot_speed_navigator_and_metric_version(tmp_path):
    (job,) = barn_jobs(WORLDS, [0], "exact")
    good = {"id": job.id, "status": "arrived", "barn": {"world": 0}, "robot": "jackal",
            "speed": 2.0, "navigator": "oracle:exact", "metric_version": 2024}  # fmt: skip
    check_record(good)
    for key in ("robot", "speed", "navigator", "metric_version", "barn"):
        with pytest.raises(ValueError, match=key):
            check_record({k: v for k, v in good.items() if k != key})
    with pytest.raises(ValueError, match="unknown metric version"):
        check_record({**good, "metric_version": 2023})

    def refuse(record):
        raise ValueError("no row today")

    out = tmp_path / "r.jsonl"
    with pytest.raises(SweepError, match="no row today"):
        sweep([job], out, workers=1, progress=False, check=refuse)
    assert not out.exists()  # nothing written, not even an empty file


def _row(world, status, time=None, metric=0.0, robot="jackal", navigator="oracle:exact"):
    return {"barn": {"world": world}, "status": status, "arrival_time": time,
            "nav_metric": metric, "robot": robot, "navigator": navigator, "speed": 2.0,
            "metric_version": 2024}  # fmt: skip


def test_the_tables_count_as_the_challenge_does():
    rows = [
        _row(0, "arrived", 6.0, 0.5), _row(0, "arrived", 8.0, 0.4), _row(0, "collided"),
        _row(6, "timeout"), _row(6, "no_path"), _row(12, "arrived", 10.0, 0.3),
        _row(12, "arrived", 5.0, 0.5, robot="diffbot"),
    ]  # fmt: skip
    table = world_table(rows[:6]).splitlines()
    assert table[1].split() == ["world_0", "3", "0.67", "0.33", "0.00", "7.00", "0.3000"]
    # No path is a timeout to run.py: the robot never reaches the goal.
    assert table[2].split() == ["world_6", "2", "0.00", "0.00", "1.00", "-", "0.0000"]
    jackal, diffbot = summarize(rows)
    assert (jackal.robot, diffbot.robot) == ("jackal", "diffbot")
    assert (jackal.runs, jackal.worlds, diffbot.runs) == (6, 3, 1)
    assert jackal.success_rate == pytest.approx(3 / 6)
    assert jackal.collision_rate == pytest.approx(1 / 6)
    assert jackal.timeout_rate == pytest.approx(2 / 6)
    assert jackal.average_time == pytest.approx((6 + 8 + 10) / 3)
    assert jackal.average_metric == pytest.approx((0.5 + 0.4 + 0.3) / 6)
    assert "diffbot" in summary_table([jackal, diffbot])


def test_any_navigator_runs_the_challenge_and_its_rows_name_it(tmp_path, capsys):
    out = tmp_path / "replan.jsonl"
    code = main([
        "barn", "--worlds", "0", "--navigator", "replan:exact", "--set", "robot.speed=1.0",
        "--out", str(out), "--no-progress", "--workers", "1",
    ])  # fmt: skip
    assert code == 0
    (row,) = [json.loads(line) for line in out.read_text().splitlines()]
    assert row["id"] == "world_0/run_0#replan:exact" and row["navigator"] == "replan:exact"
    assert row["method"] == "exact" and row["status"] == "arrived"
    assert row["replans"] >= 0 and row["map_error"]["seen"] > 100
    assert row["cycle_time_p99"] >= row["cycle_time_mean"] > 0
    assert row["warnings"] == []  # the Jackal's UST-10 is BARN's, not a default to warn of
    printed = capsys.readouterr().out
    assert "replan:exact" in printed and "cycle [ms]" in printed and "invented" in printed
    # DWA at its own top speed, here cut short; the row says what drove.
    dwa = tmp_path / "dwa.jsonl"
    code = main([
        "barn", "--worlds", "0", "--navigator", "dwa", "--navigator-option", "pose=odometry",
        "--set", "sim.max_time=2", "--out", str(dwa), "--no-progress", "--workers", "1",
    ])  # fmt: skip
    (row,) = [json.loads(line) for line in dwa.read_text().splitlines()]
    assert row["navigator"] == "dwa" and row["speed"] == 0.5 and row["status"] == "timeout"
    assert row["navigator_options"] == {"pose": "odometry"}
    assert code == 0  # a run that fails is a result, not an error


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--navigator", "dvva"], "unknown navigator 'dvva'; choose one of oracle:<method>"),
        (["--method", "exact", "--navigator", "dwa"], "not allowed with argument --method"),
        (["--navigator", "dwa", "--navigator-option", "colour=red"], "unknown option 'colour'"),
        (["--navigator-option", "pose=odometry"], "--navigator-option needs --navigator"),
    ],
)
def test_a_navigator_the_challenge_cannot_run_is_refused(arguments, message, capsys, tmp_path):
    code = main(["barn", "--worlds", "0", "--out", str(tmp_path / "r.jsonl"), *arguments])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r.jsonl").exists()


def test_the_jackal_at_2_m_s_succeeds_on_every_bundled_world_without_a_touch():
    from sim.core.runner import run

    for job in barn_jobs(WORLDS, sorted(WORLDS), "exact"):
        scenario = job.world.load()
        assert (scenario.robot.model, scenario.robot.speed) == ("jackal", 2.0)
        result = run(scenario)
        assert (job.world.name, result.status, result.contacts) == (
            job.world.name, "arrived", ())  # fmt: skip
        # Driven on its path: well inside the 20 mm the planner keeps from the obstacles.
        assert result.max_cross_track_error < 0.02 and result.min_clearance > 0.0
        assert result.nav_metric == 0.5
        # It enters the goal's circle at over 1.3 m/s, where the run ends: that last step,
        # which no reference follows, is no overspeed.
        assert result.max_overspeed < 0.25
