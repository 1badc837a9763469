"""What an agent sees, does and is paid, each checked against a second route to it: wheel
speeds against the robot's own kinematics, the goal in the robot's frame against a rotation
of the world by complex numbers, the reward's terms against their sum."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from sim.core.loop import Observation, RobotState, SensorReading
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.sensors import LidarScan
from sim.gym.interface import (
    ActionMap,
    GymInputError,
    ObservationMap,
    RewardWeights,
    control_period,
    default_lidar,
)


@pytest.fixture(scope="module", params=sorted(ROBOT_MODELS))
def geometry(request):
    return load_robot_geometry(ROBOT_MODELS[request.param])


@pytest.mark.parametrize("action", [(0.3, 0.0), (0.0, 0.05), (-0.2, 0.04), (0.1, -0.02)])
def test_an_action_within_the_limits_is_the_robots_own_kinematics(geometry, action):
    actions = ActionMap.for_robot(geometry)
    rim = geometry.max_wheel_speed * geometry.wheel_radius
    v, omega = action[0] * rim, action[1] * 2.0 * rim / geometry.turning_track
    assert actions.wheel_speeds(action) == pytest.approx(geometry.wheel_speeds(v, omega))


def test_a_full_action_reaches_each_wheels_limit_and_no_further(geometry):
    actions = ActionMap.for_robot(geometry)
    limit = geometry.max_wheel_speed
    assert actions.wheel_speeds((1.0, 0.0)) == pytest.approx((limit, limit))
    assert actions.wheel_speeds((0.0, 1.0)) == pytest.approx((-limit, limit))
    for action in [(1.0, 1.0), (0.8, -0.6), (-1.0, 0.3), (5.0, 0.0)]:
        left, right = actions.wheel_speeds(action)
        assert max(abs(left), abs(right)) <= limit * (1 + 1e-12)


def test_a_pair_beyond_the_limit_keeps_the_curvature_asked_for(geometry):
    actions = ActionMap.for_robot(geometry)
    a, b = 0.9, 0.5
    v, omega = a * actions.max_speed, b * actions.max_yaw_rate
    left, right = actions.wheel_speeds((a, b))
    r, track = geometry.wheel_radius, geometry.skid_factor * geometry.track_width
    driven_v, driven_omega = 0.5 * r * (left + right), r * (right - left) / track
    assert max(abs(left), abs(right)) == pytest.approx(geometry.max_wheel_speed)
    assert driven_v < v and driven_omega / driven_v == pytest.approx(omega / v)


def test_wheel_mode_maps_each_component_to_its_wheel():
    actions = ActionMap(20.0, 0.1, 0.4, mode="wheels")
    assert actions.wheel_speeds((0.5, -0.25)) == (10.0, -5.0)
    assert actions.wheel_speeds((2.0, -3.0)) == (20.0, -20.0)


@pytest.mark.parametrize("action", [(np.nan, 0.0), (0.0, np.inf), (1.0,), (1.0, 2.0, 3.0), "go"])
def test_an_action_that_is_not_two_finite_numbers_is_refused(action):
    with pytest.raises(GymInputError, match="action: must be two finite numbers"):
        ActionMap(20.0, 0.1, 0.4).wheel_speeds(action)


def test_an_unknown_action_mode_is_refused_with_the_choices():
    with pytest.raises(GymInputError, match="unicycle, wheels"):
        ActionMap(20.0, 0.1, 0.4, mode="tank")


def _observation(x, y, heading, vx=0.0, vy=0.0, yaw_rate=0.0, ranges=(1.0, np.inf)):
    state = RobotState(x, y, heading, vx, vy, yaw_rate, (0.0, 0.0), (0.0, 0.0))
    scan = LidarScan((x, y, heading), np.zeros(len(ranges)), np.array(ranges, dtype=float))
    return Observation(0.0, 0, state, {"lidar": SensorReading(0.0, scan)})


@pytest.mark.parametrize(
    ("pose", "goal"),
    [
        ((0.0, 0.0, 0.0), (3.0, 4.0)),
        ((1.0, -2.0, 2.5), (-3.0, 0.5)),
        ((5.0, 5.0, -1.2), (5.0, 4.0)),
    ],
)
def test_the_goal_in_the_robots_frame_is_the_world_rotated_by_the_heading(pose, goal):
    x, y, heading = pose
    relative = complex(goal[0] - x, goal[1] - y) * cmath.exp(-1j * heading)
    polar = ObservationMap(2, 30.0, goal, max_speed=1.0, max_yaw_rate=4.0)
    cartesian = ObservationMap(2, 30.0, goal, 1.0, 4.0, goal_frame="cartesian")
    seen = _observation(x, y, heading)
    assert polar(seen)["goal"] == pytest.approx([abs(relative), cmath.phase(relative)], abs=1e-6)
    assert cartesian(seen)["goal"] == pytest.approx([relative.real, relative.imag], abs=1e-6)


def test_the_velocity_is_the_speed_along_the_heading_and_the_yaw_rate():
    seen = _observation(0.0, 0.0, math.pi / 3, vx=0.5, vy=0.5 * math.sqrt(3), yaw_rate=-0.7)
    velocity = ObservationMap(2, 30.0, (1.0, 0.0), 1.0, 4.0)(seen)["velocity"]
    assert velocity == pytest.approx([1.0, -0.7], abs=1e-6)


def test_the_scan_reads_nothing_seen_as_range_max_and_keeps_within_its_bounds():
    features = ObservationMap(4, 10.0, (1.0, 0.0), 1.0, 4.0, goal_range=2.0)
    seen = _observation(0.0, 0.0, 0.0, vx=7.0, ranges=(1.5, np.inf, 10.0005, 0.2))
    observed = features(seen)
    assert observed["scan"].tolist() == pytest.approx([1.5, 10.0, 10.0, 0.2])
    for key, (low, high) in features.bounds().items():
        assert observed[key].dtype == np.float32 == low.dtype
        assert (low <= observed[key]).all() and (observed[key] <= high).all(), key
    assert observed["velocity"][0] == pytest.approx(2.0)  # clipped at twice the full action


def test_a_far_goal_reads_at_the_goal_range_in_its_direction():
    far = _observation(0.0, 0.0, 0.0)
    polar = ObservationMap(2, 30.0, (300.0, 400.0), 1.0, 4.0, goal_range=50.0)(far)["goal"]
    flat = ObservationMap(2, 30.0, (300.0, 400.0), 1.0, 4.0, "cartesian", 50.0)(far)["goal"]
    assert polar == pytest.approx([50.0, math.atan2(4, 3)], abs=1e-6)
    assert flat == pytest.approx([30.0, 40.0], abs=1e-5)


def test_an_observation_without_the_lidar_is_refused():
    state = RobotState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0), (0.0, 0.0))
    with pytest.raises(GymInputError, match="lidar reading of 2 beams"):
        ObservationMap(2, 30.0, (1.0, 0.0), 1.0, 4.0)(Observation(0.0, 0, state))


def test_the_reward_is_the_sum_of_its_weighted_terms():
    weights = RewardWeights(progress=2.0, arrival=5.0, collision=3.0, time=0.5)
    terms = weights.terms(progress=0.25, elapsed=0.1, new_contacts=2, arrived=True)
    assert terms == pytest.approx({"progress": 0.5, "time": -0.05, "collision": -6.0,
                                   "arrival": 5.0})  # fmt: skip
    assert RewardWeights.of({"time": 0.0}) == RewardWeights(time=0.0)


@pytest.mark.parametrize(
    ("weights", "message"),
    [({"speed": 1.0}, "unknown weight 'speed'"), ({"time": math.nan}, "reward.time: must be "
     "finite"), ({"arrival": "big"}, "reward.arrival: must be a number"), (3, "mapping")],
)  # fmt: skip
def test_bad_reward_weights_are_refused_by_name(weights, message):
    with pytest.raises(GymInputError, match=message):
        RewardWeights.of(weights)


@pytest.mark.parametrize("rate", [0, -5.0, math.inf, True, "10"])
def test_a_control_rate_that_is_not_a_positive_number_is_refused(rate):
    with pytest.raises(GymInputError, match="control_rate"):
        control_period(rate)


def test_the_default_lidar_is_the_schemas_ust10():
    spec = default_lidar()
    assert (spec.beams, spec.range_min, spec.range_max, spec.rate, spec.noise) == (
        720, 0.1, 30.0, 50.0, 0.001,
    )  # fmt: skip
    assert spec.fov == pytest.approx(math.radians(270))
