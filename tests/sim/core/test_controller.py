"""Speed profile, DDA reference and tracking law, without physics."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from planner.dda import dda
from planner.trajectory import G1_POSITION_TOL
from sim.core.controller import (
    HEADING_TOLERANCE,
    LOOKAHEAD,
    WHEEL_SPEED_HEADROOM,
    Gains,
    Reference,
    ReferenceSample,
    StopAndTurnReference,
    TrackingController,
    TurnProfile,
    g1_pieces,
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


def _tracking_law(reference, t: float, pose, gains: Gains) -> tuple[float, float]:
    """The unclipped speed and yaw rate of the tracking law, written out here."""
    x, y, heading = pose
    now, later = reference.sample(t), reference.sample(t + 1 / 240)
    v_ref = (later.arc_length - now.arc_length) * 240
    w_ref = (later.heading - now.heading) * 240
    dx, dy = now.x - x, now.y - y
    e_x = math.cos(heading) * dx + math.sin(heading) * dy
    e_y = -math.sin(heading) * dx + math.cos(heading) * dy
    e_h = math.remainder(now.heading - heading, 2 * math.pi)
    v = v_ref * math.cos(e_h) + gains.along * e_x
    w = w_ref + v_ref * (gains.lateral * e_y + gains.heading * math.sin(e_h))
    return v, w + gains.heading_rate * math.sin(e_h)


def test_wheel_commands_stay_within_the_limit_and_keep_the_curvature():
    # A left arc of radius 0.5 m; the robot sits 5 cm left of the reference, turned 0.3 rad
    # further left, so the tracking law asks for a yaw rate the wheels cannot give.
    arc = Trajectory([Arc((0.0, 0.5), 0.5, -math.pi / 2, math.pi)])
    controller = _controller(arc)
    t = 1.0
    now = controller.reference.sample(t)
    x = now.x - 0.05 * math.sin(now.heading)
    y = now.y + 0.05 * math.cos(now.heading)
    heading = now.heading + 0.3
    left, right = controller.wheel_speeds(t, x, y, heading)
    assert controller.target(t) == now  # within the look-ahead: the reference did not wait
    assert max(abs(left), abs(right)) == pytest.approx(GEOMETRY.max_wheel_speed)
    v, w = _tracking_law(controller.reference, t, (x, y, heading), Gains())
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


@pytest.mark.parametrize(
    ("name", "value"),
    [("speed", 0.0), ("speed", -0.5), ("speed", math.nan), ("speed", math.inf), ("accel", 0.0),
     ("accel", -1.0),
     ("accel", math.inf)],
)  # fmt: skip
def test_invalid_limits_are_refused(name, value):
    line = Trajectory([Line((0, 0), (1, 0))])
    limits = {"speed": 0.8, "accel": 1.0, name: value}
    with pytest.raises(ValueError, match=name):
        speed_profile(line, dda(line), GEOMETRY, **limits)


def test_the_turn_time_follows_the_rims_trapezoid_at_any_acceleration():
    # At 2 m/s² the wheels' 0.8 m/s would need 0.16 m of rim travel to reach and leave: a
    # quarter turn's rim arc is shorter, so it is a triangle, 2 sqrt(d / a).
    line = Trajectory([Line((0, 0), (0, 2))])
    rim = math.pi / 2 * HALF_TRACK
    short = speed_profile(line, dda(line), GEOMETRY, 0.8, 2.0, start_heading=0.0)
    assert short.turn.duration == pytest.approx(2 * math.sqrt(rim / 2.0), rel=1e-12)
    # At 0.1 m/s and 0.5 m/s² it cruises: d / v to cover it, plus v / a lost on the ramps.
    # At 0.3 m/s and 2 m/s² too, since 0.3² / 2 m are less than the rim arc.
    cruising = speed_profile(line, dda(line), GEOMETRY, 0.3, 2.0, start_heading=0.0)
    assert cruising.turn.duration == pytest.approx(rim / 0.3 + 0.3 / 2.0, rel=1e-12)
    long = speed_profile(line, dda(line), GEOMETRY, 0.1, 0.5, start_heading=0.0)
    assert long.turn.duration == pytest.approx(rim / 0.1 + 0.1 / 0.5, rel=1e-12)
    assert long.turn.rate == pytest.approx(0.1 / HALF_TRACK, rel=1e-12)
    assert long.turn.accel == pytest.approx(0.5 / HALF_TRACK, rel=1e-12)
    assert long.turn_time == long.turn.duration
    assert long.time[0] == long.turn.duration
    assert speed_profile(line, dda(line), GEOMETRY, 0.1, 0.5).turn_time == 0.0


def test_a_short_clockwise_turn_is_a_triangle_of_yaw_rate():
    # 2 rad clockwise from 1 rad at 2 rad/s²: the peak rate of 3 rad/s is never reached, so
    # the turn takes 2 sqrt(2 / 2) = 2 s, each half at constant yaw acceleration.
    turn = TurnProfile(start_heading=1.0, angle=-2.0, rate=3.0, accel=2.0, duration=2.0)
    assert turn.heading_at(-1.0) == 1.0
    assert turn.heading_at(0.4) == pytest.approx(1.0 - 0.16, rel=1e-15)
    assert turn.heading_at(0.5) == pytest.approx(1.0 - 0.25, rel=1e-15)
    assert turn.heading_at(1.0) == pytest.approx(0.0, abs=1e-15)
    assert turn.heading_at(1.5) == pytest.approx(1.0 - 1.75, rel=1e-15)
    assert turn.heading_at(5.0) == -1.0


def test_a_long_clockwise_turn_ramps_cruises_and_ramps():
    # 2 rad clockwise at 0.5 rad/s peak and 2 rad/s²: 0.25 s ramps and 2 / 0.5 + 0.5 / 2 s.
    turn = TurnProfile(start_heading=1.0, angle=-2.0, rate=0.5, accel=2.0, duration=4.25)
    assert turn.heading_at(0.125) == pytest.approx(1.0 - 0.015625, rel=1e-15)
    assert turn.heading_at(1.0) == pytest.approx(1.0 - (0.0625 + 0.375), rel=1e-15)
    assert turn.heading_at(4.125) == pytest.approx(1.0 - (2.0 - 0.015625), rel=1e-15)
    assert turn.heading_at(4.25) == -1.0


def test_a_heading_error_within_the_tolerance_plans_no_turn():
    line = Trajectory([Line((0, 0), (1, 0))])
    path = dda(line)
    # wrap_angle's sum with pi leaves steps of 2**-51 rad, so go one thousand of them either side.
    within = speed_profile(line, path, GEOMETRY, 0.8, 1.0, start_heading=-HEADING_TOLERANCE + 1e-12)
    assert within.turn is None
    past = speed_profile(line, path, GEOMETRY, 0.8, 1.0, start_heading=-HEADING_TOLERANCE - 1e-12)
    assert past.turn is not None
    assert past.turn.angle == pytest.approx(HEADING_TOLERANCE + 1e-12, rel=1e-9)


@pytest.mark.parametrize(
    ("headroom", "refused"),
    [(0.0, True), (-0.5, True), (1e-3, False), (1.0, False),
     (math.nextafter(1.0, 2.0), True)],
)  # fmt: skip
def test_the_headroom_must_lie_in_0_exclusive_to_1_inclusive(headroom, refused):
    line = Trajectory([Line((0, 0), (1, 0))])
    if refused:
        with pytest.raises(ValueError, match="headroom"):
            speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, headroom=headroom)
    else:
        profile = speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, headroom=headroom)
        rim = headroom * GEOMETRY.max_wheel_rim_speed
        assert profile.cruise_speed == min(0.8, rim)


def test_the_reference_moves_at_constant_acceleration_then_cruise_then_braking():
    # 3 m at 0.5 m/s and 0.25 m/s²: 2 s and 0.5 m to reach cruise, 4 s cruising, 2 s braking.
    line = Trajectory([Line((0, 0), (3, 0))])
    reference = reference_for(line, GEOMETRY, 0.5, 0.25, 0.005)
    assert reference.duration == pytest.approx(8.0, rel=1e-12)
    expected = {
        0.0: 0.0, 0.3: 0.5 * 0.25 * 0.3**2, 1.234: 0.5 * 0.25 * 1.234**2,
        2.0: 0.5, 3.3: 0.5 + 0.5 * 1.3, 7.1: 3.0 - 0.5 * 0.25 * 0.9**2,
    }  # fmt: skip
    for t, s in expected.items():
        sample = reference.sample(t)
        assert sample.arc_length == pytest.approx(s, rel=1e-9, abs=1e-12), t
        assert (sample.x, sample.y) == pytest.approx((s, 0.0), rel=1e-9, abs=1e-12), t
        assert sample.heading == 0.0 and not sample.finished
    end = reference.sample(8.0)
    assert end.finished and (end.x, end.y, end.arc_length) == pytest.approx((3.0, 0.0, 3.0))


def test_during_the_turn_the_reference_stands_at_the_start_and_turns():
    reference = reference_for(Trajectory([Line((1, 2), (1, 4))]), GEOMETRY, 0.8, 1.0, 0.005, 0.0)
    turn = reference.profile.turn
    for t in (0.0, 0.3 * turn.duration, math.nextafter(turn.duration, 0.0)):
        sample = reference.sample(t)
        assert (sample.x, sample.y, sample.arc_length) == (1.0, 2.0, 0.0)
        assert sample.heading == turn.heading_at(t) and not sample.finished
    assert reference.sample(turn.duration).heading == pytest.approx(math.pi / 2, rel=1e-12)


def test_on_an_arc_the_reference_heading_is_interpolated_between_increment_midpoints():
    arc = Trajectory([Arc((0.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)])
    reference = reference_for(arc, GEOMETRY, 0.3, 1.0, 0.005)
    points = reference.path.points
    increments = np.diff(points, axis=0)
    direction = np.unwrap(np.arctan2(increments[:, 1], increments[:, 0]))
    half = 0.5 * np.hypot(*increments.T)
    times, speed = reference.profile.time, reference.profile.speed
    cruising = np.nonzero((speed[:-1] == 0.3) & (speed[1:] == 0.3))[0]
    for i in cruising[:: len(cruising) // 7]:
        # At an increment's midpoint, its own direction; at a DDA point, the directions on
        # either side weighted by the distance from their midpoints.
        midpoint = reference.sample(times[i] + half[i] / 0.3)
        assert midpoint.heading == pytest.approx(direction[i], abs=1e-12)
        weight = half[i - 1] / (half[i - 1] + half[i])
        between = direction[i - 1] + weight * (direction[i] - direction[i - 1])
        assert reference.sample(times[i]).heading == pytest.approx(between, abs=1e-12)
    # Before the first increment's midpoint and past the last's, the heading is theirs.
    assert reference.sample(0.5 * times[1]).heading == direction[0]
    assert reference.sample(times[-1] - 1e-6).heading == direction[-1]
    assert reference.sample(times[-1]).heading == direction[-1]


def test_the_target_is_the_sample_the_last_command_steered_to():
    controller = _controller(Trajectory([Line((0, 0), (4, 0))]))
    period = controller.control_period
    before = controller.target(2.0)
    assert before == controller.reference.sample(2.0)  # before any command: the clock's
    now = controller.reference.sample(2.0)
    controller.wheel_speeds(2.0, now.x, now.y, 0.0)
    assert controller.target(2.0) == now and controller.target(2.0 + 5e-10) == now
    later = 2.0 + period
    assert controller.target(later) == controller.reference.sample(later)
    # The next command, on time, steers to the reference one period on.
    ahead = controller.reference.sample(later)
    controller.wheel_speeds(later, ahead.x, ahead.y, 0.0)
    assert controller.target(later) == ahead and controller.delay == 0.0


def test_the_reference_waits_for_a_robot_that_lags():
    # The robot stands still at the start of a 4 m line: the reference runs on until it is
    # the look-ahead ahead of it, then waits there, at the profile's speed for that point.
    line = Trajectory([Line((0, 0), (4, 0))])
    controller = _controller(line)
    reference, period = controller.reference, controller.control_period
    for k in range(481):
        controller.wheel_speeds(k * period, 0.0, 0.0, 0.0)
    target = controller.target(480 * period)
    assert target.arc_length == pytest.approx(LOOKAHEAD, rel=1e-9)
    waited = 480 * period - reference.time_at(LOOKAHEAD)
    assert controller.delay == pytest.approx(waited, abs=1e-9) and waited > 1.5
    # The robot catches up with it: the reference runs on with the clock, from where it
    # waited, and feeds forward the profile's speed there.
    clock = 480 * period - controller.delay
    left, right = controller.wheel_speeds(481 * period, target.x, target.y, 0.0)
    resumed = reference.sample(clock + period)
    assert controller.target(481 * period).arc_length == pytest.approx(resumed.arc_length)
    assert controller.delay == pytest.approx(waited, abs=1e-9)
    ahead = reference.sample(clock + 2 * period)
    speed = (ahead.arc_length - controller.target(481 * period).arc_length) / period
    along = controller.target(481 * period).x - target.x
    assert 0.5 * (left + right) * GEOMETRY.wheel_radius == pytest.approx(
        speed + Gains().along * along, rel=1e-9
    )
    profile = reference.profile
    assert speed == pytest.approx(
        np.interp(target.arc_length, profile.arc_length, profile.speed), rel=0.02
    )
    # A robot that jumps back does not pull the reference back.
    reached = controller.target(481 * period).arc_length
    controller.wheel_speeds(482 * period, 0.0, 0.0, 0.0)
    assert controller.target(482 * period).arc_length == pytest.approx(reached, rel=1e-12)


def test_off_the_reference_the_command_is_the_tracking_law():
    # 2 mm behind, 1 mm left of the path and 0.01 rad off its heading, on a left arc.
    arc = Trajectory([Arc((0.0, 1.0), 1.0, -math.pi / 2, math.pi)])
    controller = _controller(arc)
    t = 1.5
    now = controller.reference.sample(t)
    x, y, heading = now.x - 0.002, now.y + 0.001, now.heading + 0.01
    left, right = controller.wheel_speeds(t, x, y, heading)
    # The default gains spelled out, so that a changed default shows.
    v, w = _tracking_law(controller.reference, t, (x, y, heading), Gains(8.0, 150.0, 25.0, 8.0))
    assert max(abs(left), abs(right)) < GEOMETRY.max_wheel_speed
    assert left == pytest.approx((v - w * HALF_TRACK) / GEOMETRY.wheel_radius, rel=1e-12)
    assert right == pytest.approx((v + w * HALF_TRACK) / GEOMETRY.wheel_radius, rel=1e-12)


@pytest.mark.parametrize("period", [0.0, -0.01, math.inf, math.nan])
def test_an_invalid_control_period_is_refused(period):
    reference = reference_for(Trajectory([Line((0, 0), (1, 0))]), GEOMETRY, 0.8, 1.0, 0.005)
    with pytest.raises(ValueError, match="control_period"):
        TrackingController(reference, GEOMETRY, period)


def _left_square(loops: int = 1) -> Trajectory:
    """The sides of a 1 m square, driven `loops` times round, turning left at each corner:
    headings 0, pi/2, pi, -pi/2, 0, ..."""
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] * loops + [(0.0, 0.0)]
    return Trajectory([Line(a, b) for a, b in itertools.pairwise(corners)])


def test_a_path_is_split_at_its_corners_only():
    square = _left_square()
    assert g1_pieces(square) == [Trajectory([segment]) for segment in square.segments]
    # A line and the arc it meets tangentially are one piece; the corner after them is not.
    first = Line((0.0, 0.0), (1.0, 0.0))
    arc = Arc((1.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)
    away = Line((2.0, 1.0), (3.0, 1.0))
    back = Line((3.0, 1.0), (3.0, 0.0))
    pieces = g1_pieces(Trajectory([first, arc, away, back]))
    assert pieces == [Trajectory([first, arc]), Trajectory([away]), Trajectory([back])]


def test_stop_and_turn_drives_each_side_then_turns_in_place_with_one_heading():
    # Four times round: past 3 turns the shifts that keep the heading continuous are
    # rounded from more than one whole turn.
    square = _left_square(loops=4)
    reference = reference_for(square, GEOMETRY, 0.8, 1.0, 0.005, 0.0, stop_and_turn=True)
    assert isinstance(reference, StopAndTurnReference) and len(reference.pieces) == 16
    # Each side: 1 m at 0.8 m/s and 1 m/s², 1 / 0.8 + 0.8 s; each corner: a quarter turn
    # whose rims cover pi/2 * track/2 from rest to rest, a triangle at these limits.
    side = 1.0 / 0.8 + 0.8
    turn = 2 * math.sqrt(math.pi / 2 * HALF_TRACK / 1.0)
    assert reference.duration == pytest.approx(16 * side + 15 * turn, rel=1e-9)
    assert reference.profile is reference.pieces[0].profile
    for k in range(16):
        start = k * (side + turn)  # where side k's turn starts, or side 0 itself
        heading = k * math.pi / 2
        if k:
            turning = reference.sample(start - 0.5 * turn)
            assert (turning.x, turning.y) == pytest.approx(square.segments[k].start)
            assert turning.heading == pytest.approx(heading - math.pi / 4, rel=1e-9)
            assert turning.arc_length == pytest.approx(k, rel=1e-12)
            assert not turning.finished
        driving = reference.sample(start + side / 2)  # mid-side, at cruise speed
        assert driving.heading == pytest.approx(heading, abs=1e-9)
        assert driving.arc_length == pytest.approx(k + 0.5, rel=1e-9)
        assert not driving.finished
    # Just past the end: the duration is a sum of 16 pieces' and may round below the last's.
    end = reference.sample(reference.duration + 1e-9)
    assert end.finished and end.arc_length == pytest.approx(16.0, rel=1e-12)
    assert end.heading == pytest.approx(15 * math.pi / 2, abs=1e-9)


@pytest.mark.parametrize(
    "value",
    [
        TurnProfile(0.0, 1.0, 1.0, 1.0, 2.0),
        speed_profile(Trajectory([Line((0, 0), (1, 0))]), dda(Trajectory([Line((0, 0), (1, 0))])),
                      GEOMETRY, 0.8, 1.0),
        ReferenceSample(0.0, 0.0, 0.0, 0.0, False),
        Gains(),
    ],
    ids=lambda value: type(value).__name__,
)  # fmt: skip
def test_profiles_samples_and_gains_are_values_with_slots(value):
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(value, dataclasses.fields(value)[0].name, 1.0)
    assert not hasattr(value, "__dict__")


def test_a_profile_at_its_requested_speed_is_not_capped_however_the_speeds_were_computed():
    profile = speed_profile(
        Trajectory([Line((0, 0), (1, 0))]),
        dda(Trajectory([Line((0, 0), (1, 0))])),
        GEOMETRY,
        0.5,
        1.0,
    )
    # Equal speeds held in two float objects.
    equal = dataclasses.replace(profile, requested_speed=0.5, cruise_speed=float("0.5"))
    assert not equal.speed_capped
    assert dataclasses.replace(profile, cruise_speed=math.nextafter(0.5, 0.0)).speed_capped


def test_a_zero_length_segment_costs_no_time():
    through = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 0)), Line((1, 0), (2, 0))])
    path = dda(through)
    assert (path.step_lengths == 0).sum() == 1
    profile = speed_profile(through, path, GEOMETRY, 0.8, 1.0)
    # 2 m at 0.8 m/s, plus 0.8 s lost ramping up and down at 1 m/s².
    assert profile.ideal_time == pytest.approx(2.0 / 0.8 + 0.8, rel=1e-9)
    reference = Reference(path, profile)
    middle = reference.sample(0.5 * profile.ideal_time)
    assert (middle.x, middle.y, middle.arc_length) == pytest.approx((1.0, 0.0, 1.0), rel=1e-9)


def test_a_short_last_increment_brakes_the_point_before_it():
    # A 5 mm step, then a 0.1 mm one to the goal: the middle point may go no faster than
    # braking to rest over 0.1 mm allows, sqrt(2 a 0.0001).
    short = Trajectory([Line((0, 0), (0.005, 0)), Line((0.005, 0), (0.0051, 0))])
    path = dda(short)
    profile = speed_profile(short, path, GEOMETRY, 0.8, 1.0)
    assert path.step_lengths == pytest.approx([0.005, 0.0001], rel=1e-9)
    assert profile.speed.tolist() == [0.0, pytest.approx(math.sqrt(2 * 0.0001), rel=1e-9), 0.0]


def test_between_increments_of_different_lengths_the_heading_is_interpolated_in_distance():
    # Two 3.75 mm steps of a line, then 5 mm steps of an arc: at each distance `along` into
    # increment i the heading runs linearly from the midpoint of one increment to the next.
    joint = Trajectory([Line((0, 0), (0.0075, 0)), Arc((0.0075, 1.0), 1.0, -math.pi / 2, 0.05)])
    # Without the ramp that turns the curvature step (tested apart).
    ramped = reference_for(joint, GEOMETRY, 0.3, 1.0, 0.005)
    reference = Reference(ramped.path, dataclasses.replace(ramped.profile, joins=()))
    points = reference.path.points
    increments = np.diff(points, axis=0)
    direction = np.arctan2(increments[:, 1], increments[:, 0])
    length = np.hypot(*increments.T)
    midpoints = np.concatenate([[0.0], np.cumsum(length)])[:-1] + 0.5 * length
    times = reference.profile.time
    for i in range(len(length)):
        for fraction in (0.2, 0.5, 0.8):
            sample = reference.sample(times[i] + fraction * (times[i + 1] - times[i]))
            heading = np.interp(sample.arc_length, midpoints, direction)
            assert sample.heading == pytest.approx(heading, abs=1e-12), (i, fraction)
    assert length[1] == pytest.approx(0.00375) and length[2] == pytest.approx(0.005, rel=1e-3)


@pytest.mark.parametrize("side", [1.0, -1.0], ids=["clockwise", "counter-clockwise"])
def test_a_start_turn_across_pi_keeps_one_continuous_heading_into_the_path(side):
    # Facing -2 rad, the path heads 2.5 rad: the shorter way is 1.78 rad clockwise, through
    # -pi, so the path is driven at 2.5 - 2 pi, where the turn ended, not at 2.5; after its
    # corner, 1 rad to the left, at 3.5 - 2 pi. Mirrored (side -1), the same through +pi.
    end = (math.cos(2.5 * side), math.sin(2.5 * side))
    after = (end[0] + math.cos(3.5 * side), end[1] + math.sin(3.5 * side))
    corner = Trajectory([Line((0, 0), end), Line(end, after)])
    reference = reference_for(corner, GEOMETRY, 0.8, 1.0, 0.005, -2.0 * side, stop_and_turn=True)
    turn = reference.pieces[0].profile.turn
    assert turn.angle == pytest.approx((4.5 - 2 * math.pi) * side, rel=1e-12)
    for t in (0.0, 0.5 * turn.duration):
        assert reference.sample(t).heading == turn.heading_at(t)
    for t in (turn.duration, turn.duration + 0.5):
        heading = reference.sample(t).heading
        assert heading == pytest.approx((2.5 - 2 * math.pi) * side, abs=1e-9)
    corner_turn = reference.pieces[1].profile.turn
    assert corner_turn.angle == pytest.approx(side, rel=1e-9)
    heading = reference.sample(reference.duration).heading
    assert heading == pytest.approx((3.5 - 2 * math.pi) * side, abs=1e-9)


def test_corners_are_driven_through_unless_stop_and_turn_is_asked_for():
    square = _left_square()
    assert isinstance(reference_for(square, GEOMETRY, 0.8, 1.0, 0.005), Reference)
    stopping = reference_for(square, GEOMETRY, 0.8, 1.0, 0.005, stop_and_turn=True)
    assert isinstance(stopping, StopAndTurnReference)


def test_the_start_heading_headroom_and_stop_and_turn_are_keyword_only():
    line = Trajectory([Line((0, 0), (1, 0))])
    with pytest.raises(TypeError):
        speed_profile(line, dda(line), GEOMETRY, 0.8, 1.0, 0.0)
    by_name = speed_profile(
        trajectory=line, path=dda(line), geometry=GEOMETRY, speed=0.8, accel=1.0
    )
    assert by_name.ideal_time == pytest.approx(1 / 0.8 + 0.8, rel=1e-9)
    with pytest.raises(TypeError):
        reference_for(line, GEOMETRY, 0.8, 1.0, 0.005, 0.0, True)


def test_a_path_of_one_increment_takes_a_finite_time():
    short = Trajectory([Line((0, 0), (0.003, 0))])
    path = dda(short)
    assert len(path.step_lengths) == 1
    reference = Reference(path, speed_profile(short, path, GEOMETRY, 0.8, 1.0))
    assert 0 < reference.duration < math.inf
    # Both of its points are at rest, so the reference waits at the start, then arrives.
    assert not reference.sample(0.5 * reference.duration).finished
    end = reference.sample(reference.duration)
    assert end.finished and (end.x, end.y) == (0.003, 0.0)


def test_a_corner_after_an_arc_turns_from_the_arcs_last_heading():
    # A line, a quarter arc to heading pi/2, then a corner to heading pi: the turn starts
    # from the last DDA increment's direction, half an arc step short of pi/2.
    arc = Arc((1.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)
    path = Trajectory([Line((0, 0), (1, 0)), arc, Line(arc.end, (0.0, 1.0))])
    reference = reference_for(path, GEOMETRY, 0.8, 1.0, 0.005, 0.0, stop_and_turn=True)
    points = reference.pieces[0].path.points
    last = math.atan2(*(points[-1] - points[-2])[::-1])
    assert reference.pieces[0].profile.turn is None
    turn = reference.pieces[1].profile.turn
    assert turn.start_heading == last and last == pytest.approx(math.pi / 2, abs=0.01)
    assert turn.angle == pytest.approx(math.pi - last, rel=1e-12)


def test_a_joint_is_a_corner_only_past_the_position_tolerance():
    before = Line((-1.0, 0.0), (0.0, 0.0))
    at_the_limit = Line((G1_POSITION_TOL, 0.0), (1.0, 0.0))
    assert len(g1_pieces(Trajectory([before, at_the_limit]))) == 1
    past = Line((math.nextafter(G1_POSITION_TOL, 1.0), 0.0), (1.0, 0.0))
    assert g1_pieces(Trajectory([before, past])) == [Trajectory([before]), Trajectory([past])]


def test_a_piece_after_a_gap_in_position_alone_starts_without_a_turn():
    # 1 cm apart, the same heading: a second piece with no turn, which runs on round a tight
    # arc of 1.9 pi, its heading continuing from the first piece's.
    line = Line((-1.0, 0.0), (0.0, 0.0))
    ahead = Line((0.01, 0.0), (0.02, 0.0))
    arc = Arc((0.02, 0.05), 0.05, -math.pi / 2, 1.9 * math.pi)
    trajectory = Trajectory([line, ahead, arc])
    reference = reference_for(trajectory, GEOMETRY, 0.8, 1.0, 0.005, 0.0, stop_and_turn=True)
    first, second = reference.pieces
    assert second.profile.turn is None
    start = reference.sample(first.duration)
    assert (start.x, start.y, start.arc_length) == pytest.approx((0.01, 0.0, 1.0))
    assert start.heading == 0.0
    # At the end, the last increment's direction, counted on from 0 without a jump.
    increments = np.diff(second.path.points, axis=0)
    directions = np.unwrap(np.arctan2(increments[:, 1], increments[:, 0]))
    assert directions[0] == 0.0 and directions[-1] > 1.5 * math.pi
    end = reference.sample(reference.duration)
    assert end.heading == pytest.approx(directions[-1], abs=1e-12)
    assert reference.duration == pytest.approx(first.duration + second.duration, rel=1e-15)


def test_only_the_last_of_hundreds_of_pieces_finishes():
    # 260 sides: more pieces than CPython keeps small integers for.
    reference = reference_for(
        _left_square(loops=65), GEOMETRY, 0.8, 1.0, 0.05, 0.0, stop_and_turn=True
    )
    assert len(reference.pieces) == 260
    assert reference.sample(reference.duration + 1e-9).finished
    assert not reference.sample(reference.duration - 1.0).finished


def test_a_u_turn_continues_the_heading_it_turned_through():
    # Out along +x and back: the corner turns by -pi (wrap_angle's [-pi, pi)), clockwise,
    # so the way back is driven at heading -pi, not +pi.
    there_and_back = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (0, 0))])
    reference = reference_for(there_and_back, GEOMETRY, 0.8, 1.0, 0.005, 0.0, stop_and_turn=True)
    back = reference.pieces[1]
    assert back.profile.turn.angle == -math.pi
    # Its rims cover pi * track/2 from rest to rest: a triangle at these limits.
    u_turn = 2 * math.sqrt(math.pi * HALF_TRACK / 1.0)
    assert reference.duration == pytest.approx(2 * (1 / 0.8 + 0.8) + u_turn, rel=1e-9)
    driving = reference.sample(reference.duration - 0.5 * (1 / 0.8 + 0.8))
    assert driving.heading == pytest.approx(-math.pi, abs=1e-9)
    assert driving.x == pytest.approx(0.5, rel=1e-9)


def test_stop_and_turn_takes_the_sum_of_its_sides_and_corners():
    # Sides of 1 m and 2 m cruise at 0.8 m/s (L / 0.8 + 0.8 s); 0.5 m is too short to,
    # 2 sqrt(0.5 / 1) s; each left corner is a quarter turn, a triangle at these limits.
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 2.0), (0.5, 2.0)]
    sides = Trajectory([Line(a, b) for a, b in itertools.pairwise(corners)])
    reference = reference_for(sides, GEOMETRY, 0.8, 1.0, 0.005, 0.0, stop_and_turn=True)
    turn = 2 * math.sqrt(math.pi / 2 * HALF_TRACK / 1.0)
    driving = (1 / 0.8 + 0.8) + (2 / 0.8 + 0.8) + 2 * math.sqrt(0.5)
    assert reference.duration == pytest.approx(driving + 2 * turn, rel=1e-9)


def test_a_turn_just_long_enough_to_cruise_does_so_between_its_ramps():
    # 3 rad at 2 rad/s peak and 2 rad/s²: 1 s ramps cover 2 rad, so 0.5 s cruises between
    # them (2.5 s in all), and at half time it has turned half the angle.
    turn = TurnProfile(start_heading=0.0, angle=3.0, rate=2.0, accel=2.0, duration=2.5)
    assert turn.heading_at(1.25) == pytest.approx(1.5, rel=1e-15)
    assert turn.heading_at(1.1) == pytest.approx(1.0 + 2.0 * 0.1, rel=1e-15)


def test_the_start_turn_faces_the_first_increment_of_an_arc():
    arc = Trajectory([Arc((0.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)])
    path = dda(arc)
    first = math.atan2(*(path.points[1] - path.points[0])[::-1])
    assert 0 < first < 0.01  # half an arc step left of the tangent at the start
    turn = speed_profile(arc, path, GEOMETRY, 0.8, 1.0, start_heading=-0.5).turn
    assert turn.angle == pytest.approx(first + 0.5, rel=1e-12)
