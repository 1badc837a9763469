"""Property tests where tolerances meet endpoints: starts on and near the crossing points of
overlapping disks, near-duplicate disks, disks smaller than the tolerance, and worlds planned
at any scale from 1e-6 to 1e6 (and coordinates near the largest float)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import METHODS, Disk, InvalidProblemError, Problem, check_trajectory, plan
from planner.obstacles import merge_near_duplicates

SETTINGS = settings(max_examples=25, deadline=None)


def crossing(a: Disk, b: Disk, upper: bool) -> tuple[np.ndarray, np.ndarray]:
    """A crossing point of the circles of `a` and `b` and the unit direction that leaves
    both disks from it (the outward bisector)."""
    ca, cb = np.array(a.center), np.array(b.center)
    d = math.dist(a.center, b.center)
    along = (d * d + a.radius**2 - b.radius**2) / (2 * d)
    across = math.sqrt(a.radius**2 - along**2) * (1 if upper else -1)
    u = (cb - ca) / d
    point = ca + along * u + across * np.array([-u[1], u[0]])
    out = (point - ca) / a.radius + (point - cb) / b.radius
    return point, out / np.hypot(*out)


@SETTINGS
@given(
    spacing=st.floats(0.3, 1.7),
    radius_b=st.floats(0.5, 1.5),
    upper=st.booleans(),
    nudge=st.sampled_from([0.0, 1e-9, 3e-8, 1e-7, 2e-7]),
    goal_angle=st.floats(0.0, 2 * math.pi),
    method=st.sampled_from(METHODS),
)
def test_a_start_on_or_near_a_crossing_plans_like_a_start_just_beyond_it(
    spacing, radius_b, upper, nudge, goal_angle, method
):
    a, b = Disk((0.0, 0.0), 1.0), Disk((spacing, 0.0), radius_b)
    if not abs(radius_b - 1.0) + 0.05 < spacing < radius_b + 1.0 - 0.05:
        return  # apart, or one (nearly) inside the other: no crossing
    point, out = crossing(a, b, upper)
    goal = (3.5 * math.cos(goal_angle), 3.5 * math.sin(goal_angle))
    step = 1e-3
    on = plan(Problem(tuple(point + nudge * out), goal, (a, b)), method)
    beyond = plan(Problem(tuple(point + step * out), goal, (a, b)), method)
    assert beyond.found
    assert on.found, f"no path from {nudge:g} m off the crossing"
    # The start moves by at most `step` along a free line, so the shortest path changes by
    # no more than that; the heuristics may differ by their own detours, but not more.
    if method == "exact":
        assert abs(on.length - beyond.length) <= step + 1e-9
    else:
        assert on.length <= beyond.length + step + 1e-9 or on.length <= 1.2 * beyond.length


def test_the_reported_crossing_start_plans_the_short_way_round():
    t = math.atan2(math.sqrt(1 - 0.75**2), 0.75)
    problem = Problem((math.cos(t), math.sin(t)), (-1.5, 0), (Disk((0, 0), 1), Disk((1.5, 0), 1)))
    exact = plan(problem, "exact")
    # Around the left disk's top from the crossing: no path is shorter than the straight
    # line, and this one goes round one quarter of the circle at most.
    straight = math.dist(problem.start, problem.goal)
    assert straight <= exact.length <= straight + math.pi / 2
    for method in METHODS:
        assert plan(problem, method).length <= 1.2 * exact.length


@SETTINGS
@given(
    offset=st.floats(1e-7, 1e-3),
    gap=st.floats(1e-6, 1e-3),
    angle=st.floats(0.2, math.pi - 0.2),
    method=st.sampled_from(METHODS),
)
def test_a_start_just_outside_two_near_duplicates_is_not_swallowed(offset, gap, angle, method):
    a, b = Disk((0.0, 0.0), 1.0), Disk((offset, 0.0), 1.0)
    # The start `gap` outside the nearer of the two circles, above them; the goal straight
    # out from there, so the straight line is free.
    u = np.array([math.cos(angle), math.sin(angle)])
    reach = max(float(np.dot(u, np.array(c.center))) + 1.0 for c in (a, b))
    start = tuple(u * (reach + gap))
    goal = tuple(u * 3.0)
    problem = Problem(start, goal, (a, b))
    result = plan(problem, method)
    assert result.found
    assert result.length == pytest.approx(math.dist(start, goal), rel=1e-9)


def test_the_reported_near_duplicate_start_is_planned_straight():
    problem = Problem((2.5e-4, 1.00001), (0, 3), (Disk((0, 0), 1), Disk((5e-4, 0), 1)))
    for method in METHODS:
        result = plan(problem, method)
        assert result.found and result.length == pytest.approx(
            math.dist(problem.start, problem.goal), rel=1e-12
        )


@SETTINGS
@given(
    radius=st.floats(1e-12, 5e-8),
    x=st.floats(0.5, 3.5),
    y=st.floats(-1e-6, 1e-6),
    method=st.sampled_from(METHODS),
)
def test_a_disk_smaller_than_the_tolerance_does_not_block_the_world(radius, x, y, method):
    problem = Problem((0.0, 0.0), (4.0, 0.0), (Disk((x, y), radius), Disk((2.0, 3.0), 0.5)))
    result = plan(problem, method)
    assert result.found
    # Going round it costs at most its diameter; it may also be grazed within tolerance.
    assert 4.0 <= result.length + 1e-12 <= 4.0 + 4 * radius + 1e-9
    assert check_trajectory(problem, result.trajectory, 1e-9) == []


def test_a_start_truly_inside_an_obstacle_is_still_refused():
    with pytest.raises(InvalidProblemError, match="start: lies 1e-05 m inside obstacles"):
        Problem((1.0 - 1e-5, 0.0), (3.0, 0.0), (Disk((0.0, 0.0), 1.0),))
    with pytest.raises(InvalidProblemError, match="goal: lies"):
        Problem((3e-6, 0.0), (1e-12, 0.0), (Disk((0.0, 0.0), 1e-6),))


def gap_world(scale: float, shift: float) -> Problem:
    """Two disks 5e-5 apart (relative to their radius) and a third one: the short way
    passes through the gap; everything scaled by `scale` and moved by `shift`."""
    disks = (
        Disk((shift, shift + 1.000025 * scale), scale),
        Disk((shift, shift - 1.000025 * scale), scale),
        Disk((shift + 2.0 * scale, shift + 0.5 * scale), 0.4 * scale),
    )
    return Problem(
        (shift - 3 * scale, shift + 0.1 * scale), (shift + 3.5 * scale, shift), disks, 0.0
    )


@SETTINGS
@given(
    exponent=st.floats(-6.0, 6.0),
    shift=st.sampled_from([0.0, 1.0, -7.5]),
    method=st.sampled_from(METHODS),
)
def test_plans_scale_with_the_world_from_1e_minus_6_to_1e6(exponent, shift, method):
    scale = 10.0**exponent
    # The turning radius of shortest-distance is a length too.
    unit = plan(gap_world(1.0, 0.0), method, turn_radius=0.3)
    scaled = plan(gap_world(scale, shift * scale), method, turn_radius=0.3 * scale)
    assert unit.found and scaled.found
    assert scaled.length / scale == pytest.approx(unit.length, rel=1e-7)
    assert len(scaled.trajectory.segments) == len(unit.trajectory.segments)


@pytest.mark.parametrize("scale", [1e154, 1e200, 1e300])
@pytest.mark.parametrize("method", METHODS)
def test_coordinates_near_the_largest_float_plan_as_at_unit_scale(method, scale):
    unit = plan(gap_world(1.0, 0.0), method, turn_radius=0.3)
    huge = plan(gap_world(scale, 0.0), method, turn_radius=0.3 * scale)
    assert huge.found
    assert huge.length / scale == pytest.approx(unit.length, rel=1e-7)


@pytest.mark.parametrize("offset", [1e-10, 4e-7])
def test_near_duplicates_either_side_of_a_grid_line_are_one_disk(offset):
    # Near-duplicates are found on a grid of `tol` cells: a pair straddling x = 0 lies in
    # two cells, and is still one disk, centred on their mean and enclosing both.
    tol = 1e-6
    merged = merge_near_duplicates(
        [Disk((-offset, 0), 1), Disk((offset, 0), 1), Disk((5, 0), 1)], tol
    )
    assert len(merged) == 2
    assert merged[0].center == pytest.approx((0.0, 0.0), abs=1e-15)
    assert merged[0].radius == pytest.approx(1 + offset, rel=1e-12)
    assert merged[1] == Disk((5, 0), 1)


def test_two_near_duplicates_alone_are_one_disk():
    merged = merge_near_duplicates([Disk((0, 0), 1), Disk((1e-9, 0), 1)], 1e-6)
    assert len(merged) == 1
    assert merged[0].radius == pytest.approx(1 + 5e-10, rel=1e-12)


def test_whether_two_disks_merge_does_not_depend_on_other_disks():
    # One cell of the grid holds both, though they are 1.13 tol apart (centres and radii):
    # one disk, alone or beside an unrelated pair of duplicates.
    tol = 1e-6
    pair = [Disk((0.1e-6, 0.1e-6), 1.0 + 0.1e-6), Disk((0.9e-6, 0.1e-6), 1.0 + 0.9e-6)]
    others = [Disk((5, 0), 1), Disk((5, 1e-9), 1)]
    assert len(merge_near_duplicates(pair, tol)) == 1
    assert len(merge_near_duplicates(pair + others, tol)) == 2
