"""The navigation metrics of a run, each checked by a second, independent route on a small
case: the share of time near an obstacle from the disk's closed-form distance, the speed's
smoothness from the physics' velocities, the cycle count from the command rate, and which
disks the lidar saw from its own beams."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.loop import Observation, RobotState, RunObserver, WheelCommand
from sim.core.metrics import (
    NEAR_OBSTACLE,
    CycleTimer,
    LidarCoverage,
    map_error,
    near_obstacle_share,
    speed_smoothness,
)
from sim.core.runner import drive, run
from sim.core.scenario import parse_scenario
from sim.core.sensors import LIDAR, Lidar

DISK = ((1.5, 0.36), 0.2)


def _scenario(**sim):
    return parse_scenario(
        {
            "name": "past a disk",
            "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.6},
            "goal": {"position": [3.0, 0.0]},
            "obstacles": [{"center": list(DISK[0]), "radius": DISK[1]}],
            "sim": {"max_time": 20.0, **sim},
        },
        "metrics.toml",
    )


class _States(RunObserver):
    """Every observed state."""

    def __init__(self) -> None:
        self.states: list[RobotState] = []

    def observe(self, world, observation: Observation):
        self.states.append(observation.state)
        return None


def test_the_time_near_the_obstacle_matches_the_disks_own_distance():
    scenario = _scenario()
    states = _States()
    result = run(scenario, observers=[states])
    assert result.status == "arrived"
    # The footprint circle's clearance from the disk, by its closed form, at every step.
    xy = np.array([(s.x, s.y) for s in states.states])
    footprint = scenario.robot.geometry.footprint_radius
    clearance = np.hypot(*(xy - DISK[0]).T) - DISK[1] - footprint
    near = clearance < NEAR_OBSTACLE
    # The path passes the disk closer than 0.1 m for part of the run, not all of it.
    assert 0.05 < near.mean() < 0.6
    assert result.near_obstacle_share == pytest.approx(near.mean(), abs=1.5 / len(near))
    assert result.near_obstacle_distance == NEAR_OBSTACLE
    assert result.min_clearance == pytest.approx(clearance.min(), abs=1e-4)


def test_the_speeds_smoothness_matches_the_physics_velocities():
    states = _States()
    result = run(_scenario(), observers=[states])
    dt = float(_scenario().sim.timestep)
    forward = np.array([s.vx * math.cos(s.heading) + s.vy * math.sin(s.heading)
                        for s in states.states])  # fmt: skip
    from_velocities = np.abs(np.diff(forward)).mean() / dt
    assert result.speed_smoothness == pytest.approx(from_velocities, rel=0.1)
    assert result.speed_smoothness > 0


def test_smoothness_and_nearness_on_a_hand_made_trace():
    # 0, 1, 2, 2 m/s in steps of 0.5 s: |dv| sums to 2 over 3 steps of 0.5 s.
    poses = np.array([[0.0, 0, 0], [0.0, 0, 0], [0.5, 0, 0], [1.5, 0, 0], [2.5, 0, 0]])
    assert speed_smoothness(poses, 0.5) == pytest.approx((1.0 + 1.0 + 0.0) / 3 / 0.5)
    # Headings matter: sideways motion is no forward speed.
    sideways = poses[:, [1, 0, 2]]
    assert speed_smoothness(sideways, 0.5) == 0.0
    assert near_obstacle_share([0.2, 0.05, NEAR_OBSTACLE, 0.0]) == 0.5
    assert near_obstacle_share([]) is None


def test_one_cycle_is_timed_per_command():
    class Still:
        period = 0.05

        def command(self, observation):
            return WheelCommand(0.0, 0.0)

    scenario = _scenario(max_time=1.0)
    driven = drive(scenario, Still(), max_time=1.0)
    every = round(0.05 / scenario.sim.timestep)
    assert len(driven.cycle_times) == math.ceil(driven.loop.steps / every)
    assert (driven.cycle_times >= 0).all()
    timer = CycleTimer(Still())
    timer.command(None)
    assert len(timer.times) == 1 and timer.period == 0.05


def test_the_lidar_sees_only_the_disks_its_beams_reach():
    # From the origin, a near disk hides one straight behind it; a third stands aside.
    disks = np.array([[2.0, 0.0, 0.4], [4.0, 0.0, 0.2], [0.0, 3.0, 0.3]])
    spec = _scenario().with_goal((3.0, 0.0))
    from sim.core.navigators import with_lidar

    lidar = Lidar(with_lidar(spec).lidar, disks[:, :2], disks[:, 2])
    state = RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    scan = lidar.read(None, state, 0.0)
    coverage = LidarCoverage(disks)
    from sim.core.loop import SensorReading

    coverage.observe(None, Observation(0.0, 0, state, {LIDAR: SensorReading(0.0, scan)}))
    assert coverage.seen.tolist() == [True, False, True]
    error = map_error(np.array([[2.01, 0.0, 0.4]]), disks, coverage.seen)
    assert (error.seen, error.missed, error.invented, error.duplicates) == (2, 1, 0, 0)
