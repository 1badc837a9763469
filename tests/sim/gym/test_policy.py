"""A policy is a navigator: `PolicyNavigator` in `drive`, the record `run_policy` makes of its
run, and ``testbed barn --policy`` writing rows that BARN's tables and ``testbed report`` read.
None of this needs gymnasium."""

from __future__ import annotations

import json
import math
import pickle

import pytest

from sim.cli import main
from sim.core.runner import drive, run
from sim.core.scenario import parse_scenario
from sim.core.sensors import LIDAR
from sim.experiments.challenge import check_record
from sim.gym import (
    GymInputError,
    PolicyNavigator,
    PolicyRunner,
    default_lidar,
    load_policy,
    policy_name,
    run_policy,
)
from sim.gym.worlds import with_default_lidar
from tests.sim.gym import AHEAD, WALL, policies


def _scenario(data, **overrides):
    return parse_scenario(data, f"{data['name']}.toml", overrides or None)


def test_the_policy_sees_the_scan_and_the_goal_at_its_rate_and_drives_the_wheels():
    scenario = with_default_lidar(_scenario(AHEAD, **{"sensor.lidar.beams": 45}))
    seen = []

    def recording(observation):
        seen.append({key: value.copy() for key, value in observation.items()})
        return (0.25, 0.0)

    navigator = PolicyNavigator(recording, scenario, control_rate=8.0)
    driven = drive(scenario, navigator, max_time=1.0)
    # 8 commands a second at 240 steps a second: every 30 steps, the first at step 0.
    assert driven.loop.steps == 240 and len(seen) == 8
    assert seen[0]["scan"].shape == (45,) and seen[0]["goal"].tolist() == pytest.approx([1, 0])
    # The goal came nearer by what the robot drove: its speed read from the physics.
    moved = float(driven.trace.poses[30 * 7, 0] - driven.trace.poses[0, 0])
    assert seen[0]["goal"][0] - seen[-1]["goal"][0] == pytest.approx(moved, abs=1e-5)
    assert moved > 0.1 and seen[-1]["velocity"][0] == pytest.approx(
        0.25 * navigator.actions.max_speed, rel=0.05
    )


def test_a_policy_that_reaches_the_goal_arrives_by_the_scenarios_settle_rule():
    result = run_policy(_scenario(AHEAD), policies.to_goal, name="policy:to_goal")
    assert result.status == "arrived" and not result.contacts
    assert 0 < result.arrival_time < result.steps / 240
    assert result.navigator == result.method == "policy:to_goal"
    assert result.ideal_time is None and result.planned_length is None
    assert result.driven_length == pytest.approx(1.0, abs=0.06)


def test_a_policy_that_drives_into_an_obstacle_collides_where_the_physics_says():
    result = run_policy(_scenario(WALL), policies.straight)
    assert result.status == "collided"
    (contact,) = result.contacts
    x, y, _ = contact.point
    # The first contact point lies on the cylinder's surface, on the robot's side of it.
    assert contact.obstacle == 0 and math.hypot(x - 1.0, y) == pytest.approx(0.2, abs=2e-3)
    assert x < 1.0 and result.min_clearance <= 1e-3


def test_a_policy_records_the_same_keys_as_a_planned_run():
    scenario = _scenario(WALL)
    planned = run(scenario).to_json()
    driven = run_policy(scenario, policies.still, max_time=0.5).to_json()
    assert driven.keys() == planned.keys()
    assert driven["status"] == "timeout" and driven["steps"] == 120
    assert json.loads(json.dumps(driven, allow_nan=False)) == driven


def test_a_scenario_without_a_lidar_gets_the_default_one_and_a_navigator_needs_one():
    scenario = _scenario(AHEAD)
    assert scenario.lidar is None and with_default_lidar(scenario).lidar == default_lidar()
    with pytest.raises(GymInputError, match=r"declares no \[sensor.lidar\]"):
        PolicyNavigator(policies.still, scenario)
    with pytest.raises(GymInputError, match="must be callable"):
        PolicyNavigator(3, with_default_lidar(scenario))


def test_a_policy_is_found_by_module_and_name():
    assert load_policy("tests.sim.gym.policies:straight") is policies.straight
    assert policy_name(policies.straight) == "policy:tests.sim.gym.policies:straight"
    runner = PolicyRunner("tests.sim.gym.policies:still")
    assert runner.name == "policy:tests.sim.gym.policies:still"
    # It travels to a sweep's workers as its spec, and runs there.
    assert pickle.loads(pickle.dumps(runner)) == runner
    assert runner(_scenario(AHEAD, **{"sim.max_time": 0.2})).status == "timeout"


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("straight", "must be MODULE:FUNCTION"),
        ("tests.sim.gym.nowhere:straight", "cannot import tests.sim.gym.nowhere"),
        ("tests.sim.gym.policies:missing", "has no missing"),
        ("tests.sim.gym.policies:not_callable", "not_callable is not callable"),
    ],
)
def test_a_policy_that_cannot_be_found_is_refused_by_name(spec, message):
    with pytest.raises(GymInputError, match=message):
        load_policy(spec)


def test_barn_runs_a_policy_and_report_reads_its_rows(tmp_path, capsys):
    out = tmp_path / "gap.jsonl"
    code = main([
        "barn", "--policy", "examples.gap_follow:policy", "--worlds", "100", "--out", str(out),
        "--no-progress", "--workers", "1",
    ])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    (record,) = [json.loads(line) for line in out.read_text().splitlines()]
    check_record(record)
    assert record["navigator"] == record["method"] == "policy:examples.gap_follow:policy"
    assert record["robot"] == "jackal" and record["barn"]["world"] == 100
    assert record["status"] == "arrived" and record["nav_metric"] > 0.2
    assert record["id"] == "world_100/run_0#policy:examples.gap_follow:policy"
    printed = capsys.readouterr().out
    assert "policy:examples.gap_follow:policy" in printed and "world_100" in printed
    html = tmp_path / "gap.html"
    assert main(["report", str(out), "--out", str(html)]) == 0
    assert "policy:examples.gap_follow:policy" in html.read_text()


def test_barn_refuses_a_policy_that_does_not_import_and_a_policy_with_a_method(tmp_path, capsys):
    out = tmp_path / "r.jsonl"
    assert main(["barn", "--policy", "nowhere:policy", "--worlds", "100", "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("testbed: policy nowhere:policy: cannot import nowhere")
    assert len(error.strip().splitlines()) == 1 and not out.exists()
    both = ["--policy", "examples.gap_follow:policy", "--method", "exact"]
    assert main(["barn", *both, "--worlds", "100", "--out", str(out)]) == 2
    assert "not allowed with argument" in capsys.readouterr().err and not out.exists()


def test_the_lidar_of_a_policy_run_is_the_one_the_scenario_declares():
    scenario = with_default_lidar(_scenario(WALL, **{"sensor.lidar.beams": 9}))
    navigator = PolicyNavigator(policies.still, scenario)
    driven = drive(scenario, navigator, max_time=0.1)
    reading = driven.loop.last.readings[LIDAR].value
    # The middle beam looks straight at the cylinder 0.8 m ahead.
    assert len(reading.ranges) == 9 and reading.ranges[4] == pytest.approx(0.8, abs=0.005)
