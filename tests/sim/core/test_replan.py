"""``replan:<method>``: it replans when a newly seen disk blocks its path and not otherwise,
its paths keep clear of what it has seen, and it finds its way past a disk hidden behind
another one in the physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from planner.check import trajectory_depths
from sim.core.loop import Observation, RobotState, SensorReading
from sim.core.navigators import make_navigator, with_lidar
from sim.core.replan import ReplanNavigator, ReplanOptions, trajectory_tail
from sim.core.runner import navigate, run
from sim.core.scenario import parse_scenario
from sim.core.sensors import LIDAR, Lidar

HIDDEN = [{"center": [2.0, 0.0], "radius": 0.4}, {"center": [3.5, 0.0], "radius": 0.3}]


def _scenario(obstacles=(), lidar=None, tolerance=0.05, **robot):
    return parse_scenario(
        {
            "name": "replan",
            "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5, **robot},
            "goal": {"position": [6.0, 0.0], "tolerance": tolerance},
            "obstacles": list(obstacles),
            "sim": {"max_time": 40.0},
            "sensor": {"lidar": {"noise": 0.0, **(lidar or {})}},
        },
        "replan.toml",
    )


def _observe(scenario, disks, t, pose=(0.0, 0.0, 0.0)):
    """An observation at rest at `pose` with a scan of `disks` (n, 3) taken at `t`."""
    disks = np.asarray(disks, dtype=float).reshape(-1, 3)
    lidar = Lidar(scenario.lidar, disks[:, :2], disks[:, 2])
    state = RobotState(*pose, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    reading = SensorReading(t, lidar.read(None, state, t))
    return Observation(t, round(t / scenario.sim.timestep), state, {LIDAR: reading})


def test_a_tail_is_the_path_beyond_a_distance():
    arc = Arc((1.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)
    path = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), arc])
    for s in (0.0, 0.4, 1.0, 1.7):
        tail = trajectory_tail(path, s)
        assert tail.length == pytest.approx(path.length - s, abs=1e-12)
        assert tail.start == pytest.approx(path.pose_at(s)[:2], abs=1e-12)
        assert tail.end == pytest.approx(path.end, abs=1e-12)
    assert trajectory_tail(path, path.length + 0.1) is None


def test_a_disk_that_appears_on_the_path_makes_it_replan_and_one_beside_it_does_not():
    scenario = _scenario()
    navigator = ReplanNavigator(scenario, "exact")
    navigator.command(_observe(scenario, [], 0.0))
    assert [e.reason for e in navigator.events] == ["start"]
    assert navigator.trajectory.segments == (Line((0.0, 0.0), (6.0, 0.0)),)
    # A disk well off the path: mapped, no replan.
    beside = [[3.0, 2.0, 0.3]]
    navigator.command(_observe(scenario, beside, 0.2))
    assert len(navigator.map) == 1 and len(navigator.events) == 1
    # A disk across the path: a replan, around it, from where the robot is.
    across = [*beside, [3.0, 0.1, 0.3]]
    navigator.command(_observe(scenario, across, 0.4))
    assert [e.reason for e in navigator.events] == ["start", "blocked"]
    assert navigator.replans == 1
    event = navigator.events[-1]
    assert event.start == (0.0, 0.0) and len(event.disks) == 2
    inflation = scenario.robot_radius() + scenario.planner.clearance
    depths = trajectory_depths(
        navigator.trajectory, event.disks[:, :2], event.disks[:, 2] + inflation
    )
    assert (depths <= 1e-6).all()
    assert (trajectory_depths(Trajectory([Line((0, 0), (6, 0))]), [[3.0, 0.1]], [0.3]) > 0).all()
    # The same scene again: nothing new blocks the new path.
    navigator.command(_observe(scenario, across, 0.6))
    assert navigator.replans == 1


def test_scans_are_read_at_the_scan_period_only():
    scenario = _scenario()
    navigator = ReplanNavigator(scenario, "exact", ReplanOptions(scan_period=0.5))
    navigator.command(_observe(scenario, [], 0.0))
    navigator.command(_observe(scenario, [[3.0, 0.0, 0.3]], 0.2))
    assert len(navigator.map) == 0 and navigator.replans == 0
    navigator.command(_observe(scenario, [[3.0, 0.0, 0.3]], 0.5))
    assert len(navigator.map) == 1 and navigator.replans == 1


def test_a_robot_inside_an_inflated_disk_still_plans_its_way_out():
    # The robot stands 0.05 m from a disk's surface, well within its inflation (0.12 m).
    scenario = _scenario()
    navigator = ReplanNavigator(scenario, "exact")
    navigator.command(_observe(scenario, [[0.0, 0.45, 0.4]], 0.0))
    assert navigator.trajectory is not None
    assert navigator.trajectory.end == pytest.approx((6.0, 0.0))


def test_no_lidar_no_replanning():
    scenario = parse_scenario(
        {"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]}}, "bare.toml"
    )
    with pytest.raises(ValueError, match="lidar"):
        ReplanNavigator(scenario, "exact")


@pytest.mark.parametrize("method", ["exact", "tangent-graph"])
def test_it_finds_its_way_past_a_disk_hidden_behind_another(method):
    # From the start the second disk lies wholly in the first one's shadow, on the way the
    # first plan takes round it: the robot sees it only on the way, and must replan.
    scenario = _scenario(HIDDEN)
    at_start = RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    alone = Lidar(scenario.lidar, np.array([[2.0, 0.0]]), np.array([0.4]))
    both = Lidar(scenario.lidar, np.array([[2.0, 0.0], [3.5, 0.0]]), np.array([0.4, 0.3]))
    np.testing.assert_array_equal(
        alone.true_ranges(None, at_start), both.true_ranges(None, at_start)
    )
    result = run(scenario, navigator=f"replan:{method}")
    assert result.status == "arrived", result.to_json()
    assert result.contacts == () and result.replans >= 1
    assert result.map_error.missed == 0 and result.map_error.invented == 0
    assert result.map_error.mapped == 2 and result.navigator == f"replan:{method}"
    assert result.method == method and result.planned_length is None


def test_on_wheel_odometry_it_arrives_where_it_believes_the_goal_is():
    # Dead reckoning drifts with the wheels' slip, here by about 0.15 m over 6.5 m: the
    # robot stops where its odometry puts the goal, which is that far from the real one.
    scenario = _scenario(HIDDEN, tolerance=0.3)
    navigator = make_navigator("replan:exact", with_lidar(scenario), pose="odometry")
    result = navigate(scenario, "replan:exact", navigator=navigator)
    assert result.status == "arrived" and result.contacts == ()
    assert math.dist(navigator.pose[:2], scenario.goal.position) < 0.05
    assert result.replans >= 1
    with_physics = run(scenario, navigator="replan:exact")
    assert with_physics.status == "arrived"
    assert with_physics.driven_length != pytest.approx(result.driven_length, abs=1e-3)


def test_options_are_checked():
    with pytest.raises(ValueError, match="unknown option 'colour'"):
        ReplanOptions.from_options(colour="red")
    with pytest.raises(ValueError, match="pose"):
        ReplanOptions.from_options(pose="gps")
    assert ReplanOptions.from_options(jump=0.2).detector.jump == 0.2
