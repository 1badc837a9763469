"""The obstacle field's queries at the walls and the pinches, at their tolerance: points
beyond a wall, arcs that bulge past one, and the first pinch a segment slips through."""

import math

import numpy as np
import pytest

from planner import Disk, Problem
from planner._boundary import BoundaryTable
from planner.geometry import segment_distances
from planner.obstacles import ALL_BLOCKERS_BELOW, PINCH_TOL, ObstacleField
from planner.trajectory import Arc

BOUNDS = (-2.0, -1.0, 3.0, 2.0)


@pytest.fixture(scope="module")
def walled():
    return ObstacleField(Problem((0, 0), (1, 1), (Disk((0.5, -0.5), 0.2),), 0.1, BOUNDS))


# Right, top, left, bottom: the wall's outward normal and the box column it bounds (an
# even column bounds x, an odd one y).
WALLS = [((1, 0), 2), ((0, 1), 3), ((-1, 0), 0), ((0, -1), 1)]


@pytest.mark.parametrize(("normal", "column"), WALLS)
def test_a_point_is_beyond_a_wall_only_past_the_tolerance(walled, normal, column):
    box, tol = walled.box, walled.tol
    middle = np.array([0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])])
    normal = np.array(normal, dtype=float)
    on_wall = middle + normal * abs(box[column] - middle[column % 2])
    assert not walled.outside_box(on_wall)
    assert not walled.outside_box(on_wall + 0.5 * tol * normal)
    assert walled.outside_box(on_wall + 2 * tol * normal)
    assert not walled.outside_box(middle)


@pytest.mark.parametrize(("normal", "column"), WALLS)
@pytest.mark.parametrize("turn", [1, -1])
def test_an_arc_leaves_the_box_where_its_bulge_passes_a_wall(walled, normal, column, turn):
    # An arc round the box's centre, one radian long and centred on the wall's normal: its
    # ends stay well inside, and it spreads too little to reach the other walls, so only
    # its bulge can reach this one.
    box, tol = walled.box, walled.tol
    # Off the box's centre, so that each wall's distance depends on the centre's sign.
    centre = np.array([0.5 * (box[0] + box[2]) + 0.05, 0.5 * (box[1] + box[3]) + 0.05])
    gap = abs(box[column] - centre[column % 2])
    start = math.atan2(normal[1], normal[0]) - turn * 0.5
    assert not walled.arc_leaves_box(Arc(tuple(centre), gap - 2 * tol, start, turn * 1.0))
    assert walled.arc_leaves_box(Arc(tuple(centre), gap + 2 * tol, start, turn * 1.0))
    assert not walled.outside_box(centre + (gap + 2 * tol) * math.cos(0.5) * np.array(normal))


@pytest.mark.parametrize(("normal", "column"), WALLS)
def test_a_circle_across_a_wall_is_blocked_beyond_it_and_free_inside(normal, column):
    # A circle of radius 0.4 whose centre lies 0.2 inside the wall: the points of it
    # beyond the wall are those within acos(0.5) of the wall's normal.
    middle = np.array([0.5, 0.5])
    normal = np.array(normal, dtype=float)
    centre = middle + normal * (abs(BOUNDS[column] - middle[column % 2]) - 0.2)
    field = ObstacleField(Problem((0, 0), (1, 0), (Disk(tuple(centre), 0.4),), 0.0, BOUNDS))
    wall = math.atan2(normal[1], normal[0])
    edge = math.acos(0.5)
    angles = wall + np.array([0.0, edge - 0.01, -(edge - 0.01), edge + 0.01, math.pi])
    assert field.boundary_blocked([0] * 5, angles).tolist() == [True] * 3 + [False] * 2
    assert field.alive.tolist() == [True]
    # Beyond the wall, but by less than the tolerance: on it, not past it.
    (c,), (r,), tol = field.disks.centers, field.disks.radii, field.tol
    h = abs(field.box[column] - c[column % 2])
    past = [wall + math.acos((h + depth) / r) for depth in (0.5 * tol, 2 * tol)]
    assert field.boundary_blocked([0, 0], past).tolist() == [False, True]


