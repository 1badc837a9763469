"""Speed profile, DDA reference and tracking law, without physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from planner.dda import dda
from sim.core.controller import (
    WHEEL_SPEED_HEADROOM,
    Reference,
    TrackingController,
    reference_for,
    speed_profile,
)
from sim.core.robot import load_robot_geometry

GEOMETRY = load_robot_geometry()
HALF_TRACK = 0.5 * GEOMETRY.track_width


def _s_curve(radius: float = 0.3) -> Trajectory:
    """A line, a left arc, a right arc and a line: G1, with curvature jumps."""
    first = Line((0.0, 0.0), (1.0, 0.0))
    left = Arc((1.0, radius), radius, -math.pi / 2, math.pi / 2)
    right = Arc((1.0 + 2 * radius, radius), radius, math.pi, -math.pi / 2)
    end = right.end
    last = Line(end, (end[0] + 1.0, end[1]))
    trajectory = Trajectory([first, left, right, last])
    assert trajectory.is_g1()
    return trajectory


def test_straight_line_profile_is_a_trapezoid():
    line = Trajectory([Line((0, 0), (3, 0))])
    profile = speed_profile(line, dda(line), GEOMETRY, speed=0.8, accel=1.0)
    # 3 m at 0.8 m/s plus the 0.8 s lost ramping up and down at 1 m/s².
    assert profile.ideal_time == pytest.approx(3.0 / 0.8 + 0.8, rel=1e-3)
    assert profile.speed[0] == 0.0 and profile.speed[-1] == 0.0
    assert profile.speed.max() == pytest.approx(0.8)
    assert profile.turn is None


def test_short_line_never_reaches_cruise_speed():
    line = Trajectory([Line((0, 0), (0.2, 0))])
    profile = speed_profile(line, dda(line), GEOMETRY, speed=0.8, accel=1.0)
    assert profile.speed.max() == pytest.approx(math.sqrt(0.2), rel=1e-2)
    assert profile.ideal_time == pytest.approx(2 * math.sqrt(0.2), rel=1e-2)


@pytest.mark.parametrize("radius", [0.1, 0.3, 1.0])
def test_profile_respects_speed_acceleration_and_wheel_limits(radius):
    trajectory = _s_curve(radius)
    path = dda(trajectory)
    accel = 0.7
    profile = speed_profile(trajectory, path, GEOMETRY, speed=0.8, accel=accel)
    v = profile.speed
    assert (v <= 0.8 + 1e-12).all()
    # v² changes by at most 2·a·Δs over each increment: the acceleration limit.
    assert (np.abs(np.diff(v * v)) <= 2 * accel * path.step_lengths + 1e-12).all()
    curvature = np.array([seg.curvature for seg in trajectory.segments])[path.segment_index]
    for speed in (v[:-1], v[1:]):
        outer = (speed + np.abs(speed * curvature) * HALF_TRACK) / GEOMETRY.wheel_radius
        assert (outer <= WHEEL_SPEED_HEADROOM * GEOMETRY.max_wheel_speed + 1e-9).all()
    # Tight arcs are slower than the cruise speed: the profile brakes before them.
    if radius < 0.5:
        first_arc = int(np.argmax(path.segment_index == 1))
        assert v[first_arc] < 0.8
        assert v[first_arc] == pytest.approx(profile.speed_limit[first_arc])
    times = profile.time
    assert (np.diff(times) > 0).all()


def test_a_heading_mismatch_adds_an_in_place_turn():
    line = Trajectory([Line((0, 0), (0, 2))])  # heading +pi/2
    straight = speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, start_heading=math.pi / 2)
    turning = speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, start_heading=0.0)
    assert straight.turn is None
    turn = turning.turn
    assert turn is not None and turn.angle == pytest.approx(math.pi / 2)
    # Each wheel rim covers a quarter circle of radius track/2 from rest to rest at 1 m/s².
    rim = math.pi / 2 * HALF_TRACK
    expected = 2 * math.sqrt(rim / 1.0) if rim < 0.8**2 else rim / 0.8 + 0.8
    assert turn.duration == pytest.approx(expected)
    assert turning.ideal_time == pytest.approx(straight.ideal_time + expected)
    assert turn.heading_at(0.0) == 0.0
    assert turn.heading_at(turn.duration) == pytest.approx(math.pi / 2)
    # The shorter way round: facing 0.1 rad past -pi/2, turning right is shorter than left.
    wrapped = speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, start_heading=-math.pi / 2 - 0.1)
    assert wrapped.turn.angle == pytest.approx(-(math.pi - 0.1))


def test_reference_walks_the_dda_points_in_time():
    trajectory = _s_curve()
    reference = reference_for(trajectory, GEOMETRY, 0.8, 1.0, 0.005)
    assert isinstance(reference, Reference)
    start = reference.sample(0.0)
    assert (start.x, start.y, start.arc_length) == (0.0, 0.0, 0.0)
    end = reference.sample(reference.duration)
    assert end.finished
    assert (end.x, end.y) == pytest.approx(trajectory.end)
    points = reference.path.points
    previous = start
    dt = 1 / 240
    for k in range(1, math.ceil(reference.duration / dt) + 2):
        sample = reference.sample(k * dt)
        assert sample.arc_length >= previous.arc_length
        # Never faster than cruise, and the heading turns at most as fast as v / r allows.
        assert sample.arc_length - previous.arc_length <= 0.8 * dt + 1e-12
        assert abs(sample.heading - previous.heading) <= 0.8 / 0.3 * dt * 1.05 + 1e-12
        # The reference point lies on the DDA polyline (within float round-off).
        nearest = np.hypot(*(points - (sample.x, sample.y)).T).min()
        assert nearest <= 0.005
        previous = sample
    assert previous.finished


def test_reference_can_be_sampled_out_of_order():
    reference = reference_for(_s_curve(), GEOMETRY, 0.8, 1.0, 0.005)
    late = reference.sample(3.0)
    early = reference.sample(1.0)
    assert reference.sample(3.0) == late
    assert early.arc_length < late.arc_length


def _controller(trajectory: Trajectory, start_heading: float | None = None):
    reference = reference_for(trajectory, GEOMETRY, 0.8, 1.0, 0.005, start_heading)
    return TrackingController(reference, GEOMETRY, 1 / 240, trajectory.end, 0.05)


def test_on_the_reference_the_command_is_the_feed_forward():
    trajectory = _s_curve()
    controller = _controller(trajectory)
    t = 1.5
    now = controller.reference.sample(t)
    later = controller.reference.sample(t + 1 / 240)
    left, right = controller.wheel_speeds(t, now.x, now.y, now.heading)
    v = (later.arc_length - now.arc_length) * 240
    w = (later.heading - now.heading) * 240
    assert left == pytest.approx((v - w * HALF_TRACK) / GEOMETRY.wheel_radius)
    assert right == pytest.approx((v + w * HALF_TRACK) / GEOMETRY.wheel_radius)


def test_feedback_steers_back_towards_the_path():
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    t = 2.0
    now = controller.reference.sample(t)
    left, right = controller.wheel_speeds(t, now.x, now.y - 0.02, 0.0)
    assert right > left  # right of the path: turn left
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    left, right = controller.wheel_speeds(t, now.x, now.y + 0.02, 0.0)
    assert left > right
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    behind = controller.wheel_speeds(t, now.x - 0.02, now.y, 0.0)
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    on_time = controller.wheel_speeds(t, now.x, now.y, 0.0)
    assert sum(behind) > sum(on_time)


def test_wheel_commands_stay_within_the_limit_and_keep_the_curvature():
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    now = controller.reference.sample(2.0)
    # Far behind the reference: the along-track term asks for more than the wheels can give.
    left, right = controller.wheel_speeds(2.0, now.x - 10.0, now.y, 0.0)
    assert max(abs(left), abs(right)) == pytest.approx(GEOMETRY.max_wheel_speed)


def test_in_place_turn_turns_the_wheels_opposite_ways():
    controller = _controller(Trajectory([Line((0, 0), (0, 2))]), start_heading=0.0)
    turn = controller.reference.profile.turn
    t = 0.5 * turn.duration
    sample = controller.reference.sample(t)
    assert (sample.x, sample.y) == (0.0, 0.0)
    left, right = controller.wheel_speeds(t, 0.0, 0.0, sample.heading)
    assert left == pytest.approx(-right) and right > 0


def test_arrival_needs_the_reference_finished_and_the_goal_within_tolerance():
    controller = _controller(Trajectory([Line((0, 0), (1, 0))]))
    duration = controller.reference.duration
    assert not controller.arrived(duration - 0.01, 1.0, 0.0)
    assert controller.arrived(duration, 1.0, 0.04)
    assert not controller.arrived(duration, 1.0, 0.06)


@pytest.mark.parametrize(("name", "value"), [("speed", 0.0), ("accel", -1.0), ("speed", math.nan)])
def test_invalid_limits_are_refused(name, value):
    line = Trajectory([Line((0, 0), (1, 0))])
    limits = {"speed": 0.8, "accel": 1.0, name: value}
    with pytest.raises(ValueError, match=name):
        speed_profile(line, dda(line), GEOMETRY, **limits)
