"""The run's tracking numbers worked out again on traces made by hand: max_lag and
max_overspeed from a reference and positions, wheel_slip from the hubs' arcs on a circle."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.core.observers import Trace
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.runner import _wheel_slip, tracking_lag

DT = 0.01


def _line(heading: float, speeds: list[float], lead: list[float], side: float = 0.0):
    """Positions along `heading` moving speeds[i] * DT a step, and references lead[i] ahead
    of them (and `side` to their left), with the arc length the reference advanced."""
    u = np.array([math.cos(heading), math.sin(heading)])
    n = np.array([-u[1], u[0]])
    along = np.concatenate([[0.0], np.cumsum(np.asarray(speeds) * DT)])
    positions = 1.5 + along[:, None] * u  # start away from the origin
    ahead = along[: len(lead)] + np.asarray(lead)
    refs = np.column_stack([
        positions[: len(lead), 0] + np.asarray(lead) * u[0] + side * n[0],
        positions[: len(lead), 1] + np.asarray(lead) * u[1] + side * n[1],
        np.full(len(lead), heading),
        ahead,
    ])  # fmt: skip
    return refs, positions


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, 2.0, -2.7])
def test_a_robot_held_behind_its_reference_lags_by_the_gap_and_never_outruns_it(heading):
    speeds = [1.0] * 20
    lead = [0.05] * 20
    lag, overspeed = tracking_lag(*_line(heading, speeds, lead), DT)
    assert lag == pytest.approx(0.05, abs=1e-12)
    # The last step's advance cannot be measured: it is not counted as the robot outrunning
    # a reference that stood still.
    assert overspeed == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("heading", [0.0, math.pi / 2, -2.7])
def test_the_largest_gap_and_the_largest_outrunning_are_found_wherever_they_are(heading):
    speeds = [1.0] * 5 + [1.3, 1.25] + [1.0] * 5
    # The reference keeps 1 m/s: where the robot runs faster, the gap shrinks.
    gaps = 0.10 - np.concatenate([[0.0], np.cumsum((np.asarray(speeds) - 1.0) * DT)])[:12]
    lag, overspeed = tracking_lag(*_line(heading, speeds, list(gaps)), DT)
    assert lag == pytest.approx(0.10, abs=1e-12)
    assert overspeed == pytest.approx(0.30, abs=1e-9)


def test_a_reference_beside_the_robot_is_no_lag_and_one_behind_is_a_negative_one():
    refs, positions = _line(0.3, [1.0] * 10, [0.0] * 10, side=0.2)
    assert tracking_lag(refs, positions, DT)[0] == pytest.approx(0.0, abs=1e-12)
    refs, positions = _line(0.3, [1.0] * 10, [-0.04] * 10)
    assert tracking_lag(refs, positions, DT)[0] == pytest.approx(-0.04, abs=1e-12)


def test_no_reference_is_no_lag():
    assert tracking_lag(np.zeros((0, 4)), np.zeros((5, 2)), DT) == (0.0, 0.0)


def _circle(radius: float, turn: float, steps: int, slips: tuple[float, float], turning: float):
    """A robot driven round a circle about the origin, `turning` +1 (left) or -1 (right), its
    wheels rolling (1 + slip) times their hubs' chord lengths."""
    geometry = load_robot_geometry(ROBOT_MODELS["diffbot"])
    phase = np.linspace(0.0, turn, steps + 1) * turning
    poses = np.column_stack([
        radius * np.cos(phase), radius * np.sin(phase), phase + turning * math.pi / 2
    ])  # fmt: skip
    half = geometry.track_width / 2
    step = abs(phase[1] - phase[0])
    angles = []
    # The left hub is nearer the centre on a left turn, farther on a right one.
    for column, hub_radius in enumerate((radius - turning * half, radius + turning * half)):
        chord = 2 * hub_radius * math.sin(step / 2)
        rolled = (1 + slips[column]) * chord / geometry.wheel_radius
        angles.append(np.arange(steps + 1) * rolled * (1 if column else -1))
    trace = Trace(poses=poses, wheel_angles=np.column_stack(angles), references=np.zeros((0, 4)))
    return trace, geometry


@pytest.mark.parametrize("turning", [1.0, -1.0])
@pytest.mark.parametrize("slips", [(0.03, -0.05), (-0.08, 0.01), (0.0, 0.0)])
def test_wheel_slip_is_the_worst_wheel_s_rolled_distance_against_its_hub_s(turning, slips):
    trace, geometry = _circle(0.8, 2.5, 400, slips, turning)
    assert _wheel_slip(trace, geometry) == pytest.approx(max(map(abs, slips)), abs=1e-9)