@pytest.mark.parametrize(("normal", "column"), WALLS)
def test_an_arc_past_a_wall_by_less_than_the_tolerance_stays_in_the_box(walled, normal, column):
    box, tol = walled.box, walled.tol
    centre = np.array([0.5 * (box[0] + box[2]) + 0.05, 0.5 * (box[1] + box[3]) + 0.05])
    gap = abs(box[column] - centre[column % 2])
    start = math.atan2(normal[1], normal[0]) - 0.5
    assert not walled.arc_leaves_box(Arc(tuple(centre), gap + 0.5 * tol, start, 1.0))
    assert not walled.arc_leaves_box(Arc(tuple(centre), gap - 0.5 * tol, start, 1.0))


@pytest.mark.parametrize("height", [-1.0, 0.0, 3.0])
def test_the_first_hit_is_found_near_either_end_whichever_way_a_segment_runs(height):
    # One disk near the left end of a long segment, at heights that put the segment's
    # frame y below, at and above the frame x of its left end.
    field = ObstacleField(
        Problem((5, height), (-2, height), (Disk((0, height + 0.05), 0.3),), 0.0, (-3, -2, 6, 4))
    )
    p, q = field.frame.to_frame([(4, height), (-1, height)])
    assert field.first_hit(p, q) == field.first_hit(q, p) == 0
    p, q = field.frame.to_frame([(4, height + 1), (-1, height + 1)])
    assert field.first_hit(p, q) == field.first_hit(q, p) == -1


def test_a_disk_entered_before_a_pinch_on_a_short_segment_is_hit_first():
    # The pinch at x = 3 of two touching disks, and a disk across the line before it: on a
    # segment far shorter than the field, the disk still comes first.
    disks = (Disk((3, 3), 1), Disk((3, 1), 1), Disk((3.7, 2), 0.2), Disk((-20, 2), 1))
    field = ObstacleField(Problem((25, 2), (-25, 2), disks))
    p, q = field.frame.to_frame([(4.2, 2), (2.5, 2)])
    assert float(np.hypot(*(q - p))) < 0.1
    assert field.first_hit(p, q) == 2


def test_an_arc_through_a_pinch_is_blocked_but_one_that_ends_there_is_clear():
    # Disks touching at the origin, and a circle of radius 2 through it that holds the
    # left one, touching it there from outside: its arc meets neither disk, but slips
    # between them.
    field = ObstacleField(Problem((0, 3), (0, -3), (Disk((-0.5, 0), 0.5), Disk((0.5, 0), 0.5))))
    centre, radius = tuple(field.frame.to_frame([-2, 0])), 2 / field.frame.scale
    assert not field.arc_clear(Arc(centre, radius, -0.3, 0.6))
    assert field.arc_clear(Arc(centre, radius, -0.3, 0.3))


@pytest.mark.parametrize(("short", "clear"), [(9.5, False), (10.5, True)])
def test_a_segment_that_stops_short_of_a_pinch_is_clear_beyond_ten_tolerances(short, clear):
    # Along the common tangent of two disks touching at the origin, from far away to a
    # point `short` tolerances before it: the disks stay outside, the pinch decides.
    field = ObstacleField(Problem((0, 3), (0, -3), (Disk((-0.5, 0), 0.5), Disk((0.5, 0), 0.5))))
    p, pinch = field.frame.to_frame([(0, 2), (0, 0)])
    q = pinch + np.array([0.0, short * field.tol])
    assert field.segment_clear(p, q) == clear


def test_the_first_pinch_along_a_segment_names_a_disk_of_its_pair():
    # Two pairs of touching disks pinch the line y = 2 at x = 3 and x = 1; a segment along
    # it from x = 4 (far from the origin) to x = 0 slips through x = 3 first.
    disks = (Disk((1, 3), 1), Disk((1, 1), 1), Disk((3, 3), 1), Disk((3, 1), 1))
    field = ObstacleField(Problem((5, 2), (-1, 2), disks))
    p, q = field.frame.to_frame([(4, 2), (0, 2)])
    assert field.first_hit(p, q) in (2, 3)
    assert field.first_hit(q, p) in (0, 1)
    assert not field.segment_clear(p, q)
    # With a disk entered after the pinches, the first pinch still comes first.
    further = ObstacleField(Problem((5, 2), (-2, 2), (*disks, Disk((-0.5, 2), 0.3))))
    p, q = further.frame.to_frame([(4, 2), (-1, 2)])
    assert further.first_hit(p, q) in (2, 3)
    assert further.first_hit(q, p) == 4


