"""The run loop's seams: one URDF parse per command, one physics step per loop turn with a
video attached, sensors and navigators at their own rates, observers that end a run."""

from __future__ import annotations

import json
import math

import pytest

import sim.core.robot as robot_module
from sim.cli import main
from sim.core.loop import (
    Ending,
    Observation,
    RunObserver,
    StopReason,
    WheelCommand,
    run_loop,
)
from sim.core.runner import drive, run
from sim.core.scenario import load_scenario, parse_scenario
from sim.core.world import World
from tests import PAPER, StepLog


def _scenario(max_time: float = 3.0, obstacles=()):
    data = {
        "name": "loop",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5},
        "goal": {"position": [1.0, 0.0]},
        "obstacles": list(obstacles),
        "sim": {"max_time": max_time},
    }
    return parse_scenario(data, "loop.toml")


@pytest.fixture
def urdf_parses(monkeypatch):
    """The URDF files the robot's reader reads, in order."""
    parsed: list[str] = []
    real = robot_module.read_bounded

    def counting(source, *args, **kwargs):
        if str(source).endswith(".urdf"):
            parsed.append(str(source))
        return real(source, *args, **kwargs)

    monkeypatch.setattr(robot_module, "read_bounded", counting)
    return parsed


def test_one_testbed_run_parses_the_urdf_once(tmp_path, urdf_parses, capsys):
    assert main(["run", str(PAPER / "shortest_path.toml"), "--out", str(tmp_path / "r.json")]) == 0
    assert json.loads((tmp_path / "r.json").read_text())["status"] == "arrived"
    assert len(urdf_parses) == 1, urdf_parses


def test_one_run_with_a_video_parses_the_urdf_once_and_steps_once_a_turn(
    tmp_path, urdf_parses, monkeypatch, capsys
):
    stepped = []
    real_step = World.step

    def counting_step(self):
        stepped.append(self.steps)
        real_step(self)

    monkeypatch.setattr(World, "step", counting_step)
    out = tmp_path / "r.json"
    video = tmp_path / "run.gif"
    code = main([
        "run", str(PAPER / "shortest_path.toml"), "--video", str(video), "--renderer", "tiny",
        "--video-size", "96x72", "--fps", "5", "--out", str(out), "--no-progress",
    ])  # fmt: skip
    assert code == 0 and video.stat().st_size > 0
    result = json.loads(out.read_text())
    assert len(urdf_parses) == 1, urdf_parses
    # Every physics step taken is one of the run's, each taken once, in order.
    assert stepped == list(range(result["steps"]))


def test_loading_resolves_the_robot_and_a_copy_of_the_scenario_keeps_it(urdf_parses):
    scenario = load_scenario(PAPER / "shortest_path.toml")
    assert len(urdf_parses) == 1
    moved = scenario.with_goal((1.0, 1.0))
    assert moved.robot.geometry is scenario.robot.geometry
    assert scenario.robot_radius() == scenario.robot.geometry.footprint_radius
    assert len(urdf_parses) == 1


class _Counter:
    """A sensor that counts its readings and reports the robot's x."""

    name = "x-meter"

    def __init__(self, period: float) -> None:
        self.period = period
        self.times: list[float] = []

    def read(self, world, state, time):
        self.times.append(time)
        return state.x


class _Constant:
    """Drives both wheels at one speed, asked every `period` [s]."""

    def __init__(self, period: float, speed: float = 5.0) -> None:
        self.period = period
        self.speed = speed
        self.asked: list[float] = []
        self.seen: list[Observation] = []

    def command(self, observation: Observation) -> WheelCommand:
        self.asked.append(observation.time)
        self.seen.append(observation)
        return WheelCommand(self.speed, self.speed)


def _world(scenario):
    world = World(scenario.sim.timestep, scenario.obstacles)
    world.add_robot(scenario.robot.geometry, scenario.robot.start, scenario.robot.heading)
    return world


