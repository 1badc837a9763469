"""The trajectory check's numbers: depths into disks from closed forms, an arc's reach past
the field's bounds turned by quarters and mirrored, and each tolerance just inside and out."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Arc, Disk, Line, Problem, Trajectory, check_trajectory
from planner.check import POSITION_TOL, trajectory_depths


def _scale(points, disks=(), bounds=None):
    """Half the larger side of the box round the points, the disks and the bounds' corners."""
    xs = [p[0] for p in points] + [d.center[0] + s * d.radius for d in disks for s in (-1, 1)]
    ys = [p[1] for p in points] + [d.center[1] + s * d.radius for d in disks for s in (-1, 1)]
    if bounds is not None:
        xs += [bounds[0], bounds[2]]
        ys += [bounds[1], bounds[3]]
    return max(max(xs) - min(xs), max(ys) - min(ys)) / 2


def test_a_line_s_depths_are_the_radii_less_the_distances():
    line = Trajectory([Line((0.0, 0.0), (4.0, 0.0))])
    centers = [[2.0, 0.25], [5.0, 0.0], [-1.0, -1.0], [1.0, -3.0]]
    radii = [0.5, 1.5, 2.0, 1.0]
    want = [0.5 - 0.25, 1.5 - 1.0, 2.0 - math.sqrt(2.0), 1.0 - 3.0]
    np.testing.assert_allclose(trajectory_depths(line, centers, radii), want, atol=1e-12)
    assert trajectory_depths(line, np.empty((0, 2)), []).tolist() == []


@pytest.mark.parametrize("quarter", range(4))
@pytest.mark.parametrize("mirror", [False, True])
def test_an_arc_s_depths_are_to_its_nearest_point(quarter, mirror):
    # A quarter circle of radius 2 about the origin from angle 0 to pi / 2.
    disks = np.array([[3.0, 3.0], [3.0, -1.0], [0.0, 0.0], [-2.0, 0.5]])
    radii = np.array([1.0, 0.5, 1.0, 0.25])
    want = [1.0 - (3 * math.sqrt(2) - 2), 0.5 - math.sqrt(2), 1.0 - 2.0,
            0.25 - math.hypot(2.0, 2.0 - 0.5)]  # fmt: skip
    turn = quarter * math.pi / 2
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    flip = np.diag([1.0, -1.0]) if mirror else np.eye(2)
    transform = rotation @ flip
    start, sweep = (turn, math.pi / 2) if not mirror else (turn, -math.pi / 2)
    arc = Trajectory([Arc((0.0, 0.0), 2.0, start, sweep)])
    got = trajectory_depths(arc, disks @ transform.T, radii)
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_the_deepest_of_the_segments_is_the_depth():
    path = Trajectory([Line((0.0, 0.0), (2.0, 0.0)), Arc((2.0, 1.0), 1.0, -math.pi / 2, math.pi)])
    # The arc's far point (3, 1) is 0.25 into the disk at (3.5, 1); the line keeps 3 m off it.
    got = trajectory_depths(path, [[3.5, 1.0], [1.0, -0.5]], [0.75, 0.75])
    np.testing.assert_allclose(got, [0.25, 0.25], atol=1e-12)


@pytest.mark.parametrize("quarter", range(4))
@pytest.mark.parametrize("sweep_sign", [1.0, -1.0])
def test_an_arc_past_the_bounds_reports_how_far_by_its_swept_extreme(quarter, sweep_sign):
    # A half circle of radius 2 about the origin bulging towards +x, turned by quarters:
    # its ends lie on the box, only its swept extreme (2, 0) lies beyond xmax 1.875 + 0.125.
    turn = quarter * math.pi / 2
    start = turn - sweep_sign * math.pi / 2
    arc = Arc((0.0, 0.0), 2.0, start, sweep_sign * math.pi)
    box = [-3.0, -3.0, 3.0, 3.0]
    box[(2, 3, 0, 1)[quarter]] = (1.875, 1.875, -1.875, -1.875)[quarter]
    ends = [arc.start, arc.end]
    problem = Problem(ends[0], ends[1], (), inflation=0.125, bounds=tuple(box))
    (problem_text,) = check_trajectory(problem, Trajectory([arc]), 0.05)
    assert problem_text == "segment 0 (arc) leaves the field bounds by 0.25 m"


@pytest.mark.parametrize(("beyond", "reported"), [(0.5, False), (2.0, True)])
def test_the_bounds_tolerance_is_relative_to_the_world(beyond, reported):
    box = (-4.0, -4.0, 4.0, 4.0)
    tol = 2e-8 * _scale([(0.0, 0.0)], bounds=box)
    arc = Arc((0.0, 0.0), 4.0 + beyond * tol, -math.pi / 4, math.pi / 2)
    problem = Problem(arc.start, arc.end, (), bounds=box)
    problems = check_trajectory(problem, Trajectory([arc]), 1.0)
    assert [p.startswith("segment 0 (arc) leaves the field bounds") for p in problems] == (
        [True] if reported else []
    )


