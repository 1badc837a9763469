"""Filleting polylines: the arcs are tangent, keep clear, and are as large as the room and the
obstacles allow; measured by sampling the result, not by the fillet's own geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner import Arc, Disk, Line, Trajectory
from planner.fillet import fillet_corners, largest_fillet_radius

CORNER = Trajectory([Line((0.0, 0.0), (2.0, 0.0)), Line((2.0, 0.0), (2.0, 2.0))])


def _clearance(trajectory: Trajectory, disks) -> float:
    """Smallest distance [m] from dense samples of the path to the disks' boundaries."""
    points = trajectory.sample(1e-3)[:, :2]
    centers = np.array([d.center for d in disks])
    radii = np.array([d.radius for d in disks])
    distance = np.hypot(*(points[:, None, :] - centers[None, :, :]).transpose(2, 0, 1))
    return float((distance - radii).min())


def test_a_free_right_angle_gets_the_arc_that_uses_both_lines():
    rounded = fillet_corners([], CORNER)
    assert rounded.is_g1()
    (arc,) = rounded.segments
    assert isinstance(arc, Arc)
    assert arc.radius == pytest.approx(2.0)
    assert rounded.length == pytest.approx(math.pi)
    assert rounded.start == pytest.approx(CORNER.start) and rounded.end == pytest.approx(CORNER.end)


def test_inner_lines_are_shared_between_their_two_corners():
    zigzag = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 1)), Line((1, 1), (2, 1))])
    rounded = fillet_corners([], zigzag)
    assert rounded.is_g1()
    arcs = [s for s in rounded.segments if isinstance(s, Arc)]
    assert [a.radius for a in arcs] == pytest.approx([0.5, 0.5])


def test_an_obstacle_in_the_corner_limits_the_radius_to_touching_it():
    disk = Disk((1.6, 0.4), 0.1)
    rounded = fillet_corners([disk], CORNER)
    assert rounded.is_g1()
    (arc,) = [s for s in rounded.segments if isinstance(s, Arc)]
    assert arc.radius < 2.0
    # Clear, and touching: a larger arc would cut into the disk.
    assert _clearance(rounded, [disk]) == pytest.approx(0.0, abs=2e-3)
    assert _clearance(rounded, [disk]) >= -1e-9


def test_a_disk_the_largest_arc_would_cut_off_is_not_jumped_over():
    # The arc of radius 2 passes beyond this disk, leaving it between the arc and the corner.
    disk = Disk((1.9, 0.1), 0.05)
    assert math.dist((0.0, 2.0), disk.center) > 2.0 + disk.radius
    rounded = fillet_corners([disk], CORNER)
    assert _clearance(rounded, [disk]) >= -1e-9
    (arc,) = [s for s in rounded.segments if isinstance(s, Arc)]
    # The disk is on the arc's inner side, touching it.
    assert math.dist(arc.center, disk.center) + disk.radius == pytest.approx(arc.radius, abs=1e-6)


def test_a_disk_in_the_wedge_gives_the_radius_of_its_own_circle():
    inscribed = Disk((2.0 - 0.3, 0.3), 0.3)  # tangent to both lines
    assert largest_fillet_radius((2, 0), (1, 0), (0, 1), 2.0, [inscribed]) == pytest.approx(0.3)


def test_lines_that_do_not_turn_or_turn_back_get_no_arc():
    assert largest_fillet_radius((1, 0), (1, 0), (1, 0), 1.0, []) == 0.0
    assert largest_fillet_radius((1, 0), (1, 0), (-1, 0), 1.0, []) == 0.0
    back = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (0, 0))])
    assert fillet_corners([], back) == back


corner_points = st.tuples(st.floats(-2, 2), st.floats(-2, 2))


@settings(max_examples=60, deadline=None)
@given(
    middle=corner_points,
    disks=st.lists(st.builds(Disk, corner_points, st.floats(0.05, 0.6)), max_size=6),
)
def test_filleted_polylines_are_g1_and_clear(middle, disks):
    start, goal = (-3.0, 0.0), (3.0, 0.5)
    assume(min(math.dist(middle, start), math.dist(middle, goal)) > 0.2)
    polyline = Trajectory([Line(start, middle), Line(middle, goal)])
    turn = abs(polyline.g1_gaps()[0][1])
    assume(0.05 < turn < math.pi - 0.05)
    assume(not disks or _clearance(polyline, disks) > 1e-3)
    rounded = fillet_corners(disks, polyline)
    assert rounded.start == pytest.approx(start) and rounded.end == pytest.approx(goal)
    assert rounded.length <= polyline.length + 1e-9
    if disks:
        assert _clearance(rounded, disks) >= -1e-6
    arcs = [s for s in rounded.segments if isinstance(s, Arc)]
    if arcs:
        assert rounded.is_g1()
        # As large as allowed: it uses a whole line, or it touches a disk.
        uses_a_line = len(rounded.segments) == 2
        assert uses_a_line or (disks and _clearance(rounded, disks) < 5e-3)