def test_a_walk_names_the_disk_or_the_wall_it_runs_into():
    # Disk 0 crosses the top wall; disk 1 overlaps it on the left. Walking counter-clockwise
    # from its bottom, the walk meets the wall first; clockwise, disk 1.
    field = ObstacleField(
        Problem((0, -0.5), (2.5, -0.5), (Disk((0, 1.5), 1), Disk((-1.5, 1.5), 1)), 0.0, BOUNDS)
    )
    bottom = -0.5 * math.pi
    assert field.first_blocker_of_walk(0, bottom, 1) == -1
    assert field.first_blocker_of_walk(0, bottom, -1) == 1
    # The wall, 0.5 above the centre, crosses the circle 30 degrees above its right side.
    assert field.free_sweep(0, bottom, 1) == pytest.approx(2 * math.pi / 3, abs=1e-6)
    # Its top lies beyond the wall, its bottom inside the field.
    assert field.boundary_blocked([0, 0], [0.5 * math.pi, bottom]).tolist() == [True, False]


def test_blocked_arcs_are_where_a_neighbour_overlaps_and_none_where_it_touches():
    # Unit circles 1.2 apart cover each other over half an angle of acos(0.6) either side of
    # the line of centres; circles 2 apart only touch.
    overlapping = ObstacleField(Problem((0, 3), (1, 3), (Disk((0, 0), 1), Disk((1.2, 0), 1))))
    begin, width = overlapping.blocked_arcs(0)
    half = math.acos(0.6)
    assert len(begin) == 1
    assert begin[0] == pytest.approx(-half, abs=1e-6)
    assert width[0] == pytest.approx(2 * half, abs=1e-6)
    assert overlapping.boundary_blocked([0, 0], [0.9 * half, 1.1 * half]).tolist() == [True, False]
    touching = ObstacleField(Problem((0, 3), (1, 3), (Disk((0, 0), 1), Disk((2, 0), 1))))
    assert len(touching.blocked_arcs(0)[0]) == 0
    assert not touching.boundary_blocked([0], [0.0])[0]


def test_a_circle_of_many_blocked_arcs_answers_like_its_points():
    # Twelve disks round a central one each cover an arc of it.
    ring = [Disk((1.6 * math.cos(a), 1.6 * math.sin(a)), 0.65) for a in np.arange(12) * math.pi / 6]
    field = ObstacleField(Problem((0, 5), (0, -5), (Disk((0, 0), 1), *ring)))
    assert len(field.blocked_arcs(0)[0]) == 12
    angles = np.linspace(-math.pi, math.pi, 361)
    expected = [field.point_blocked(0, float(a)) for a in angles]
    assert 0 < sum(expected) < len(angles)
    assert field.boundary_blocked(np.zeros(len(angles), dtype=int), angles).tolist() == expected


def test_the_blocker_of_an_arc_is_the_disk_it_enters_most_deeply_but_the_one_it_lands_on():
    # A half turn of radius 1 from (1, 0) to (-1, 0), landing on disk 2 after passing
    # through disk 1's centre and grazing into disk 0.
    disks = (
        Disk((0.8, 0.8), 0.2),  # the arc passes 0.13 from its centre: 0.07 deep
        Disk((0.0, 1.0), 0.3),  # through its centre: 0.3 deep
        Disk((-1.0, 0.0), 0.5),  # its centre is the arc's end: 0.5 deep, but landed on
    )
    field = ObstacleField(Problem((0, -3), (0, 3), disks))
    centre, radius = field.frame.to_frame([0, 0]), 1 / field.frame.scale
    arc = Arc(tuple(centre), radius, 0.0, math.pi)
    assert not field.arc_clear(arc)
    assert field.arc_blocker(arc, touching=2) == 1
    assert field.arc_blocker(arc, touching=1) == 2


def test_a_disk_wholly_beyond_a_wall_is_blocked_all_round_and_dead():
    field = ObstacleField(
        Problem((0, 0), (1, 1), (Disk((0, 4), 0.5), Disk((1, 0), 0.2)), 0.0, BOUNDS)
    )
    angles = np.linspace(-math.pi, math.pi, 12, endpoint=False) + 0.1
    assert field.boundary_blocked(np.zeros(len(angles), dtype=int), angles).all()
    assert field.alive.tolist() == [False, True]


