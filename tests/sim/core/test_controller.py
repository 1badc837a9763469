"""Speed profile, DDA reference and tracking law, without physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from planner.dda import dda
from sim.core.controller import (
    WHEEL_SPEED_HEADROOM,
    Gains,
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
    wheel_limit = WHEEL_SPEED_HEADROOM * GEOMETRY.max_wheel_speed
    for speed in (v[:-1], v[1:]):
        outer = (speed + np.abs(speed * curvature) * HALF_TRACK) / GEOMETRY.wheel_radius
        assert (outer <= wheel_limit + 1e-9).all()
    # Mid-arc, far from any speed change, the outer wheel turns at exactly its limit: the
    # profile is the fastest the wheels allow, not merely within it.
    middle = np.nonzero(path.segment_index == 1)[0]
    middle = middle[len(middle) // 2]
    if 0.8 * (1 + HALF_TRACK / radius) > wheel_limit * GEOMETRY.wheel_radius:
        outer = v[middle] * (1 + HALF_TRACK / radius) / GEOMETRY.wheel_radius
        assert outer == pytest.approx(wheel_limit, rel=1e-9)
    else:
        assert v[middle] == pytest.approx(0.8)
    times = profile.time
    assert (np.diff(times) > 0).all()


def test_a_speed_beyond_the_wheels_is_capped_and_says_so():
    line = Trajectory([Line((0, 0), (3, 0))])
    fast = speed_profile(line, dda(line), GEOMETRY, speed=5.0, accel=1.0)
    rim = WHEEL_SPEED_HEADROOM * GEOMETRY.max_wheel_speed * GEOMETRY.wheel_radius
    assert fast.speed_capped and fast.requested_speed == 5.0
    assert fast.cruise_speed == pytest.approx(rim)
    assert fast.speed.max() == pytest.approx(rim)
    slow = speed_profile(line, dda(line), GEOMETRY, speed=0.5, accel=1.0)
    assert not slow.speed_capped and slow.cruise_speed == 0.5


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


def _distance_to_polyline(points: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Distance [m] from each query point to the polyline through `points`."""
    start, end = points[:-1], points[1:]
    span = end - start
    length2 = np.maximum((span * span).sum(axis=1), 1e-300)
    offset = query[:, None, :] - start[None, :, :]
    u = np.clip((offset * span[None]).sum(axis=2) / length2, 0.0, 1.0)
    nearest = start[None] + u[..., None] * span[None]
    return np.hypot(*(query[:, None, :] - nearest).transpose(2, 0, 1)).min(axis=1)


def test_reference_walks_the_dda_points_in_time():
    trajectory = _s_curve()
    reference = reference_for(trajectory, GEOMETRY, 0.8, 1.0, 0.005)
    assert isinstance(reference, Reference)
    start = reference.sample(0.0)
    assert (start.x, start.y, start.arc_length) == (0.0, 0.0, 0.0)
    end = reference.sample(reference.duration)
    assert end.finished
    assert (end.x, end.y) == pytest.approx(trajectory.end)
    previous = start
    dt = 1 / 240
    samples = []
    for k in range(1, math.ceil(reference.duration / dt) + 2):
        sample = reference.sample(k * dt)
        assert sample.arc_length >= previous.arc_length
        # Never faster than cruise, and the heading turns at most as fast as v / r allows.
        assert sample.arc_length - previous.arc_length <= 0.8 * dt + 1e-12
        assert abs(sample.heading - previous.heading) <= 0.8 / 0.3 * dt * 1.05 + 1e-12
        samples.append((sample.x, sample.y))
        previous = sample
    assert previous.finished
    # The reference point lies on the DDA polyline, to float round-off.
    distance = _distance_to_polyline(reference.path.points, np.array(samples))
    assert distance.max() <= 1e-12


def test_reference_can_be_sampled_out_of_order():
    reference = reference_for(_s_curve(), GEOMETRY, 0.8, 1.0, 0.005)
    late = reference.sample(3.0)
    early = reference.sample(1.0)
    assert reference.sample(3.0) == late
    assert early.arc_length < late.arc_length


