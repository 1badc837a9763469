"""`planner.check_trajectory`: each kind of problem is found and said, and the built-ins'
plans pass."""

from __future__ import annotations

import math

from hypothesis import given, settings

import planner
from planner import Arc, Disk, Line, Problem, Trajectory, check_trajectory
from tests.strategies import problems

PROBLEM = Problem((0.0, 0.0), (4.0, 0.0), (Disk((2.0, 0.0), 0.5),), inflation=0.1)
ABOVE = Trajectory(
    [Line((0.0, 0.0), (0.0, 1.0)), Arc((0.5, 1.0), 0.5, math.pi, -math.pi / 2),
     Line((0.5, 1.5), (3.5, 1.5)), Arc((3.5, 1.0), 0.5, math.pi / 2, -math.pi / 2),
     Line((4.0, 1.0), (4.0, 0.0))]
)  # fmt: skip


def test_a_clear_g1_path_has_no_problems():
    assert ABOVE.is_g1()
    assert check_trajectory(PROBLEM, ABOVE, 0.05) == []


def test_a_path_from_elsewhere_and_to_elsewhere_is_refused():
    moved = Trajectory([Line((0.0, 1.0), (4.0, 1.0))])
    found = check_trajectory(PROBLEM, moved, 0.05)
    assert found == [
        "starts at [0, 1], 1 m from the start [0, 0]",
        "ends 1 m from the goal, beyond the tolerance 0.05 m",
    ]
    assert check_trajectory(PROBLEM, moved, 1.5)[1:] == []


def test_a_collision_names_the_segment_the_obstacle_and_the_depth():
    through = Trajectory([Line((0.0, 0.0), (4.0, 0.0))])
    assert check_trajectory(PROBLEM, through, 0.05) == [
        "segment 0 (line) enters obstacles[0] by 0.6 m"
    ]
    # The arc's circle comes within 0.5 m of the disk's centre, 0.1 m inside the inflated disk.
    low_arc = Trajectory([Arc((2.0, -2.0), 2.5, math.pi / 2 + 0.3, -0.6)])
    assert check_trajectory(PROBLEM, low_arc, 10.0)[-1] == (
        "segment 0 (arc) enters obstacles[0] by 0.1 m"
    )


def test_corners_are_refused_unless_allowed_and_gaps_always():
    corner = Trajectory([Line((0, 0), (2, 1)), Line((2, 1), (4, 0))])
    assert check_trajectory(PROBLEM, corner, 0.05) == [
        "corner of 0.927 rad between segments 0 and 1"
    ]
    assert check_trajectory(PROBLEM, corner, 0.05, allow_corners=True) == []
    gap = Trajectory([Line((0, 0), (2, 1)), Line((2, 1.1), (4, 0))])
    assert check_trajectory(PROBLEM, gap, 0.05, allow_corners=True) == [
        "gap of 0.1 m between segments 0 and 1"
    ]


@settings(max_examples=25, deadline=None)
@given(problem=problems(max_disks=6))
def test_every_builtin_plan_passes(problem):
    for method in planner.METHODS:
        result = planner.plan(problem, method)
        if result.found:
            assert check_trajectory(problem, result.trajectory, 1e-6) == [], method


def test_a_path_along_an_obstacle_may_touch_it():
    tangent = Trajectory([Line((0.0, 0.6), (4.0, 0.6))])
    problem = Problem((0.0, 0.6), (4.0, 0.6), (Disk((2.0, 0.0), 0.5),), inflation=0.1)
    assert check_trajectory(problem, tangent, 0.05) == []
    inside = Trajectory([Line((0.0, 0.59), (4.0, 0.6))])
    assert check_trajectory(problem, inside, 0.05)[-1].startswith("segment 0 (line) enters")
