"""The DWA baselines: the challenge's parameters, costmap_2d's costs, and commands that keep the
footprint clear in a corridor, chosen from the lidar alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.dwa import DWA, DWA_FAST, JACKAL_FOOTPRINT, DWAConfig, DWANavigator, inflation_cost
from sim.core.loop import Observation, RobotState, SensorReading
from sim.core.runner import run
from sim.core.scenario import parse_scenario
from sim.core.sensors import LIDAR, Lidar

#: Two walls of touching disks, 1.3 m apart surface to surface, from x = 0 to 6 m.
WALLS = [
    {"center": [x, side * 0.75], "radius": 0.1}
    for x in np.arange(0.0, 6.01, 0.2).round(2).tolist()
    for side in (-1, 1)
]


def _scenario(obstacles=WALLS, goal=(6.5, 0.0), heading=0.0):
    return parse_scenario(
        {
            "name": "corridor",
            "robot": {"start": [0.5, 0.0], "heading": heading, "model": "jackal"},
            "goal": {"position": list(goal), "tolerance": 0.3},
            "obstacles": list(obstacles),
            "sim": {"max_time": 40.0},
            "sensor": {"lidar": {"noise": 0.0}},
        },
        "corridor.toml",
    )


def _disks(scenario) -> np.ndarray:
    return np.array([(*o.center, o.radius) for o in scenario.obstacles])


def _observe(scenario, pose, t=0.0):
    disks = _disks(scenario)
    lidar = Lidar(scenario.lidar, disks[:, :2], disks[:, 2])
    state = RobotState(*pose, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    return Observation(t, 0, state, {LIDAR: SensorReading(t, lidar.read(None, state, t))})


def _footprint_clearance(pose, disks, padding: float) -> float:
    """Smallest distance [m] from the padded Jackal footprint (a rectangle) at `pose` to a
    disk's surface, by the rectangle's closed form."""
    x, y, heading = pose
    half_x, half_y = 0.21 + padding, 0.165 + padding
    c, s = math.cos(heading), math.sin(heading)
    dx, dy = disks[:, 0] - x, disks[:, 1] - y
    along, across = c * dx + s * dy, -s * dx + c * dy
    outside = np.hypot(
        np.maximum(np.abs(along) - half_x, 0), np.maximum(np.abs(across) - half_y, 0)
    )
    return float((outside - disks[:, 2]).min())


def _rollout(pose, v, w, seconds, steps=200):
    x, y, heading = pose
    dt = seconds / steps
    poses = []
    for _ in range(steps + 1):
        poses.append((x, y, heading))
        x, y, heading = (
            x + v * math.cos(heading) * dt,
            y + v * math.sin(heading) * dt,
            heading + w * dt,
        )
    return poses


def _command_velocity(scenario, command):
    geometry = scenario.robot.geometry
    v = 0.5 * (command.left + command.right) * geometry.wheel_radius
    w = (command.right - command.left) * geometry.wheel_radius / geometry.track_width
    return v, w


def test_the_baselines_are_configured_as_the_challenge_does():
    # base_local_planner_params.yaml, costmap_common_params.yaml, move_base_params.yaml.
    assert (DWA.max_vel_x, DWA.min_vel_x, DWA.max_vel_theta, DWA.min_in_place_vel_theta) == (
        0.5, 0.1, 1.57, 0.314,
    )  # fmt: skip
    assert (DWA.acc_lim_x, DWA.acc_lim_theta, DWA.escape_vel) == (10.0, 20.0, -0.5)
    assert (DWA.sim_time, DWA.sim_granularity, DWA.vx_samples, DWA.vtheta_samples) == (
        2.0, 0.02, 6, 20,
    )  # fmt: skip
    assert DWA.controller_frequency == 20.0
    assert (DWA.pdist_scale, DWA.gdist_scale, DWA.occdist_scale) == (0.75, 1.0, 0.1)
    assert DWA.footprint == JACKAL_FOOTPRINT and DWA.footprint_padding == 0.1
    assert (DWA.inflation_radius, DWA.obstacle_range, DWA.resolution) == (0.3, 2.5, 0.05)
    assert (DWA_FAST.max_vel_x, DWA_FAST.vx_samples) == (1.0, 12)
    assert DWANavigator(_scenario(), DWA).period == pytest.approx(0.05)


def test_costs_fall_off_as_costmap_2d_inflates():
    inscribed = 0.265
    distance = np.array([0.0, 0.2, inscribed, 0.28, 0.3, 0.31])
    expected = [254, 253, 253, math.floor(252 * math.exp(-10 * (0.28 - inscribed))),
                math.floor(252 * math.exp(-10 * (0.3 - inscribed))), 0]  # fmt: skip
    assert inflation_cost(distance, inscribed, DWA).tolist() == expected


@pytest.mark.parametrize("heading", [0.0, 0.35, -0.5])
def test_in_a_corridor_it_chooses_a_command_that_keeps_the_footprint_clear(heading):
    scenario = _scenario(heading=heading)
    navigator = DWANavigator(scenario, DWA)
    pose = (1.5, 0.0, heading)
    v, w = _command_velocity(scenario, navigator.command(_observe(scenario, pose)))
    disks = _disks(scenario)
    # Held for the whole simulated horizon, the command never brings the padded footprint
    # onto a wall (the costmap's cells allow for half a cell).
    clearance = min(_footprint_clearance(p, disks, 0.1) for p in _rollout(pose, v, w, DWA.sim_time))
    assert clearance > -0.5 * DWA.resolution
    assert _footprint_clearance(pose, disks, 0.0) > 0
    # It makes for the goal: forward, and turning back towards the corridor's axis.
    assert v > 0 or abs(w) >= DWA.min_in_place_vel_theta
    if heading:
        assert w * heading < 0


def test_facing_a_wall_it_does_not_drive_into_it():
    scenario = _scenario(heading=math.pi / 2)
    navigator = DWANavigator(scenario, DWA)
    pose = (1.5, 0.2, math.pi / 2)
    v, w = _command_velocity(scenario, navigator.command(_observe(scenario, pose)))
    disks = _disks(scenario)
    clearance = min(_footprint_clearance(p, disks, 0.1) for p in _rollout(pose, v, w, DWA.sim_time))
    assert clearance > -0.5 * DWA.resolution


@pytest.mark.parametrize("name", ["dwa", "dwa-fast"])
def test_it_drives_down_the_corridor_without_touching_it(name):
    result = run(_scenario(), navigator=name)
    assert result.status == "arrived", result.to_json()
    assert result.contacts == () and result.min_clearance > 0
    assert result.speed == (0.5 if name == "dwa" else 1.0)


def test_its_options_are_checked():
    with pytest.raises(ValueError, match="vx_samples"):
        DWAConfig(vx_samples=1)
    with pytest.raises(ValueError, match="min_vel_x"):
        DWAConfig(min_vel_x=0.6)
    with pytest.raises(ValueError, match="lidar"):
        DWANavigator(parse_scenario({"robot": {"start": [0, 0]}, "goal": {"position": [1, 0]}},
                                    "bare.toml"))  # fmt: skip