def _controller(trajectory: Trajectory, start_heading: float | None = None):
    reference = reference_for(trajectory, GEOMETRY, 0.8, 1.0, 0.005, start_heading)
    return TrackingController(reference, GEOMETRY, 1 / 240)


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
    # A left arc of radius 0.5 m; the robot sits on it, far behind the reference, so the
    # along-track term asks for far more than the wheels can give.
    arc = Trajectory([Arc((0.0, 0.5), 0.5, -math.pi / 2, math.pi)])
    controller = _controller(arc)
    t = 1.0
    now = controller.reference.sample(t)
    later = controller.reference.sample(t + 1 / 240)
    behind = 0.3  # [rad] along the arc
    angle = math.atan2(now.y - 0.5, now.x) - behind
    x, y, heading = 0.5 * math.cos(angle), 0.5 + 0.5 * math.sin(angle), angle + math.pi / 2
    left, right = controller.wheel_speeds(t, x, y, heading)
    assert max(abs(left), abs(right)) == pytest.approx(GEOMETRY.max_wheel_speed)
    # The unclipped command, from the tracking law written out here.
    gains = Gains()
    v_ref = (later.arc_length - now.arc_length) * 240
    w_ref = (later.heading - now.heading) * 240
    dx, dy = now.x - x, now.y - y
    e_x = math.cos(heading) * dx + math.sin(heading) * dy
    e_y = -math.sin(heading) * dx + math.cos(heading) * dy
    e_h = math.remainder(now.heading - heading, 2 * math.pi)
    v = v_ref * math.cos(e_h) + gains.along * e_x
    w = w_ref + v_ref * (gains.lateral * e_y + gains.heading * math.sin(e_h))
    w += gains.heading_rate * math.sin(e_h)
    peak = max(abs(v - w * HALF_TRACK), abs(v + w * HALF_TRACK))
    assert peak > 1.5 * GEOMETRY.max_wheel_rim_speed
    # Both wheels scaled by one factor: the commanded curvature w / v is kept.
    curvature = (right - left) / (HALF_TRACK * (right + left))
    assert curvature == pytest.approx(w / v, rel=1e-9)


def test_in_place_turn_turns_the_wheels_opposite_ways():
    controller = _controller(Trajectory([Line((0, 0), (0, 2))]), start_heading=0.0)
    turn = controller.reference.profile.turn
    t = 0.5 * turn.duration
    sample = controller.reference.sample(t)
    assert (sample.x, sample.y) == (0.0, 0.0)
    left, right = controller.wheel_speeds(t, 0.0, 0.0, sample.heading)
    assert left == pytest.approx(-right) and right > 0


def test_a_long_slow_turn_holds_its_peak_yaw_rate_between_the_ramps():
    line = Trajectory([Line((0, 0), (0, 2))])
    # At 0.1 m/s the rims reach cruise after 5 mm of a 126 mm quarter turn.
    turn = speed_profile(line, dda(line), GEOMETRY, 0.1, 1.0, start_heading=0.0).turn
    ramp = turn.rate / turn.accel
    assert 2 * ramp < turn.duration
    assert turn.rate == pytest.approx(0.1 / HALF_TRACK)
    for t in (ramp + 0.01, 0.5 * turn.duration, turn.duration - ramp - 0.01):
        dt = 1e-4
        rate = (turn.heading_at(t + dt) - turn.heading_at(t)) / dt
        assert rate == pytest.approx(turn.rate, rel=1e-9)
    # The ramps: constant yaw acceleration from rest, and the quarter turn complete.
    assert turn.heading_at(0.5 * ramp) == pytest.approx(0.5 * turn.accel * (0.5 * ramp) ** 2)
    assert turn.heading_at(turn.duration) == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(("name", "value"), [("speed", 0.0), ("accel", -1.0), ("speed", math.nan)])
def test_invalid_limits_are_refused(name, value):
    line = Trajectory([Line((0, 0), (1, 0))])
    limits = {"speed": 0.8, "accel": 1.0, name: value}
    with pytest.raises(ValueError, match=name):
        speed_profile(line, dda(line), GEOMETRY, **limits)