def test_a_disk_touching_a_wall_pinches_there_and_blocks_none_of_its_circle():
    field = ObstacleField(Problem((-2, 0), (2, 0), (Disk((0, 1.5), 0.5),), 0.0, BOUNDS))
    touch = field.frame.to_frame([0, 2])
    assert np.hypot(*(field.pinches - touch).T).min() < 1e-12
    top = 0.5 * math.pi
    assert not field.boundary_blocked([0, 0, 0], [top - 0.5, top, top + 0.5]).any()


@pytest.mark.parametrize(("gap", "pinches"), [(2.9, 1), (3.1, 0)])
def test_a_disk_within_three_tolerances_of_a_wall_pinches_it(gap, pinches):
    # The bounds span the frame, 2.5 m to its half width: the tolerance is 5e-8 m.
    tol = 5e-8
    disk = Disk((3 - 0.5 - gap * tol, 0.5), 0.5)
    field = ObstacleField(Problem((-1, 0), (1, 0), (disk,), 0.0, BOUNDS))
    assert field.tol * field.frame.scale == pytest.approx(tol)
    assert len(field.pinches) == pinches


def test_a_walk_stops_at_the_crossing_of_an_overlapping_circle_to_the_bit():
    # Circles of radius 1, 1.5 apart, cross at (0.75, -sqrt(7) / 4) below: from the bottom
    # of the first, the walk counter-clockwise ends there, with no tolerance taken off.
    field = ObstacleField(Problem((0, -3), (0, 3), (Disk((0, 0), 1), Disk((1.5, 0), 1))))
    crossing = math.atan2(-math.sqrt(7) / 4, 0.75)
    assert field.free_sweep(0, -0.5 * math.pi, 1) == pytest.approx(
        crossing + 0.5 * math.pi, abs=1e-12
    )


def test_a_disk_touching_its_holder_from_inside_blocks_none_of_its_circle():
    field = ObstacleField(Problem((-2, 0), (2, 0.5), (Disk((0, 0), 1), Disk((0.5, 0), 0.5))))
    assert len(field.blocked_arcs(0)[0]) == 0
    for angle in (-1.0, 0.0, 1.0):
        assert field.free_sweep(0, angle, 1) == field.free_sweep(0, angle, -1) == 2 * math.pi


def test_every_pinch_blocks_the_segment_through_it_whatever_their_order():
    # Three pairs of touching disks, pinching at points whose order in x is not their
    # order in y.
    points = [(0.0, 2.0), (1.0, 0.0), (2.0, 1.0)]
    disks = [Disk((x + dx, y), 0.25) for x, y in points for dx in (-0.25, 0.25)]
    field = ObstacleField(Problem((-1, -1), (3, 3), disks))
    for x, y in points:
        p, q = field.frame.to_frame([(x, y - 0.4), (x, y + 0.4)])
        assert not field.segment_clear(p, q)
        p, q = field.frame.to_frame([(x + 0.6, y - 0.4), (x + 0.6, y + 0.4)])
        assert field.segment_clear(p, q)


@pytest.mark.parametrize(("overlap", "pinches"), [(2.5, True), (3.5, False)])
def test_the_walk_table_marks_a_pinch_where_the_field_has_one(overlap, pinches):
    # Unit disks overlapping by `overlap` tolerances: within three they pinch.
    def field_of(gap):
        return ObstacleField(Problem((0, 3), (2, 3), (Disk((0, 0), 1), Disk((2 - gap, 0), 1))))

    nominal = field_of(0.0)
    field = field_of(overlap * nominal.tol * nominal.frame.scale)
    assert (len(field.pinches) > 0) is pinches
    arcs = BoundaryTable(field).arcs(0)
    assert [arc.pinch for arc in arcs] == [pinches]


def _segment_clear_by_brute_force(field, p, q):
    """`segment_clear` from its definition: the segment's distance to every disk and
    pinch, and its ends against the box."""
    if field.outside_box(p) or field.outside_box(q):
        return False
    reach = np.maximum(field.disks.radii - field.tol, 0.0)
    if (segment_distances(p, q, field.disks.centers) < reach).any():
        return False
    return not (segment_distances(p, q, field.pinches) < PINCH_TOL).any()