@pytest.mark.parametrize(("margin", "entered"), [(0.5, False), (2.0, True)])
def test_the_contact_tolerance_is_relative_to_the_world(margin, entered):
    disk = Disk((2.0, 1.0), 0.75)
    problem = Problem((0.0, 0.0), (4.0, 0.0), (disk,), inflation=0.25)
    tol = 2e-8 * _scale([(0.0, 0.0), (4.0, 0.0)], [Disk((2.0, 1.0), 1.0)])
    # A line that dips into the inflated disk by margin * tol.
    y = margin * tol
    path = Trajectory([Line((0.0, 0.0), (2.0, y)), Line((2.0, y), (4.0, 0.0))])
    problems = check_trajectory(problem, path, 0.05, allow_corners=True)
    assert [p.startswith("segment 0 (line) enters obstacles[0] by") for p in problems[:1]] == (
        [True] if entered else []
    )


@pytest.mark.parametrize(("factor", "refused"), [(0.5, False), (2.0, True)])
def test_the_start_and_the_gaps_are_held_to_the_position_tolerance(factor, refused):
    problem = Problem((0.0, 0.0), (4.0, 0.0), (), bounds=(-1.0, -1.0, 5.0, 1.0))
    tol = POSITION_TOL * _scale([(0.0, 0.0), (4.0, 0.0)], bounds=(-1.0, -1.0, 5.0, 1.0))
    off = factor * tol
    start = Trajectory([Line((0.0, off), (4.0, 0.0))])
    problems = check_trajectory(problem, start, 0.05)
    assert problems == (
        [f"starts at [0, {off:.6g}], {off:.3g} m from the start [0, 0]"] if refused else []
    )
    gap = Trajectory([Line((0.0, 0.0), (2.0, 0.0)), Line((2.0 + off, 0.0), (4.0, 0.0))])
    problems = check_trajectory(problem, gap, 0.05)
    assert problems == ([f"gap of {off:.3g} m between segments 0 and 1"] if refused else [])


@pytest.mark.parametrize(("turn", "refused"), [(0.5e-6, False), (2e-6, True)])
def test_a_corner_is_a_turn_beyond_the_heading_tolerance(turn, refused):
    problem = Problem((0.0, 0.0), (4.0, 4.0 * math.tan(turn)), ())
    corner = (2.0, 0.0)
    end = (2.0 + 2.0 * math.cos(turn), 2.0 * math.sin(turn))
    path = Trajectory([Line((0.0, 0.0), corner), Line(corner, end)])
    problems = check_trajectory(problem, path, 0.05)
    assert problems == ([f"corner of {turn:.3g} rad between segments 0 and 1"] if refused else [])
    assert check_trajectory(problem, path, 0.05, allow_corners=True) == []


@pytest.mark.parametrize(("miss", "refused"), [(0.05 - 1e-9, False), (0.05 + 1e-9, True)])
def test_the_goal_tolerance_is_the_one_given(miss, refused):
    problem = Problem((0.0, 0.0), (4.0, 0.0), ())
    path = Trajectory([Line((0.0, 0.0), (4.0, miss))])
    expected = [f"ends {miss:.3g} m from the goal, beyond the tolerance 0.05 m"]
    assert check_trajectory(problem, path, 0.05) == (expected if refused else [])


# A world from (0, 0) to (2, 0) whose frame's scale is exactly 1, so that each tolerance is
# its constant: distances of exactly the tolerance, and one ulp more, can then be built.
EXACT = Problem((0.0, 0.0), (2.0, 0.0), ())


@pytest.mark.parametrize("ulps", [0, 1])
def test_a_start_and_a_gap_of_exactly_the_position_tolerance_pass(ulps):
    off = POSITION_TOL if not ulps else math.nextafter(POSITION_TOL, 1.0)
    start = check_trajectory(EXACT, Trajectory([Line((0.0, off), (2.0, 0.0))]), 0.05)
    assert [p.startswith("starts at") for p in start] == ([True] if ulps else [])
    # The second line starts straight above the first's end, and turns by about 1e-7 rad.
    gap = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), Line((1.0, off), (2.0, 0.0))])
    assert [p.startswith("gap of") for p in check_trajectory(EXACT, gap, 0.05)] == (
        [True] if ulps else []
    )


@pytest.mark.parametrize("ulps", [0, 1])
def test_an_end_exactly_the_goal_tolerance_away_passes(ulps):
    miss = 0.25 if not ulps else math.nextafter(0.25, 1.0)
    problems = check_trajectory(EXACT, Trajectory([Line((0.0, 0.0), (2.0, miss))]), 0.25)
    assert [p.startswith("ends") for p in problems] == ([True] if ulps else [])


