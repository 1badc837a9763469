"""The observation space's bounds and clipping, and the action's full scale: each number by a
closed form, at and just beyond its bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.loop import Observation, RobotState, SensorReading
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.sensors import LidarScan
from sim.gym.interface import ActionMap, GymInputError, ObservationMap, control_period


def _seen(x=0.0, y=0.0, heading=0.0, vx=0.0, vy=0.0, yaw_rate=0.0, ranges=(1.0, 1.0)):
    state = RobotState(x, y, heading, vx, vy, yaw_rate, (0.0, 0.0), (0.0, 0.0))
    scan = LidarScan((x, y, heading), np.zeros(len(ranges)), np.array(ranges, dtype=float))
    return Observation(0.0, 0, state, {"lidar": SensorReading(0.0, scan)})


def test_the_jackals_full_scale_is_the_documented_one():
    # docs/gym.md: 2.22 m/s and 7.97 rad/s for the Jackal, whose rims turn it about
    # (1 + (0.262 / 0.37559)²) times its track.
    actions = ActionMap.for_robot(load_robot_geometry(ROBOT_MODELS["jackal"]))
    assert actions.max_speed == pytest.approx(2.22, abs=0.005)
    assert actions.max_yaw_rate == pytest.approx(7.97, abs=0.005)
    assert actions.max_yaw_rate == pytest.approx(
        2 * actions.max_speed / ((1 + (0.262 / 0.37559) ** 2) * 0.37559)
    )


def test_full_scale_is_the_rim_speed_and_the_wheels_turning_opposite():
    actions = ActionMap(8.0, 0.25, 0.4)
    assert actions.max_speed == 2.0
    # Wheels at +-2 m/s on a 0.4 m track turn the body at 4 / 0.4 rad/s.
    assert actions.max_yaw_rate == pytest.approx(10.0)
    assert actions.wheel_speeds((0.0, 0.5)) == pytest.approx((-4.0, 4.0))
    assert actions.wheel_speeds((-0.5, 0.0)) == pytest.approx((-4.0, -4.0))


def test_a_pair_just_within_the_limit_is_not_scaled_and_one_beyond_is():
    actions = ActionMap(8.0, 0.25, 0.4)
    # (0.5, 0.5): 1 m/s and 5 rad/s, wheels at (1 -+ 1) / 0.25: (0, 8), exactly the limit.
    assert actions.wheel_speeds((0.5, 0.5)) == pytest.approx((0.0, 8.0))
    assert actions.wheel_speeds((0.5, 0.499)) == pytest.approx((0.008, 7.992))
    # (0.6, 0.5): 1.2 m/s and 5 rad/s, (0.8, 8.8) asked; scaled by 8 / 8.8.
    assert actions.wheel_speeds((0.6, 0.5)) == pytest.approx((0.8 * 8 / 8.8, 8.0))
    assert actions.wheel_speeds((-0.6, -0.5)) == pytest.approx((-0.8 * 8 / 8.8, -8.0))
    # The larger wheel in magnitude may be the negative one.
    assert actions.wheel_speeds((-0.6, 0.5)) == pytest.approx((-8.0, -0.8 * 8 / 8.8))


def test_components_beyond_one_are_clipped_before_the_map():
    actions = ActionMap(8.0, 0.25, 0.4)
    assert actions.wheel_speeds((3.0, 0.0)) == actions.wheel_speeds((1.0, 0.0)) == (8.0, 8.0)
    assert actions.wheel_speeds((-3.0, 0.0)) == (-8.0, -8.0)
    wheels = ActionMap(8.0, 0.25, 0.4, mode="wheels")
    assert wheels.wheel_speeds((-1.5, 1.0)) == (-8.0, 8.0)
    assert wheels.wheel_speeds([[0.25], [-0.5]]) == (2.0, -4.0)


@pytest.mark.parametrize("name", ["max_wheel_speed", "wheel_radius", "turning_track"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.inf, math.nan])
def test_every_robot_number_of_the_action_map_is_checked(name, value):
    numbers = {"max_wheel_speed": 8.0, "wheel_radius": 0.25, "turning_track": 0.4} | {name: value}
    with pytest.raises(GymInputError, match=f"{name}: must be finite and > 0"):
        ActionMap(**numbers)


def test_polar_bounds_are_the_goal_range_and_a_half_turn_each_way():
    features = ObservationMap(3, 12.0, (0.0, 0.0), max_speed=1.5, max_yaw_rate=4.0, goal_range=7.0)
    bounds = features.bounds()
    assert set(bounds) == {"scan", "goal", "velocity"}
    low, high = bounds["scan"]
    assert low.tolist() == [0.0] * 3 and high.tolist() == [12.0] * 3
    low, high = bounds["goal"]
    assert low.tolist() == pytest.approx([0.0, -math.pi]) and high.tolist() == pytest.approx(
        [7.0, math.pi]
    )
    low, high = bounds["velocity"]
    assert low.tolist() == [-3.0, -8.0] and high.tolist() == [3.0, 8.0]
    assert all(a.dtype == np.float32 for pair in bounds.values() for a in pair)


def test_cartesian_bounds_are_a_square_of_the_goal_range():
    features = ObservationMap(1, 12.0, (0.0, 0.0), 1.5, 4.0, goal_frame="cartesian", goal_range=7.0)
    low, high = features.bounds()["goal"]
    assert low.tolist() == [-7.0, -7.0] and high.tolist() == [7.0, 7.0]


@pytest.mark.parametrize("frame", ["polar", "cartesian"])
def test_a_goal_just_within_its_range_reads_unclipped_and_one_beyond_at_the_range(frame):
    # Goal 5 m away along (3, 4) from a robot at (1, 1) heading along +y.
    features = ObservationMap(2, 30.0, (4.0, 5.0), 1.0, 4.0, frame, goal_range=5.0 + 1e-4)
    seen = _seen(1.0, 1.0, math.pi / 2)
    ahead, left = 4.0, -3.0
    polar = [5.0, math.atan2(left, ahead)]
    expected = polar if frame == "polar" else [ahead, left]
    assert features(seen)["goal"].tolist() == pytest.approx(expected, abs=1e-6)
    shorter = ObservationMap(2, 30.0, (4.0, 5.0), 1.0, 4.0, frame, goal_range=4.0)
    got = shorter(seen)["goal"].tolist()
    clipped = [4.0, polar[1]] if frame == "polar" else [ahead * 0.8, left * 0.8]
    assert got == pytest.approx(clipped, abs=1e-6)
    assert shorter.goal_distance(seen) == pytest.approx(5.0)


def test_a_goal_under_the_robot_reads_zero():
    seen = _seen(2.0, -1.0, 0.7)
    for frame in ("polar", "cartesian"):
        features = ObservationMap(2, 30.0, (2.0, -1.0), 1.0, 4.0, frame)
        assert features(seen)["goal"].tolist() == [0.0, 0.0]
        assert features.goal_distance(seen) == 0.0


def test_the_goal_distance_is_the_base_to_goal_distance_unclipped():
    features = ObservationMap(2, 30.0, (-2.0, 3.0), 1.0, 4.0, goal_range=1.0)
    assert features.goal_distance(_seen(1.0, -1.0, 2.0)) == pytest.approx(5.0)


@pytest.mark.parametrize("heading", [0.0, 0.6, -2.4])
def test_the_velocity_is_clipped_at_twice_the_full_scale_each_way(heading):
    features = ObservationMap(2, 30.0, (1.0, 0.0), max_speed=1.5, max_yaw_rate=4.0)
    c, s = math.cos(heading), math.sin(heading)
    for speed, yaw_rate, want in [
        (2.9, 7.9, [2.9, 7.9]), (3.1, 8.1, [3.0, 8.0]), (-3.1, -8.1, [-3.0, -8.0]),
        (-2.9, -7.9, [-2.9, -7.9]),
    ]:  # fmt: skip
        # A sideways slip adds to vx, vy without adding to the speed along the heading.
        seen = _seen(heading=heading, vx=speed * c - 0.4 * s, vy=speed * s + 0.4 * c,
                     yaw_rate=yaw_rate)  # fmt: skip
        assert features(seen)["velocity"].tolist() == pytest.approx(want, abs=1e-6)


def test_the_scan_reads_in_range_values_as_they_are_and_clips_the_rest():
    features = ObservationMap(5, 10.0, (1.0, 0.0), 1.0, 4.0)
    seen = _seen(ranges=(9.999, 10.001, -0.5, math.inf, math.nan))
    assert features(seen)["scan"].tolist() == pytest.approx([9.999, 10.0, 0.0, 10.0, 0.0])
    with pytest.raises(GymInputError, match="lidar reading of 4 beams"):
        ObservationMap(4, 10.0, (1.0, 0.0), 1.0, 4.0)(seen)


@pytest.mark.parametrize("reach", [0.0, -1.0, math.inf, math.nan])
def test_a_goal_range_that_is_not_positive_and_finite_is_refused(reach):
    with pytest.raises(GymInputError, match="goal_range: must be finite and > 0"):
        ObservationMap(2, 30.0, (1.0, 0.0), 1.0, 4.0, goal_range=reach)


def test_an_unknown_goal_frame_is_refused_with_the_choices():
    with pytest.raises(GymInputError, match="polar, cartesian"):
        ObservationMap(2, 30.0, (1.0, 0.0), 1.0, 4.0, goal_frame="spherical")


def test_the_control_period_is_the_rates_reciprocal():
    assert control_period(4) == 0.25
    assert control_period(20.0) == pytest.approx(0.05)
    assert isinstance(control_period(4), float)


def test_a_near_goal_is_clipped_to_a_goal_range_under_a_metre():
    # The goal 0.8 m away along (0.6, 0.8) reads 0.5 m away in its direction.
    features = ObservationMap(2, 30.0, (0.48, 0.64), 1.0, 4.0, "cartesian", goal_range=0.5)
    assert features(_seen())["goal"].tolist() == pytest.approx([0.3, 0.4], abs=1e-6)
    polar = ObservationMap(2, 30.0, (0.48, 0.64), 1.0, 4.0, "polar", goal_range=0.5)
    assert polar(_seen())["goal"].tolist() == pytest.approx([0.5, math.atan2(0.64, 0.48)])


def test_a_mode_read_at_run_time_maps_as_its_literal_does():
    # A mode read from a file or the command line is an equal string, not the same object.
    mode = "".join(["whe", "els"])
    assert mode == "wheels"
    actions = ActionMap(8.0, 0.25, 0.4, mode=mode)
    assert actions.wheel_speeds((0.5, -0.25)) == (4.0, -2.0)


def test_a_control_rate_under_one_hertz_is_a_period_over_a_second():
    assert control_period(0.5) == 2.0


def test_a_scan_of_the_ust10_s_720_beams_is_read_and_one_of_fewer_refused():
    features = ObservationMap(720, 30.0, (5.0, 0.0), 1.0, 4.0)
    assert features(_seen(ranges=[2.0] * 720))["scan"].shape == (720,)
    with pytest.raises(GymInputError, match="720 beams"):
        features(_seen(ranges=[2.0] * 719))


def test_a_goal_frame_named_at_run_time_is_the_frame_it_names():
    seen = _seen(0.0, 0.0, 0.0)
    polar = ObservationMap(2, 30.0, (3.0, 4.0), 1.0, 4.0, "".join(["po", "lar"]))
    assert polar(seen)["goal"] == pytest.approx([5.0, math.atan2(4.0, 3.0)])
    assert polar.bounds()["goal"][1].tolist() == pytest.approx([polar.goal_range, math.pi])
