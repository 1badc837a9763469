"""Wheel odometry against closed forms (a line, a circle, a turn on the spot) and against the
physics, where it drifts by what the wheels slipped."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.limits import scenario_reference
from sim.core.loop import Observation, RobotState
from sim.core.navigation import PathFollower
from sim.core.odometry import PoseSource, WheelOdometry
from sim.core.robot import load_robot_geometry
from sim.core.runner import drive
from sim.core.scenario import parse_scenario

GEOMETRY = load_robot_geometry()


def _rolled(odometry: WheelOdometry, left: float, right: float, steps: int):
    """Roll the left and right rims by `left` and `right` [m] in `steps` equal steps."""
    for k in range(steps + 1):
        f = k / steps
        odometry.update((f * left / GEOMETRY.wheel_radius, f * right / GEOMETRY.wheel_radius))
    return odometry.pose


def test_equal_wheels_drive_a_line_along_the_heading():
    x, y, heading = _rolled(WheelOdometry(GEOMETRY, (1.0, 2.0, math.pi / 6)), 3.0, 3.0, 7)
    assert (x, y, heading) == pytest.approx(
        (1.0 + 3.0 * math.cos(math.pi / 6), 2.0 + 3.0 * math.sin(math.pi / 6), math.pi / 6)
    )


def test_unequal_wheels_drive_the_arc_they_describe_in_one_step_or_many():
    # The right rim rolls a quarter of a circle of radius R + b, the left of R - b: the
    # axle's midpoint ends a quarter turn round a centre R to its left, exactly.
    radius, half = 1.5, 0.5 * GEOMETRY.track_width
    quarter = math.pi / 2
    for steps in (1, 10):
        odometry = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
        pose = _rolled(odometry, quarter * (radius - half), quarter * (radius + half), steps)
        assert pose == pytest.approx((radius, radius, quarter), abs=1e-12)


def test_opposite_wheels_turn_on_the_spot():
    half = 0.5 * GEOMETRY.track_width
    pose = _rolled(WheelOdometry(GEOMETRY, (0.5, 0.5, 0.0)), -math.pi * half, math.pi * half, 5)
    assert pose == pytest.approx((0.5, 0.5, math.pi), abs=1e-12)


def test_the_physics_pose_source_reads_the_state_and_odometry_the_wheels():
    state = RobotState(1.0, 2.0, 0.3, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    observation = Observation(0.0, 0, state)
    assert PoseSource("physics", GEOMETRY, (0, 0, 0)).pose(observation) == (1.0, 2.0, 0.3)
    assert PoseSource("odometry", GEOMETRY, (0, 0, 0)).pose(observation) == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="physics, odometry"):
        PoseSource("gps", GEOMETRY, (0, 0, 0))


def test_odometry_follows_the_physics_and_drifts_by_the_slip():
    scenario = parse_scenario(
        {
            "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5},
            "goal": {"position": [1.5, 0.8]},
            "sim": {"max_time": 10.0},
        },
        "odometry.toml",
    )
    plan = scenario.plan()
    reference = scenario_reference(scenario, plan.trajectory, GEOMETRY)
    follower = PathFollower(reference, GEOMETRY, scenario.sim.timestep)
    driven = drive(scenario, follower, max_time=10.0)
    odometry = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
    poses = np.array([odometry.update(tuple(angles)) for angles in driven.trace.wheel_angles])
    drift = np.hypot(*(poses[:, :2] - driven.trace.poses[:, :2]).T)
    # The diffbot barely slips: millimetres over a metre and a half, but not nothing.
    assert 0 < drift[-1] < 0.01
    assert abs(poses[-1, 2] - driven.trace.poses[-1, 2]) < 0.02