@pytest.mark.parametrize("ulps", [0, 1])
def test_a_line_exactly_the_contact_tolerance_past_the_bounds_passes(ulps):
    # The field's top edge is y = 0; with its corners the frame's scale is exactly 2.
    problem = Problem((0.0, 0.0), (2.0, 0.0), (), bounds=(-1.0, -2.0, 3.0, 0.0))
    beyond = 2 * 2e-8 if not ulps else math.nextafter(2 * 2e-8, 1.0)
    path = Trajectory([Line((0.0, 0.0), (2.0, beyond))])
    problems = check_trajectory(problem, path, 1.0)
    assert [p.startswith("segment 0 (line) leaves") for p in problems] == ([True] if ulps else [])


def test_corners_are_allowed_only_by_name():
    with pytest.raises(TypeError):
        check_trajectory(EXACT, Trajectory([Line((0.0, 0.0), (2.0, 0.0))]), 0.05, True)


def test_the_bounds_shrink_by_the_inflation():
    box = (-1.0, -1.0, 5.0, 1.0)
    path = Trajectory([Line((0.0, 0.0), (4.0, 0.0))])
    inside = Problem((0.0, 0.0), (4.0, 0.0), (), inflation=0.999, bounds=box)
    assert check_trajectory(inside, path, 0.05) == []
    for edge in ((0.0, 0.8), (0.0, -0.8)):
        bent = Trajectory([Line((0.0, 0.0), edge), Line(edge, (4.0, 0.0))])
        problem = Problem((0.0, 0.0), (4.0, 0.0), (), inflation=0.25, bounds=box)
        problems = check_trajectory(problem, bent, 0.05, allow_corners=True)
        assert problems == ["segment 0 (line) leaves the field bounds by 0.05 m",
                            "segment 1 (line) leaves the field bounds by 0.05 m"]  # fmt: skip
    back = Trajectory([Line((0.0, 0.0), (-0.8, 0.0)), Line((-0.8, 0.0), (4.0, 0.0))])
    problem = Problem((0.0, 0.0), (4.0, 0.0), (), inflation=0.25, bounds=box)
    problems = check_trajectory(problem, back, 0.05, allow_corners=True)
    assert problems == ["segment 0 (line) leaves the field bounds by 0.05 m",
                        "segment 1 (line) leaves the field bounds by 0.05 m"]  # fmt: skip


def test_the_messages_list_every_problem_in_order():
    disks = (Disk((2.0, 0.0), 0.5), Disk((9.0, 9.0), 0.5), Disk((3.0, 0.0), 0.25))
    problem = Problem((0.0, 0.0), (4.0, 0.0), disks, inflation=0.125)
    path = Trajectory([Line((0.0, 0.5), (2.0, 0.5)), Line((2.0, 0.5), (3.0, 0.0))])
    problems = check_trajectory(problem, path, 0.05)
    assert problems[0] == "starts at [0, 0.5], 0.5 m from the start [0, 0]"
    assert problems[1] == "ends 1 m from the goal, beyond the tolerance 0.05 m"
    assert problems[2] == "segment 0 (line) enters obstacles[0] by 0.125 m"
    assert problems[3].startswith("segment 1 (line) enters obstacles[0] by ")
    assert problems[4] == "segment 1 (line) enters obstacles[2] by 0.375 m"
    assert problems[5] == f"corner of {math.atan2(0.5, 1.0):.3g} rad between segments 0 and 1"
    assert len(problems) == 6
    assert check_trajectory(problem, Trajectory([]), 0.05) == ["has no segments"]


@pytest.mark.parametrize("mirror", [False, True])
def test_only_the_axis_directions_an_arc_sweeps_over_bound_it(mirror):
    # A short arc of a circle of radius 2 about (1, -0.5), through angle 0 only: its circle
    # leaves the tight box on every side, the arc only past xmax, by its point at angle 0.
    center = (1.0, -0.5)
    start, sweep = (-math.pi / 4, math.pi / 2) if not mirror else (math.pi / 4, -math.pi / 2)
    arc = Arc(center, 2.0, start, sweep)
    reach = 2.0 * math.cos(math.pi / 4)
    box = (center[0] - 0.5, center[1] - reach - 0.25, center[0] + 1.875, center[1] + reach + 0.25)
    problem = Problem(arc.start, arc.end, (), bounds=box)
    assert check_trajectory(problem, Trajectory([arc]), 0.05) == [
        "segment 0 (arc) leaves the field bounds by 0.125 m"
    ]


@pytest.mark.parametrize("mirror", [False, True])
def test_an_arc_over_no_axis_is_bounded_by_its_ends(mirror):
    # From 0.2 to 0.8 rad about (1, -0.5): its highest point is its end at 0.8 rad.
    center, radius = (1.0, -0.5), 2.0
    start, sweep = (0.2, 0.6) if not mirror else (0.8, -0.6)
    arc = Arc(center, radius, start, sweep)
    top = center[1] + radius * math.sin(0.8)
    box = (-1.0, -1.0, 3.5, top - 0.0625)
    problem = Problem(arc.start if not mirror else arc.end, (1.0, 0.0), (), bounds=box)
    problems = check_trajectory(problem, Trajectory([arc]), 10.0)
    assert problems[-1] == "segment 0 (arc) leaves the field bounds by 0.0625 m"
