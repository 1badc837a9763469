"""Limits that cut a scenario's request are printed once by every command that plans or runs."""

from __future__ import annotations

import pytest

from sim.cli import main
from sim.core.robot import load_robot_geometry
from tests.conftest import SMALL_SCENARIO

FAST = SMALL_SCENARIO.replace("speed = 0.5", "speed = 5.0")
SHORT = SMALL_SCENARIO.replace("max_time = 20.0", "max_time = 1.0")


def _warnings(err: str) -> list[str]:
    return [line for line in err.splitlines() if ": warning: " in line]


def test_plan_warns_once_of_a_speed_beyond_the_wheels(scenario_file, capsys):
    path = scenario_file(FAST)
    assert main(["plan", str(path)]) == 0
    cruise = 0.9 * load_robot_geometry().max_wheel_rim_speed
    (line,) = _warnings(capsys.readouterr().err)
    prefix = f"testbed plan: warning: {path}: rim: the wheels' top speed holds the robot to "
    assert line.startswith(prefix)
    assert f" m/s (on a line, {cruise:.3g} m/s), " in line
    assert " m/s below robot.speed 5 m/s, at s = " in line


def test_plan_warns_when_the_ideal_time_is_beyond_max_time(scenario_file, capsys):
    path = scenario_file(SHORT)
    assert main(["plan", str(path)]) == 0
    (line,) = _warnings(capsys.readouterr().err)
    assert "is beyond sim.max_time 1 s; the run times out" in line


def test_a_scenario_within_its_limits_gives_no_warning(scenario_file, capsys):
    assert main(["plan", str(scenario_file())]) == 0
    assert _warnings(capsys.readouterr().err) == []


def test_compare_warns_once_for_all_its_targets(scenario_file, tmp_path, capsys):
    path = scenario_file(
        FAST + '\n[compare]\ntargets = [[2.0, 0.0], [2.0, 0.5]]\nmethods = ["exact"]\n'
    )
    assert main(["compare", str(path), "--out", str(tmp_path / "out"), "--no-sim"]) == 0
    (line,) = _warnings(capsys.readouterr().err)
    assert line.startswith(f"testbed compare: warning: {path}: rim: the wheels' top speed")


def test_sweep_counts_the_runs_that_drove_with_a_limit_cut(scenario_file, tmp_path, capsys):
    fast = scenario_file(FAST, "fast.toml")
    scenario_file(SMALL_SCENARIO, "plain.toml")
    out = tmp_path / "results.jsonl"
    argv = ["sweep", str(fast.parent), "-j", "1", "--no-progress", "--out", str(out)]
    assert main(argv) == 0
    (line,) = _warnings(capsys.readouterr().err)
    assert line.startswith(f"testbed sweep: warning: {out}: 1 run drove with a limit cut")
    assert "rim: the wheels' top speed holds the robot to " in line


def test_the_compare_chart_names_the_speed_driven_not_the_one_asked(scenario_file):
    from sim.core.scenario import load_scenario
    from sim.experiments.compare import compare
    from sim.media.figures import comparison_figure

    path = scenario_file(FAST + '\n[compare]\ntargets = [[2.0, 0.0]]\nmethods = ["exact"]\n')
    comparison = compare(load_scenario(path), simulate=False)
    cruise = 0.9 * load_robot_geometry().max_wheel_rim_speed
    assert comparison.cruise_speed == pytest.approx(cruise)
    title = comparison_figure(comparison).get_suptitle()
    assert f"robot speed {cruise:.3g} m/s (asked 5 m/s, beyond the wheels)" in title