def test_sensors_and_navigators_run_at_their_own_rates():
    scenario = _scenario()
    timestep = scenario.sim.timestep
    sensor = _Counter(period=1 / 20)
    navigator = _Constant(period=1 / 10)
    with _world(scenario) as world:
        outcome = run_loop(world, navigator, max_steps=240, sensors=[sensor])
    assert outcome.ending.reason is StopReason.STEP_LIMIT and outcome.steps == 240
    # 240 steps of 1/240 s: a reading every 12 steps, a command every 24, both from t = 0.
    assert sensor.times == pytest.approx([k * 12 * timestep for k in range(21)])
    assert navigator.asked == pytest.approx([k * 24 * timestep for k in range(10)])
    # What the navigator saw is the sensor's latest reading, taken at or before its time.
    for observation in navigator.seen:
        reading = observation.readings["x-meter"]
        assert reading.time <= observation.time + 1e-12
        assert reading.time == pytest.approx(observation.time)
        assert reading.value == pytest.approx(observation.state.x)
    # Held commands drive the robot forward all the same: the physics moved it.
    assert outcome.last.state.x > 0.1


def test_two_sensors_may_not_share_a_name():
    scenario = _scenario()
    with _world(scenario) as world, pytest.raises(ValueError, match="share a name"):
        run_loop(world, _Constant(0.01), max_steps=1, sensors=[_Counter(0.1), _Counter(0.2)])


class _StopAt(RunObserver):
    def __init__(self, time: float) -> None:
        self.time = time
        self.observed: list[float] = []

    def observe(self, world, observation):
        self.observed.append(observation.time)
        if observation.time >= self.time:
            return Ending(StopReason.CONTACT, observation.time)
        return None


def test_an_observer_ends_the_run_and_every_observer_sees_the_last_observation():
    scenario = _scenario()
    stop, watcher = _StopAt(0.5), _StopAt(math.inf)
    with _world(scenario) as world:
        outcome = run_loop(world, _Constant(0.01), max_steps=10_000, observers=[stop, watcher])
    assert outcome.ending == Ending(StopReason.CONTACT, pytest.approx(0.5, abs=1 / 240))
    assert outcome.steps == math.ceil(0.5 * 240 - 1e-9)
    assert stop.observed == watcher.observed
    assert watcher.observed[-1] == outcome.last.time


def test_a_drive_with_another_navigator_records_what_the_physics_did():
    scenario = _scenario(max_time=2.0)
    navigator = _Constant(period=scenario.sim.timestep, speed=8.0)
    log = StepLog()
    driven = drive(scenario, navigator, max_time=2.0, observers=[log])
    poses = driven.trace.poses
    # One pose per observation: the start, then one per step.
    assert len(poses) == driven.loop.steps + 1 == len(log.steps) + 1
    assert poses[0][:2] == pytest.approx(scenario.robot.start)
    # Equal wheel speeds: straight ahead along +x, as far as the wheels rolled.
    rolled = driven.trace.wheel_angles[-1] - driven.trace.wheel_angles[0]
    distance = rolled.mean() * scenario.robot.geometry.wheel_radius
    assert poses[-1][0] == pytest.approx(distance, rel=0.02)
    assert abs(poses[-1][1]) < 0.01
    # No reference: the navigator steers to none, so the trace has no reference rows.
    assert driven.trace.references.shape == (0, 4)


def test_a_failing_observer_aborts_every_observer_and_leaves_no_result():
    class _Broken(StepLog):
        def before_step(self, world, observation, command):
            raise RuntimeError("broken observer")

    class _Watching(RunObserver):
        aborted = finished = False

        def abort(self):
            self.aborted = True

        def finish(self, result):
            self.finished = True

    watching = _Watching()
    with pytest.raises(RuntimeError, match="broken observer"):
        run(_scenario(), observers=[watching, _Broken()])
    assert watching.aborted and not watching.finished