@pytest.mark.parametrize("count", [60, 700])
def test_a_segment_is_clear_as_its_distances_to_every_disk_and_pinch_say(count):
    # 60 disks and their pinches are tested all at once; 700 only near the segment.
    rng = np.random.default_rng(count)
    centers = rng.uniform(0, 10, (count, 2))
    radii = rng.uniform(0.05, 0.25, count)
    # Every other disk touches the one before it, so that the field has many pinches.
    step = rng.normal(size=(count // 2, 2))
    step /= np.hypot(*step.T)[:, None]
    centers[1::2] = centers[::2] + step * (radii[::2] + radii[1::2])[:, None]
    disks = [Disk(tuple(c), float(r)) for c, r in zip(centers, radii, strict=True)]
    field = ObstacleField(Problem((-1, -1), (11, 11), disks, 0.0, (-1, -1, 11, 11)))
    assert (len(field._blockers) >= ALL_BLOCKERS_BELOW) == (count == 700)
    assert len(field.pinches) >= count // 4
    # Segments of every length, and some along the common tangent at a pinch, ending short
    # of it by half or twice PINCH_TOL: only the pinch decides those.
    ends = field.frame.to_frame(rng.uniform(-1.5, 11.5, (400, 2)))
    starts = ends + rng.normal(size=(400, 2)) * rng.choice([0.01, 0.1, 1.0], (400, 1))
    pinches = field.pinches[:100]
    rel = field.disks.centers[None, :, :] - pinches[:, None, :]
    nearest = field.disks.centers[np.argmin(np.hypot(rel[..., 0], rel[..., 1]), axis=1)]
    along = (pinches - nearest)[:, ::-1] * (1, -1)
    along /= np.hypot(*along.T)[:, None]
    short = rng.choice([0.5, 2.0], (len(pinches), 1)) * PINCH_TOL
    ends = np.concatenate([ends, pinches - short * along])
    starts = np.concatenate([starts, pinches - (short + 0.05) * along])
    # And segments that pass a disk just inside or just outside its reach.
    grazed = rng.choice(count, 50, replace=False)
    reach = field.disks.radii[grazed] - field.tol
    across = rng.normal(size=(50, 2))
    across /= np.hypot(*across.T)[:, None]
    closest = (
        field.disks.centers[grazed]
        + across * (reach * (1.0 + rng.choice([-1e-4, 1e-4], 50)))[:, None]
    )
    along = across[:, ::-1] * (1, -1) * rng.uniform(0.01, 0.2, (50, 1))
    starts = np.concatenate([starts, closest - along])
    ends = np.concatenate([ends, closest + along])
    verdicts = [field.segment_clear(p, q) for p, q in zip(starts, ends, strict=True)]
    expected = [
        _segment_clear_by_brute_force(field, p, q) for p, q in zip(starts, ends, strict=True)
    ]
    assert verdicts == expected
    assert 0.1 < np.mean(verdicts) < 0.9
    if field.tests_all_blockers:
        assert field.segments_clear(starts, ends).tolist() == expected
    else:
        with pytest.raises(ValueError, match="test all blockers"):
            field.segments_clear(starts, ends)


def test_blocked_directions_of_many_circles_at_once_are_each_circles_own():
    # A chain of overlapping disks (each blocks arcs of its neighbours) and the point -1,
    # asked for in any order and more than once.
    disks = [Disk((0.8 * k, 0.1 * (k % 2)), 0.5) for k in range(6)]
    field = ObstacleField(Problem((-2, 2), (6, 2), disks))
    rng = np.random.default_rng(3)
    circles = rng.choice([-1, 0, 1, 2, 3, 4, 5], 300)
    angles = rng.uniform(-math.pi, math.pi, 300)
    blocked = field.directions_blocked(circles, np.cos(angles), np.sin(angles))
    expected = [c >= 0 and field.point_blocked(c, a) for c, a in zip(circles, angles, strict=True)]
    assert blocked.tolist() == expected
    assert 0.2 < np.mean(expected) < 0.8
    assert not blocked[circles == -1].any()
