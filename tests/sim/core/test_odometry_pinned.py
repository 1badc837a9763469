"""Wheel odometry pinned: each step's pose from the circle its wheels describe, worked out
about its centre of rotation, mirrored by swapping the wheels, and the pose sources."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.core.odometry import POSE_SOURCES, PoseSource, WheelOdometry

# The rims turn the robot about a track wider than the wheels' own, as a skid-steer robot's
# do: every number below is worked out on the turning track of 0.4 m.
GEOMETRY = SimpleNamespace(wheel_radius=0.05, track_width=0.3, turning_track=0.4)


def _about_centre(pose, left, right):
    """The pose after the rims roll `left` and `right` [m], about the centre of rotation."""
    x, y, h = pose
    b = 0.2
    ds, dtheta = (left + right) / 2, (right - left) / (2 * b)
    if dtheta == 0:
        return x + ds * math.cos(h), y + ds * math.sin(h), h
    radius = ds / dtheta
    cx, cy = x - radius * math.sin(h), y + radius * math.cos(h)
    end = h + dtheta
    return cx + radius * math.sin(end), cy - radius * math.cos(end), end


def test_the_first_reading_only_sets_the_wheels():
    odometry = WheelOdometry(GEOMETRY, (1.0, 2.0, 0.5))
    assert odometry.pose == (1.0, 2.0, 0.5)
    assert odometry.update((10.0, -3.0)) == (1.0, 2.0, 0.5)
    assert odometry.update((10.0, -3.0)) == (1.0, 2.0, 0.5)


@settings(max_examples=60, deadline=None)
@given(
    start=st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.floats(-4, 4)),
    left=st.floats(-20, 20),
    right=st.floats(-20, 20),
)
def test_a_step_ends_on_the_circle_its_wheels_describe(start, left, right):
    odometry = WheelOdometry(GEOMETRY, start)
    odometry.update((1.0, -1.0))
    pose = odometry.update((1.0 + left, -1.0 + right))
    rims = (0.05 * left, 0.05 * right)
    want = _about_centre(start, *rims)
    assert pose == pytest.approx(want, abs=1e-9)
    # Swapping the wheels mirrors the step across the start's heading.
    mirrored = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
    mirrored.update((0.0, 0.0))
    x, y, h = mirrored.update((right, left))
    straight = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
    straight.update((0.0, 0.0))
    sx, sy, sh = straight.update((left, right))
    assert (x, y, h) == pytest.approx((sx, -sy, -sh), abs=1e-9)


def test_a_line_a_quarter_circle_and_a_turn_on_the_spot():
    odometry = WheelOdometry(GEOMETRY, (1.0, 2.0, math.pi / 2))
    odometry.update((0.0, 0.0))
    assert odometry.update((20.0, 20.0)) == pytest.approx((1.0, 3.0, math.pi / 2))
    # Right rim 0.3 pi m, left 0.1 pi m: a quarter circle of radius 0.4 to the left.
    right, left = 0.3 * math.pi / 0.05, 0.1 * math.pi / 0.05
    assert odometry.update((20.0 + left, 20.0 + right)) == pytest.approx((0.6, 3.4, math.pi))
    # On the spot: half a turn.
    spin = 0.2 * math.pi / 0.05
    pose = odometry.update((20.0 + left - spin, 20.0 + right + spin))
    assert pose == pytest.approx((0.6, 3.4, 2 * math.pi))


def test_the_heading_is_not_wrapped_and_many_steps_follow_one():
    many = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
    many.update((0.0, 0.0))
    for k in range(1, 401):
        pose = many.update((0.0, k * 0.4 * math.pi / 0.05 / 100))
    # The right rim rolled 1.6 pi m about the left wheel: two whole turns of radius 0.2.
    assert pose == pytest.approx((0.0, 0.0, 4 * math.pi), abs=1e-9)


@pytest.mark.parametrize("turn", [0.5e-12, 2e-12, 1e-6])
def test_a_nearly_straight_step_is_straight(turn):
    odometry = WheelOdometry(GEOMETRY, (0.0, 0.0, 0.0))
    odometry.update((0.0, 0.0))
    # Rims of 1 m less and more 0.2 turn: a heading change of `turn`.
    d = 0.2 * turn
    x, y, h = odometry.update(((1.0 - d) / 0.05, (1.0 + d) / 0.05))
    assert h == pytest.approx(turn, rel=1e-6)
    assert (x, y) == pytest.approx((math.cos(turn / 2), math.sin(turn / 2)), abs=1e-12)


def _observation(x, y, heading, wheels):
    state = SimpleNamespace(x=x, y=y, heading=heading, wheel_angles=wheels)
    return SimpleNamespace(state=state)


def test_the_pose_sources():
    assert POSE_SOURCES == ("physics", "odometry")
    physics = PoseSource("physics", GEOMETRY, (0.0, 0.0, 0.0))
    assert physics.kind == "physics"
    assert physics.pose(_observation(1.0, 2.0, 3.0, (5.0, 6.0))) == (1.0, 2.0, 3.0)
    odometry = PoseSource("odometry", GEOMETRY, (0.5, 0.0, 0.0))
    assert odometry.pose(_observation(1.0, 2.0, 3.0, (5.0, 6.0))) == (0.5, 0.0, 0.0)
    assert odometry.pose(_observation(1.0, 2.0, 3.0, (25.0, 26.0))) == pytest.approx(
        (1.5, 0.0, 0.0)
    )
    with pytest.raises(ValueError, match=r"^pose: must be one of physics, odometry, got 'gps'$"):
        PoseSource("gps", GEOMETRY, (0.0, 0.0, 0.0))
    # A name read at run time (an option's value) is the source it names.
    read = PoseSource("".join(["odo", "metry"]), GEOMETRY, (0.5, 0.0, 0.0))
    assert read.pose(_observation(1.0, 2.0, 3.0, (5.0, 6.0))) == (0.5, 0.0, 0.0)
