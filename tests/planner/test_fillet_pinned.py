"""The fillet's radius pinned: closed forms for a free corner and for a disk on the corner's
bisector, turned and mirrored, and an oracle of the test's own for the region an arc cuts off."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner import Arc, Disk, Line, Trajectory
from planner.fillet import fillet_corners, largest_fillet_radius


def _unit(angle):
    return np.array([math.cos(angle), math.sin(angle)])


def _corner(heading, turn):
    """Incoming and outgoing directions and the unit bisector towards the inside."""
    incoming, outgoing = _unit(heading), _unit(heading + turn)
    inside = outgoing - incoming
    return incoming, outgoing, inside / np.linalg.norm(inside)


@pytest.mark.parametrize("turn", [0.3, 1.0, math.pi / 2, 2.0, 2.5, 3.0])
@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("heading", [0.0, 0.7, -2.9])
def test_a_free_corner_gets_the_radius_its_tangent_room_allows(turn, side, heading):
    incoming, outgoing, _ = _corner(heading, side * turn)
    vertex = np.array([1.5, -0.5])
    radius = largest_fillet_radius(vertex, incoming, outgoing, 0.75, [])
    assert radius == pytest.approx(0.75 / math.tan(turn / 2), rel=1e-12)
    # A disk beyond the corner, outside the turn, or farther than the region, changes nothing.
    outside = Disk(tuple(vertex - 0.5 * _corner(heading, side * turn)[2]), 0.25)
    far = Disk(tuple(vertex + 50.0 * _corner(heading, side * turn)[2]), 1.0)
    assert largest_fillet_radius(vertex, incoming, outgoing, 0.75, [outside, far]) == radius


@pytest.mark.parametrize("turn", [0.5, 1.0, math.pi / 2, 2 * math.pi / 3])
@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("heading", [0.0, math.pi / 2, 2.0])
def test_a_disk_on_the_bisector_stops_the_arc_where_it_touches(turn, side, heading):
    # The arc of radius r leaves the corner by r (1 / cos(turn / 2) - 1) along the bisector:
    # it reaches a disk of radius rho at distance D when that is D - rho.
    distance, rho, room = 0.5, 0.1, 5.0
    incoming, outgoing, inside = _corner(heading, side * turn)
    vertex = np.array([-1.0, 2.0])
    disk = Disk(tuple(vertex + distance * inside), rho)
    radius = largest_fillet_radius(vertex, incoming, outgoing, room, [disk])
    expected = (distance - rho) / (1 / math.cos(turn / 2) - 1)
    assert expected * math.tan(turn / 2) < room
    # Found by halving to 2**-48 of the largest radius the lines leave room for.
    high = room / math.tan(turn / 2)
    assert abs(radius - expected) <= high * 2.0**-48 + 4e-16 * expected


def test_a_disk_over_the_corner_leaves_no_radius():
    incoming, outgoing, inside = _corner(0.0, math.pi / 2)
    disk = Disk(tuple(0.2 * inside), 0.2)  # touching the vertex from inside the turn
    assert largest_fillet_radius((0.0, 0.0), incoming, outgoing, 1.0, [disk]) == 0.0


@pytest.mark.parametrize(
    ("turn", "room", "fits"),
    [(0.5e-6, 1.0, False), (2e-6, 1.0, True), (math.pi - 2e-9, 1.0, True),
     (math.pi - 0.5e-9, 1.0, False), (1.0, 0.0, False), (1.0, -1.0, False), (1.0, 1e-12, True)],
)  # fmt: skip
def test_no_arc_where_the_lines_do_not_turn_turn_back_or_leave_no_room(turn, room, fits):
    incoming, outgoing, _ = _corner(0.3, turn)
    radius = largest_fillet_radius((0.0, 0.0), incoming, outgoing, room, [])
    if fits:
        assert radius == pytest.approx(room / math.tan(turn / 2), rel=1e-6)
        assert radius > 0
    else:
        assert radius == 0.0


def _arc_distance(point, center, radius, start, sweep):
    """Distance from `point` to the arc, exactly: to the circle if its direction lies in
    the swept span, else to the nearer end."""
    offset = np.asarray(point) - center
    angle = math.atan2(offset[1], offset[0])
    low = start if sweep > 0 else start + sweep
    if (angle - low) % (2 * math.pi) <= abs(sweep):
        return abs(math.hypot(*offset) - radius)
    ends = [center + radius * _unit(start), center + radius * _unit(start + sweep)]
    return min(math.dist(point, e) for e in ends)


def _clear(vertex, incoming, outgoing, turn, radius, disks, slack):
    """Whether the region the arc of `radius` cuts off (the arc, and the quadrilateral
    centre-t1-vertex-t2 outside its circle) keeps `slack` [m] from every disk."""
    tangent = radius * math.tan(abs(turn) / 2)
    t1, t2 = vertex - tangent * incoming, vertex + tangent * outgoing
    normal = math.copysign(1.0, turn) * np.array([-incoming[1], incoming[0]])
    center = t1 + radius * normal
    start = math.atan2(*(t1 - center)[::-1])
    quad = [center, t1, vertex, t2]
    for disk in disks:
        p = np.asarray(disk.center)
        if _arc_distance(p, center, radius, start, turn) < disk.radius + slack:
            return False
        edges = zip(quad, quad[1:] + quad[:1], strict=True)
        crosses = [(b - a)[0] * (p - a)[1] - (b - a)[1] * (p - a)[0] for a, b in edges]
        inside = all(c > 0 for c in crosses) or all(c < 0 for c in crosses)
        if inside and math.dist(p, center) > radius:
            return False
    return True


def _line_distance(p, a, b):
    a, b, p = map(np.asarray, (a, b, p))
    t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


@settings(max_examples=80, deadline=None)
@given(
    heading=st.floats(-math.pi, math.pi),
    turn=st.floats(0.05, 3.0),
    side=st.sampled_from([1.0, -1.0]),
    room=st.floats(0.2, 2.0),
    disks=st.lists(
        st.tuples(st.floats(0.0, 2.5), st.floats(-math.pi, math.pi), st.floats(0.02, 1.0)),
        min_size=1,
        max_size=6,
    ),
)
def test_the_radius_is_the_largest_whose_region_is_clear(heading, turn, side, room, disks):
    vertex = np.array([0.25, -0.5])
    incoming, outgoing, _ = _corner(heading, side * turn)
    a, b = vertex - room * incoming, vertex + room * outgoing
    # Each disk keeps off both lines by construction: its radius (at most 0.5 m) is a share
    # of its centre's distance from them. One within a millimetre of a line is left out.
    placed = []
    for distance, angle, share in disks:
        center = vertex + distance * _unit(angle)
        gap = min(_line_distance(center, a, vertex), _line_distance(center, vertex, b)) - 1e-6
        if gap > 1e-3:
            placed.append(Disk(tuple(center), min(0.5, share * gap)))
    assume(placed)
    radius = largest_fillet_radius(vertex, incoming, outgoing, room, placed)
    high = room / math.tan(turn / 2)
    assert 0.0 <= radius <= high * (1 + 1e-12)
    if radius > 0:
        assert _clear(vertex, incoming, outgoing, side * turn, radius, placed, -1e-9)
    if radius < high * (1 - 1e-9):
        bigger = radius * (1 + 1e-6) + 1e-9
        assert not _clear(vertex, incoming, outgoing, side * turn, bigger, placed, 1e-9)


def test_the_first_and_last_lines_lend_all_their_length_and_inner_ones_half():
    # Right angles: the radius of each corner is the room its tangents have.
    path = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 3)), Line((1, 3), (3.5, 3))])
    rounded = fillet_corners([], path)
    arcs = [s for s in rounded.segments if isinstance(s, Arc)]
    assert [a.radius for a in arcs] == pytest.approx([1.0, 1.5])
    lines = [s for s in rounded.segments if isinstance(s, Line)]
    assert [ln.length for ln in lines] == pytest.approx([3 - 1.0 - 1.5, 2.5 - 1.5])
    assert rounded.length == pytest.approx(1 + 3 + 2.5 - 2 * (1 + 1.5) + (math.pi / 2) * 2.5)
    # The first line is all used up: the path starts on the first arc.
    assert isinstance(rounded.segments[0], Arc)
    assert rounded.start == pytest.approx((0, 0)) and rounded.end == pytest.approx((3.5, 3))
    assert rounded.is_g1()


def test_a_corner_beside_an_arc_is_left_and_the_next_one_rounded():
    arc = Arc((0.0, 1.0), 1.0, -math.pi / 2, math.pi / 2)  # (0, 0) to (1, 1), heading +y
    path = Trajectory([arc, Line((1, 1), (1, 2)), Line((1, 2), (0, 2)), Line((0, 2), (0, 4))])
    rounded = fillet_corners([], path)
    kinds = [type(s).__name__ for s in rounded.segments]
    # The middle line's two halves go to its two corners: nothing of it is left.
    assert kinds == ["Arc", "Line", "Arc", "Arc", "Line"]
    assert [s.radius for s in rounded.segments if isinstance(s, Arc)][1:] == pytest.approx(
        [0.5, 0.5]
    )


def test_a_gap_a_zero_length_line_or_a_tiny_radius_leaves_the_corner():
    gap = Trajectory([Line((0, 0), (1, 0)), Line((1, 2e-9), (1, 1))])
    assert fillet_corners([], gap).segments == gap.segments
    near = Trajectory([Line((0, 0), (1, 0)), Line((1, 0.5e-9), (1, 1))])
    assert any(isinstance(s, Arc) for s in fillet_corners([], near).segments)
    # Room for a radius below a micrometre: the corner stays for an in-place turn.
    tiny = Trajectory([Line((0, 0), (0.5e-6, 0)), Line((0.5e-6, 0), (0.5e-6, 1))])
    assert all(isinstance(s, Line) for s in fillet_corners([], tiny).segments)
    some = Trajectory([Line((0, 0), (2e-6, 0)), Line((2e-6, 0), (2e-6, 1))])
    assert any(isinstance(s, Arc) for s in fillet_corners([], some).segments)


@pytest.mark.parametrize("turn", [math.pi / 2, 2.0])
@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("heading", [0.0, 1.0])
def test_a_disk_near_a_tangent_point_is_not_out_of_reach(turn, side, heading):
    # The largest arc leaves the incoming line a fifth of the room before the corner by
    # (room / 5)**2 / (2 r); a small disk there, beyond room * cos(turn / 2) of the corner.
    room = 1.0
    incoming, outgoing, _ = _corner(heading, side * turn)
    vertex = np.array([0.5, 0.5])
    high = room / math.tan(turn / 2)
    normal = side * np.array([-incoming[1], incoming[0]])
    bend = (room / 5) ** 2 / (2 * high)
    centre = vertex - 0.8 * room * incoming + 0.8 * bend * normal
    disk = Disk(tuple(centre), 0.5 * bend)
    assert math.dist(centre, vertex) > room * math.cos(turn / 2) + disk.radius
    radius = largest_fillet_radius(vertex, incoming, outgoing, room, [disk])
    assert 0 < radius < high * (1 - 1e-3)
    assert _clear(vertex, incoming, outgoing, side * turn, radius, [disk], -1e-9)
    assert not _clear(vertex, incoming, outgoing, side * turn, radius * (1 + 1e-6), [disk], 1e-9)
