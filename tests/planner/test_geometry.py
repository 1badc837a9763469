"""Exact checks of the geometric primitives: tangents, bitangents, distances, arcs."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from planner import Problem
from planner.geometry import (
    Disk,
    DiskSet,
    arc_min_distances,
    covered_arcs,
    distances_around_disk,
    segment_distances,
    segment_entry,
    segments_enter_disks,
    tangent_normals,
    tangent_segment,
    walk_reaches,
)
from planner.obstacles import ObstacleField
from planner.trajectory import Arc


def bitangents(a: Disk, b: Disk):
    found = []
    for s1 in (1, -1):
        for s2 in (1, -1):
            p1, p2, ok = tangent_segment(a.center, a.radius, s1, b.center, b.radius, s2)
            if ok:
                found.append((p1, p2, s1, s2))
    return found


@pytest.mark.parametrize(
    ("b", "count"),
    [
        (Disk((5, 0), 1), 4),  # apart
        (Disk((1.5, 0), 1), 2),  # overlapping
        (Disk((2, 0), 1), 2),  # touching: the inner tangents degenerate into a wall
        (Disk((0.2, 0), 0.5), 0),  # inside
        (Disk((0.5, 0), 0.5), 0),  # inside, touching from within: the tangent is a point
        (Disk((0, 0), 1), 0),  # identical
    ],
)
def test_bitangent_counts(b, count):
    assert len(bitangents(Disk((0, 0), 1), b)) == count


def _side_of(p1, p2, center):
    """+1 if `center` is to the left of the direction p1 -> p2, -1 if to the right."""
    d, w = np.subtract(p2, p1), np.subtract(center, p1)
    return int(np.sign(d[0] * w[1] - d[1] * w[0]))


circle = st.builds(Disk, st.tuples(st.floats(-5, 5), st.floats(-5, 5)), st.floats(0.05, 3))


@given(circle, circle)
def test_bitangents_touch_both_circles_on_the_requested_side(a, b):
    for p1, p2, s1, s2 in bitangents(a, b):
        assert math.dist(p1, a.center) == pytest.approx(a.radius, abs=1e-9)
        assert math.dist(p2, b.center) == pytest.approx(b.radius, abs=1e-9)
        if math.dist(p1, p2) < 1e-6:
            continue
        # Tangent: the radius is perpendicular to the line at both ends.
        d = np.subtract(p2, p1) / math.dist(p1, p2)
        assert abs(np.dot(np.subtract(p1, a.center), d)) < 1e-6 * max(1, a.radius)
        assert abs(np.dot(np.subtract(p2, b.center), d)) < 1e-6 * max(1, b.radius)
        assert _side_of(p1, p2, a.center) == s1
        assert _side_of(p1, p2, b.center) == s2


def test_point_tangent_length_is_pythagorean():
    _, p2, ok = tangent_segment((3, 0), 0.0, 1, (0, 0), 1.0, 1)
    assert ok
    assert math.dist((3, 0), p2) == pytest.approx(math.sqrt(8))


def test_segment_distance_cases():
    d = segment_distances((0, 0), (4, 0), [[2, 3], [-3, 4], [7, -4], [1, 0]])
    assert d.tolist() == pytest.approx([3, 5, 5, 0])


@given(
    st.floats(-math.pi, math.pi),
    st.floats(-2 * math.pi, 2 * math.pi).filter(lambda s: abs(s) > 1e-3),
    st.lists(st.tuples(st.floats(-4, 4), st.floats(-4, 4)), min_size=1, max_size=5),
)
def test_arc_min_distance_matches_dense_sampling(start, sweep, points):
    arc = Arc((0.5, -0.25), 1.5, start, sweep)
    exact = arc_min_distances(arc.center, arc.radius, start, sweep, np.array(points))
    samples = arc.poses(np.linspace(0, arc.length, 20001))[:, :2]
    sampled = np.hypot(*(np.array(points)[:, None, :] - samples[None]).transpose(2, 0, 1))
    assert (exact <= sampled.min(axis=1) + 1e-9).all()
    assert exact == pytest.approx(sampled.min(axis=1), abs=arc.length / 20000 + 1e-9)


def test_covered_arc_of_two_overlapping_unit_circles():
    mid, half = covered_arcs((0, 0), 1.0, [[1.0, 0.0]], [1.0], tol=0.0)
    assert mid.tolist() == pytest.approx([0.0])
    assert half.tolist() == pytest.approx([math.pi / 3])  # intersection points at +-60 deg
    field = ObstacleField(Problem((-3, 0), (3, 3), (Disk((0, 0), 1.0), Disk((1, 0), 1.0))))
    assert field.boundary_blocked([0], [0.5])[0]
    assert not field.boundary_blocked([0], [1.2])[0]


def test_covered_arc_of_a_larger_disk_is_more_than_half_the_circle():
    # The unit circle crosses the circle of radius 2 round (1.5, 0) where x = -0.25: more
    # than a half turn of it, acos(-0.25) either side of the direction of the centre.
    mid, half = covered_arcs((0, 0), 1.0, [[1.5, 0.0]], [2.0], tol=0.0)
    assert mid.tolist() == [0.0]
    assert half.tolist() == pytest.approx([math.acos(-0.25)], abs=1e-15)


def test_covered_arcs_of_contained_and_containing_disks():
    _, half = covered_arcs((0, 0), 1.0, [[0.1, 0.0], [0.2, 0.0]], [5.0, 0.1])
    assert half[0] >= math.pi  # the big disk covers the whole circle
    assert half[1] == -1.0  # the small one, inside, covers none of it


@pytest.mark.parametrize("radius", [1e-9, 3e-8, 1e-6, 0.25])
def test_segment_entry_of_a_small_disk_on_a_long_line_is_exact(radius):
    # The centre sits on the line at x = 2: the segment enters at x = 2 - r, a fraction
    # (2 - r) / 4 along it; b² - a c would lose the small disk entirely.
    entry = segment_entry((0.0, 0.0), (4.0, 0.0), [(2.0, 0.0)], [radius])
    assert entry[0] == pytest.approx((2.0 - radius) / 4.0, abs=1e-15)
    off_line = segment_entry((0.0, 0.0), (4.0, 0.0), [(2.0, 1.01 * radius)], [radius])
    assert off_line[0] == np.inf


def test_covered_arcs_of_a_concentric_disk_are_all_or_nothing():
    _, half = covered_arcs((1.0, 2.0), 1.0, [[1.0, 2.0], [1.0, 2.0]], [2.0, 0.5], tol=0.0)
    assert half.tolist() == [math.pi, -1.0]


def test_covered_arcs_of_all_or_nothing_raise_no_floating_point_error():
    # A disk around the circle, one far from it, and concentric ones larger and smaller:
    # all or none of the circle, without a NaN on the way (they are asked for by the pair).
    with np.errstate(all="raise"):
        centers = [[0.1, 0.0], [5.0, 0.0], [0.0, 0.0], [0.0, 0.0]]
        _, half = covered_arcs((0.0, 0.0), 1.0, centers, [5.0, 1.0, 2.0, 0.5])
    assert half.tolist() == [math.pi, -1.0, math.pi, -1.0]


def test_segments_enter_disks_at_their_reach_and_not_on_it():
    # The segment (0, 0)-(4, 0) against disks given by centre and squared reach: one it
    # crosses, one it touches (not entered: strictly closer counts), one beyond its end,
    # one round its start.
    start, end = np.zeros(4), np.array([4.0, 4.0, 4.0, 4.0])
    cx = np.array([[2.0, 2.0, 5.0, -0.5]])
    cy = np.array([[0.5, 0.6, 0.0, 0.0]])
    reach2 = np.array([[0.36, 0.36, 0.81, 0.36]])
    entered = segments_enter_disks(start, np.zeros(4), end, np.zeros(4), cx, cy, reach2)
    assert entered.tolist() == [True, False, False, True]
    # A segment of length zero is its point.
    x, y = np.array([1.0]), np.array([0.0])
    near, far = ([[1.3]], [[0.0]], [[0.1]]), ([[1.4]], [[0.0]], [[0.1]])
    assert segments_enter_disks(x, y, x, y, *near).tolist() == [True]
    assert segments_enter_disks(x, y, x, y, *far).tolist() == [False]


def test_tangents_from_a_point_on_the_circle_and_between_touching_circles():
    # From a point on the circle the one tangent is the point itself, on either side.
    for side in (1, -1):
        _, p2, ok = tangent_segment((1.0, 0.0), 0.0, 1, (0.0, 0.0), 1.0, side)
        assert bool(ok) and p2.tolist() == pytest.approx([1.0, 0.0], abs=1e-12)
    # Coincident centres have none; touching circles have no inner tangent, only outer.
    assert not tangent_segment((0, 0), 1.0, 1, (0, 0), 2.0, 1)[2]
    assert not tangent_segment((0, 0), 1.0, 1, (2, 0), 1.0, -1)[2]
    assert tangent_segment((0, 0), 1.0, 1, (2, 0), 1.0, 1)[2]
    assert tangent_segment((0, 0), 1.0, 1, (2.001, 0), 1.0, -1)[2]


def test_the_way_around_a_disk_is_the_straight_line_where_that_misses_it():
    points = np.array([[-2.0, 3.0], [0.5, 0.0], [-2.0, 0.0]])
    goal = (2.0, 0.5)
    around = distances_around_disk(points, goal, (0.0, 0.0), 1.0)
    # Clear of the disk (the line passes 1.48 from its centre); inside it; and the closed
    # form round it from (-2, 0), whose straight line passes 0.25 from the centre.
    assert around[0] == pytest.approx(math.hypot(4.0, 2.5), abs=1e-15)
    assert around[1] == pytest.approx(math.hypot(1.5, 0.5), abs=1e-15)
    d_goal = math.hypot(*goal)
    between = math.pi - math.atan2(goal[1], goal[0])
    arc = between - math.acos(1 / 2) - math.acos(1 / d_goal)
    assert around[2] == pytest.approx(math.sqrt(3) + math.sqrt(d_goal**2 - 1) + arc, rel=1e-12)
    # A goal inside the disk leaves only the straight line.
    inside = distances_around_disk(points, (0.2, 0.0), (0.0, 0.0), 1.0)
    assert inside == pytest.approx(np.hypot(*(points - (0.2, 0.0)).T), abs=1e-15)


def test_tangents_to_a_point_on_the_circle_and_inside_it():
    # To a point on the circle (as a goal may be) the one tangent touches it, on either side.
    for side in (1, -1):
        p1, _, ok = tangent_segment((0.0, 0.0), 1.0, side, (1.0, 0.0), 0.0, 1)
        assert bool(ok) and p1.tolist() == pytest.approx([1.0, 0.0], abs=1e-12)
    # A point inside by more than the tolerance has none; a point and itself have none.
    assert not tangent_normals((0.5, 0.0), 0.0, 1, (0.0, 0.0), 1.0, 1)[2]
    assert not tangent_normals((1.0, 2.0), 0.0, 1, (1.0, 2.0), 0.0, 1)[2]


@pytest.mark.parametrize("side", [1, -1])
def test_a_point_inside_within_the_tolerance_is_on_the_circle(side):
    # 0.5 inside the unit circle, with a tolerance of exactly 0.5 and one float less: the
    # normal is then the unit direction to the centre, times the side.
    nx, ny, ok = tangent_normals((0.25, 0.0), 0.0, 1, (-0.25, 0.0), 1.0, side, tol=0.5)
    assert bool(ok) and [float(nx), float(ny)] == [-side, 0.0]
    # 0.25 + (0.75 - ulp) is exactly 1 - ulp: within one float of the limit, and short of it.
    tol = math.nextafter(0.75, 0.0)
    assert tangent_normals((0.25, 0.0), 0.0, 1, (0.0, 0.0), 1.0, side, tol=0.75)[2]
    assert not tangent_normals((0.25, 0.0), 0.0, 1, (0.0, 0.0), 1.0, side, tol=tol)[2]


def test_inner_tangents_of_circles_within_the_tolerance_of_touching_are_a_wall():
    # Radii 1 and 0.5 touch at a distance of 1.5; with a tolerance of 0.25 the inner
    # tangents exist only beyond 1.75 (all exact in binary), the outer ones at both.
    within, at_limit, beyond = 1.625, 1.75, math.nextafter(1.75, 2.0)
    for s1, s2 in ((1, -1), (-1, 1)):
        assert not tangent_normals((0, 0), 1.0, s1, (within, 0), 0.5, s2, tol=0.25)[2]
        assert not tangent_normals((0, 0), 1.0, s1, (at_limit, 0), 0.5, s2, tol=0.25)[2]
        assert tangent_normals((0, 0), 1.0, s1, (beyond, 0), 0.5, s2, tol=0.25)[2]
    assert tangent_normals((0, 0), 1.0, 1, (at_limit, 0), 0.5, 1, tol=0.25)[2]


@given(circle, circle, st.sampled_from([0.0, 1e-7, 0.25]))
def test_covered_arcs_end_at_the_reach_of_the_disk(a, b, tol):
    (mid,), (half,) = covered_arcs(a.center, a.radius, [b.center], [b.radius], tol)
    reach, d = b.radius + tol, math.dist(a.center, b.center)
    if half == -1.0:  # none covered: the circle's nearest point is at the reach or beyond
        assert abs(d - a.radius) >= reach * (1 - 1e-12)
        return
    if half == math.pi:  # all covered: its farthest point is within the reach
        assert d + a.radius <= reach * (1 + 1e-12)
        return
    assert 0.0 <= half < math.pi
    assert mid == pytest.approx(math.atan2(b.center[1] - a.center[1], b.center[0] - a.center[0]))

    def distance_at(angle):
        on_circle = np.add(a.center, a.radius * np.array([math.cos(angle), math.sin(angle)]))
        return math.dist(on_circle, b.center)

    # The arc's ends are where the circle crosses the reach: within 1e-14 of the radii over
    # 200000 random pairs (an arccos error near 0 or pi moves an end along the reach).
    scale = a.radius + b.radius + tol
    assert distance_at(mid - half) == pytest.approx(reach, abs=1e-12 * scale)
    assert distance_at(mid + half) == pytest.approx(reach, abs=1e-12 * scale)
    assert distance_at(mid) <= reach


def test_covered_arcs_of_touching_disks_and_of_the_circle_itself_are_empty():
    # With no tolerance a disk touching the circle from outside or from within covers no
    # arc (the touching point is on its boundary), nor does a disk whose boundary is the
    # circle; a disk that touches it from around it covers all of it.
    centers = [[2.0, 0.0], [0.5, 0.0], [0.0, 0.0], [1.0, 0.0]]
    _, half = covered_arcs((0.0, 0.0), 1.0, centers, [1.0, 0.5, 1.0, 2.0], tol=0.0)
    assert half.tolist() == [-1.0, -1.0, -1.0, math.pi]
    # A tolerance widens the reach: 1.5 from a centre 2 away crosses at cos = 11/16.
    _, half = covered_arcs((0.0, 0.0), 1.0, [[2.0, 0.0]], [1.0], tol=0.5)
    assert half[0] == pytest.approx(math.acos(11 / 16), rel=1e-15)


reach_point = st.tuples(st.floats(-3, 3), st.floats(-3, 3))


@given(
    st.lists(st.tuples(reach_point, reach_point), min_size=1, max_size=4),
    st.lists(st.tuples(reach_point, st.floats(0.01, 2)), min_size=1, max_size=3),
)
def test_segments_enter_disks_as_their_distance_says(segments, disks):
    p, q = (np.array(ends, dtype=float) for ends in zip(*segments, strict=True))
    centers = np.array([c for c, _ in disks], dtype=float)
    reach = np.array([r for _, r in disks])
    distances = np.array([segment_distances(a, b, centers) for a, b in zip(p, q, strict=True)])
    # Squared distances and the clamped projection round differently from the distance:
    # leave out disks whose boundary the segment passes within round-off of.
    assume(np.all(np.abs(distances - reach) > 1e-9))
    entered = segments_enter_disks(*p.T, *q.T, *centers.T, reach**2)
    assert entered.tolist() == (distances < reach).any(axis=1).tolist()
    # The same, given as one table of disks per segment.
    per_segment = (np.broadcast_to(a[:, None], (len(a), len(p))) for a in (*centers.T, reach**2))
    assert segments_enter_disks(*p.T, *q.T, *per_segment).tolist() == entered.tolist()


TAU = 2 * math.pi


@pytest.mark.parametrize(
    ("angle", "side", "inner_half", "reach"),
    [
        # Walking counter-clockwise into the interval [0.5, 1.5], deeper than the
        # tolerance within [0.75, 1.25] (all exact in binary).
        (0.25, 1, 0.25, 0.25),  # ahead: stopped at the near edge
        (0.25 - TAU, 1, 0.25, 0.25),  # the same, written a turn down
        (0.5, 1, 0.25, 0.0),  # on the near edge
        (1.0, 1, 0.25, 0.0),  # in the middle
        (1.25, 1, 0.25, 0.0),  # on the far edge of the deep part: still inside
        (1.375, 1, 0.25, math.inf),  # in the band on the far side: leaving
        (1.5, 1, 0.25, math.inf),  # on the far edge
        (1.625, 1, 0.25, TAU - 1.125),  # just past it: ahead, all the way round
        (1.0, 1, -1.0, 0.0),  # none of it deep: the near half stops the walk,
        (1.125, 1, -1.0, math.inf),  # and the far half lets it leave
        # Clockwise, the near edge is 1.5 and the far one 0.5.
        (1.75, -1, 0.25, 0.25),
        (0.75, -1, 0.25, 0.0),
        (0.625, -1, 0.25, math.inf),
        (0.25, -1, 0.25, TAU - 1.25),
    ],
)
def test_walk_reaches_along_a_circle_past_one_interval(angle, side, inner_half, reach):
    reaches = walk_reaches(angle, side, np.array([1.0]), np.array([0.5]), np.array([inner_half]))
    # Angles written a turn down, and the modulo, round off by a few ulps of 2 pi.
    assert reaches.tolist() == pytest.approx([reach], abs=4 * math.ulp(TAU))


def test_the_way_around_a_disk_from_straight_behind_it():
    # From 4 behind a disk of radius 2 to 4 beyond it: two tangents of sqrt(12) and the
    # arc between their touching points, pi - 2 acos(1/2).
    around = distances_around_disk([[-3.0, -1.0]], (5.0, -1.0), (1.0, -1.0), 2.0)
    assert around[0] == pytest.approx(4 * math.sqrt(3) + 2 * math.pi / 3, rel=1e-15)
    # Point, centre and goal in a line, where the cosine of the angle at the centre rounds
    # to just below -1: the point is 3 times as far as the goal, on the other side.
    center, goal, far_side = (-0.03, 0.96), (3.97, 3.08), (-12.03, -5.4)
    around = distances_around_disk([far_side], goal, center, 1.0)
    d_goal = math.dist(goal, center)
    d_point = 3 * d_goal
    arc = math.pi - math.acos(1 / d_point) - math.acos(1 / d_goal)
    closed_form = math.sqrt(d_point**2 - 1) + math.sqrt(d_goal**2 - 1) + arc
    assert around[0] == pytest.approx(closed_form, rel=1e-12)
    # As far on the goal's side, where the cosine rounds to just above 1: the straight line.
    same_side = (11.97, 7.32)
    with np.errstate(all="raise"):
        around = distances_around_disk([same_side], goal, center, 1.0)
    assert around[0] == pytest.approx(math.dist(same_side, goal), abs=1e-15)


def test_the_way_around_a_disk_from_or_to_its_boundary_is_the_straight_line():
    # Disks are closed: a point or a goal on the circle is in the disk, and gets the
    # straight line like one inside it, though that line crosses the disk.
    on_circle, behind = (1.0, 0.0), (-2.0, 0.0)
    assert distances_around_disk([behind], on_circle, (0.0, 0.0), 1.0).tolist() == [3.0]
    assert distances_around_disk([on_circle], behind, (0.0, 0.0), 1.0).tolist() == [3.0]


def test_tangents_and_ways_around_that_do_not_exist_raise_no_floating_point_error():
    # The planner asks for them by the thousand: circles inside each other have no
    # tangent, and points inside a disk get the straight line, without a NaN on the way.
    with np.errstate(all="raise"):
        for s2 in (1, -1):
            assert not tangent_normals((0, 0), 3.0, 1, [(0.5, 0.0)], 1.0, s2)[2].any()
        points = np.array([[0.5, 0.0], [-6.0, 0.0]])
        around = distances_around_disk(points, (6.0, 0.0), (0.0, 0.0), 3.0)
    assert around[0] == 5.5
    assert around[1] == pytest.approx(2 * math.sqrt(27) + 3.0 * math.pi / 3, rel=1e-15)


def mixed_disks(seed: int) -> DiskSet:
    """Small disks, some touching exactly, among a few of radius 4: two size groups."""
    rng = np.random.default_rng(seed)
    centers = rng.uniform(0.0, 20.0, (300, 2))
    radii = np.concatenate([rng.uniform(0.2, 0.6, 290), np.full(10, 4.0)])
    # Disk 1 touches disk 0, and disk 291 touches disk 290, exactly.
    centers[1] = centers[0] + [radii[0] + radii[1], 0.0]
    centers[291] = centers[290] + [0.0, 8.0]
    return DiskSet.of_arrays(centers, radii)


@pytest.mark.parametrize("seed", [0, 1])
def test_overlapping_pairs_are_every_touching_pair_in_order(seed):
    disks = mixed_disks(seed)
    assert len(disks.groups()) == 2
    i, j = np.triu_indices(len(disks), 1)
    d = np.hypot(*(disks.centers[i] - disks.centers[j]).T)
    touch = d <= disks.radii[i] + disks.radii[j] + 1e-9
    expected = np.column_stack([i[touch], j[touch]])
    pairs = disks.overlapping_pairs(1e-9)
    assert pairs.tolist() == expected.tolist()
    assert [0, 1] in pairs.tolist() and [290, 291] in pairs.tolist()


def test_the_tree_of_a_disk_set_holds_every_disk_under_its_own_index():
    for disks in (mixed_disks(0), DiskSet.of_arrays(mixed_disks(0).centers, np.full(300, 0.3))):
        dist, idx = disks.tree().query(disks.centers, k=1)
        assert idx.tolist() == list(range(len(disks))) and not dist.any()