def test_one_reference_gives_its_gap_and_no_outrunning():
    refs, positions = _line(0.4, [1.0] * 3, [0.07])
    assert tracking_lag(refs, positions, DT) == (pytest.approx(0.07, abs=1e-12), 0.0)


def test_a_robot_that_never_moved_slipped_nothing_and_a_nanometre_is_no_motion():
    geometry = load_robot_geometry(ROBOT_MODELS["diffbot"])
    still = Trace(poses=np.zeros((5, 3)), wheel_angles=np.zeros((5, 2)),
                  references=np.zeros((0, 4)))  # fmt: skip
    assert _wheel_slip(still, geometry) == 0.0
    # One step of exactly 1e-9 m with the wheels still: below what tells slip from round-off.
    crept = Trace(poses=np.array([[0.0, 0.0, 0.0], [1e-9, 0.0, 0.0]]),
                  wheel_angles=np.zeros((2, 2)), references=np.zeros((0, 4)))  # fmt: skip
    assert _wheel_slip(crept, geometry) == 0.0


def _scenario(obstacles: bool, bounds: bool):
    from sim.core.scenario import parse_scenario

    data = {"robot": {"start": [0.0, 0.0]}, "goal": {"position": [2.0, 0.0]}}
    if obstacles:
        data["obstacles"] = [{"center": [1.0, 1.0], "radius": 0.2}]
    if bounds:
        data["field"] = {"bounds": [-1.0, -1.0, 3.0, 2.0]}
    return parse_scenario(data, "hand.toml")


@pytest.mark.parametrize(("obstacles", "bounds"), [(True, False), (False, True), (True, True),
                                                   (False, False)])  # fmt: skip
def test_the_motion_metrics_are_the_recorded_times_and_clearances_worked_out(obstacles, bounds):
    from sim.core.runner import Drive, _motion_metrics

    scenario = _scenario(obstacles, bounds)
    times = np.array([0.002, 0.001, 0.004, 0.003] * 25 + [0.05])
    clearance = np.array([0.5, 0.05, 0.2, 0.09, 0.3])  # two of five within 0.1 m
    poses = np.column_stack([np.array([0.0, 0.0, 0.01, 0.03, 0.03]), np.zeros(5), np.zeros(5)])
    driven = Drive(loop=None, trace=Trace(poses=poses, wheel_angles=np.zeros((5, 2)),
                                          references=np.zeros((0, 4))),
                   contacts=(), arrival_time=None, clearance=clearance,
                   cycle_times=times)  # fmt: skip
    metrics = _motion_metrics(scenario, driven)
    ordered = np.sort(times)
    # The 99th percentile between the 100th and 101st of 101 values, linearly: rank 99.
    assert metrics["cycle_time_mean"] == pytest.approx(times.sum() / len(times), rel=1e-12)
    assert metrics["cycle_time_p99"] == pytest.approx(ordered[99], rel=1e-12)
    assert metrics["cycle_time_max"] == 0.05
    assert metrics["near_obstacle_share"] == (0.4 if obstacles or bounds else None)
    # Speeds 0, a, 2a, 0 with a = 0.01 m a step: |dv| sums to 4a in 3 steps.
    step = float(scenario.sim.timestep)
    assert metrics["speed_smoothness"] == pytest.approx(
        (abs(0.01 / step - 0) + abs(0.02 / step - 0.01 / step) + abs(0 - 0.02 / step))
        / (3 * step), rel=1e-9)  # fmt: skip
    none = _motion_metrics(scenario, dataclasses.replace(driven, cycle_times=np.zeros(0)))
    assert none["cycle_time_mean"] is none["cycle_time_p99"] is none["cycle_time_max"] is None


def test_the_time_behind_the_profile_is_the_delay_of_a_robot_driven_late_along_it():
    import planner
    from sim.core.limits import scenario_reference
    from sim.core.runner import _max_lag_time

    scenario = _scenario(False, False)
    geometry = load_robot_geometry(ROBOT_MODELS["diffbot"])
    trajectory = planner.Trajectory([planner.Line((0.0, 0.0), (2.0, 0.0))])
    reference = scenario_reference(scenario, trajectory, geometry)
    step = float(scenario.sim.timestep)
    for delay in (0.0, 0.2, 0.5):
        count = int((reference.duration + delay) / step) + 1
        samples = [reference.sample(max(0.0, k * step - delay)) for k in range(count)]
        positions = np.array([(s.x, s.y) for s in samples])
        lag = _max_lag_time(reference, positions, step, scenario.goal.settle_speed)
        assert lag == pytest.approx(delay, abs=2 * step)
