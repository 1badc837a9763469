"""Closed-form checks of the helpers behind `exact`'s sight pruning and heuristic: the
shadows disks cast on the directions leaving a circle, the directions left open, the
sampled cover count, arcs meeting gaps, and the disks the heuristic goes around."""

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from planner import Disk, Problem, exact
from planner.obstacles import ObstacleField

TAU = 2 * math.pi
SAMPLES = exact.COVER_SAMPLES


def covered(theta, begin, width) -> bool:
    """Whether direction `theta` lies in one of the intervals [begin, begin + width)."""
    return bool(np.any((theta - np.asarray(begin)) % TAU < np.asarray(width)))


def test_the_shadow_of_a_disk_seen_from_a_point_is_centred_on_its_direction():
    # A disk of radius 1 at distance 2 in direction 2.5 rad hides 2 asin(1/2) = pi/3 of
    # the directions around it; a disk centred on the point hides none.
    origin = np.array([1.0, -3.0])
    centers = origin + np.array([[2 * math.cos(2.5), 2 * math.sin(2.5)], [0.0, 0.0]])
    with np.errstate(all="raise"):
        begin, width = exact._shadows(origin, 0.0, 1, centers, np.array([1.0, 0.5]))
    assert width.tolist() == pytest.approx([math.pi / 3, 0.0], abs=1e-15)
    assert begin[0] == pytest.approx(2.5 - math.pi / 6, abs=1e-15)


@pytest.mark.parametrize("side", [1, -1])
def test_the_shadow_of_a_disk_around_the_point_is_the_half_turn_facing_it(side):
    # From inside a disk every line passes within its radius: the rays that enter it are
    # those with its centre ahead, a half turn centred on the centre's direction.
    begin, width = exact._shadows(np.zeros(2), 0.0, side, np.array([[0.0, -0.5]]), np.array([2.0]))
    assert width.tolist() == [math.pi]
    assert begin[0] == pytest.approx(math.pi, abs=1e-15)  # -pi/2 less a quarter turn


@pytest.mark.parametrize("side", [1, -1])
def test_a_disk_inside_the_circle_casts_no_shadow(side):
    # Every tangent line of the circle of radius 3 passes at least 3 - 1 - 1 = 1 from it.
    with np.errstate(all="raise"):
        _, width = exact._shadows(np.zeros(2), 3.0, side, np.array([[1.0, 0.0]]), np.array([1.0]))
    assert width.tolist() == [0.0]


def enters(center, radius, side, theta, disk_center, disk_radius) -> bool:
    """Whether the tangent ray leaving the circle in direction `theta` on `side` enters the
    disk: its line passes within the radius, with the disk's centre ahead."""
    u = np.array([math.cos(theta), math.sin(theta)])
    n = np.array([-u[1], u[0]])
    w = np.subtract(disk_center, np.asarray(center) - side * radius * n)
    return abs(w @ n) < disk_radius and w @ u > 0


point = st.tuples(st.floats(-3, 3), st.floats(-3, 3))


@given(
    point,
    st.floats(0.0, 1.0),
    st.sampled_from([1, -1]),
    point,
    st.floats(0.05, 1.0),
    st.floats(0, TAU),
)
def test_a_direction_is_in_a_shadow_when_its_ray_enters_the_disk(
    center, radius, side, disk_center, disk_radius, theta
):
    assume(math.dist(center, disk_center) > radius + disk_radius + 1e-3)
    (begin,), (width,) = exact._shadows(
        np.array(center), radius, side, np.array([disk_center]), np.array([disk_radius])
    )
    # Away from the interval's edges, where round-off decides.
    assume(min((theta - begin) % TAU, (begin - theta) % TAU) > 1e-9)
    assume(min((theta - begin - width) % TAU, (begin + width - theta) % TAU) > 1e-9)
    assert covered(theta, begin, width) == enters(
        center, radius, side, theta, disk_center, disk_radius
    )


def in_gaps(theta, starts, ends) -> bool:
    return bool(np.any((theta - starts) % TAU <= ends - starts))


interval = st.tuples(st.floats(-TAU, 2 * TAU), st.floats(0.0, 4.0))


@given(st.lists(interval, max_size=6), st.floats(0, TAU))
def test_open_directions_are_those_no_interval_covers(intervals, theta):
    begin = np.array([b for b, _ in intervals], dtype=float)
    width = np.array([w for _, w in intervals], dtype=float)
    edges = np.concatenate([begin, begin + width])
    assume(np.all(np.abs((theta - edges + math.pi) % TAU - math.pi) > 1e-9))
    starts, ends = exact._open_directions(begin, width)
    # A gap is at most the whole turn and the 1e-12 slack before it (up to round-off).
    assert np.all(starts < ends) and np.all(ends - starts <= TAU + 2e-12)
    assert in_gaps(theta, starts, ends) == (not covered(theta, begin, width))


def test_open_directions_of_no_interval_are_the_whole_turn():
    for begin, width in ((np.empty(0), np.empty(0)), (np.array([1.0]), np.array([0.0]))):
        starts, ends = exact._open_directions(begin, width)
        assert starts.tolist() == [0.0] and ends.tolist() == [TAU]


def test_open_directions_count_a_gap_of_zero_width_and_leave_out_empty_intervals():
    # [0.5, 1) and [1, 2) leave the direction 1 open (a ray along it grazes both disks) and
    # the rest of the turn from 2; an interval of width 0 inside the wide gap changes
    # nothing. The start of each gap is moved back by the 1e-12 slack that lets a zero
    # width through.
    starts, ends = exact._open_directions(np.array([0.5, 1.0, 4.0]), np.array([0.5, 1.0, 0.0]))
    assert ends.tolist() == [1.0, 0.5 + TAU]
    assert starts.tolist() == pytest.approx([1.0, 2.0], abs=2e-12)
    assert (starts < [1.0, 2.0]).all()
    # Overlapping by the slack closes the gap; by one float less, it does not.
    overlapped = 1.0 - 1e-12
    for second, gaps in ((overlapped, 1), (math.nextafter(overlapped, 2.0), 2)):
        starts, _ = exact._open_directions(np.array([0.5, second]), np.array([0.5, 1.0]))
        assert len(starts) == gaps


@given(st.lists(st.tuples(st.floats(0, TAU, exclude_max=True), st.floats(0, 8)), max_size=5))
def test_samples_inside_are_the_directions_each_interval_covers(intervals):
    begin = np.array([b for b, _ in intervals], dtype=float)
    width = np.array([w for _, w in intervals], dtype=float)
    for b, w in intervals:
        assume(np.all(np.abs((SAMPLES - b + math.pi) % TAU - math.pi) > 1e-9))
        assume(np.all(np.abs((SAMPLES - b - w + math.pi) % TAU - math.pi) > 1e-9))
    inside = exact._samples_inside(begin, width)
    expected = [[covered(s, b, w) for s in SAMPLES] for b, w in intervals]
    assert inside.reshape(len(intervals), len(SAMPLES)).tolist() == expected


def test_samples_inside_an_interval_include_its_start_and_not_its_end():
    # [sample 3, sample 5) holds samples 3 and 4, exactly; a width past a full turn all.
    inside = exact._samples_inside(
        np.array([SAMPLES[3], SAMPLES[3]]), np.array([SAMPLES[5] - SAMPLES[3], 7.0])
    )
    assert np.flatnonzero(inside[0]).tolist() == [3, 4]
    assert inside[1].all()


def test_samples_inside_an_interval_that_wraps_past_a_full_turn():
    # From sample 62 round to sample 1, written from begin in [0, 2 pi): 62, 63, 0, 1.
    begin = SAMPLES[62]
    inside = exact._samples_inside(np.array([begin]), np.array([SAMPLES[2] + TAU - begin - 1e-9]))
    assert np.flatnonzero(inside[0]).tolist() == [0, 1, 62, 63]
    # From sample 33 to the full turn, which is sample 0 and is left out (exact in binary).
    inside = exact._samples_inside(np.array([SAMPLES[33]]), np.array([TAU - SAMPLES[33]]))
    assert np.flatnonzero(inside[0]).tolist() == list(range(33, 64))


def quarters(offset=0.0):
    """Four intervals of a little more than a quarter turn each, covering the turn."""
    return np.arange(4) * 0.5 * math.pi + offset, np.full(4, 0.5 * math.pi + 0.01)


NONE_BLOCKED = (np.empty(0), np.empty(0))


def test_covering_count_is_the_prefix_that_covers_every_sample():
    begin, width = quarters()
    assert exact._covering_count(begin, width, NONE_BLOCKED) == 4
    # Blocked directions need no cover: [pi, 2 pi) written a turn down.
    blocked = (np.array([math.pi - TAU]), np.array([math.pi]))
    assert exact._covering_count(begin, width, blocked) == 2
    assert exact._covering_count(begin, width, (np.array([math.pi]), np.array([math.pi]))) == 2
    # Blocking [0, pi) instead leaves [pi, 2 pi) to the last two: a prefix of all four.
    assert exact._covering_count(begin, width, (np.array([0.0]), np.array([math.pi]))) == 4
    # The first interval to cover a sample counts, not a later one covering it again.
    wide = (np.concatenate([begin, [0.0]]), np.concatenate([width, [TAU]]))
    assert exact._covering_count(*wide, NONE_BLOCKED) == 4
    # Blocked everywhere: none needed; a sample left uncovered: all of them.
    assert exact._covering_count(begin, width, (np.array([0.0]), np.array([TAU]))) == 0
    assert exact._covering_count(begin[:3], width[:3], NONE_BLOCKED) == 3
    assert exact._covering_count(begin[1:], width[1:], blocked) == 3


@pytest.mark.parametrize("turns", [-2, -1, 0, 1, 2])
def test_directions_meet_a_gap_at_every_turn_offset(turns):
    # The gap [1, 1.5] against ranges phi ± width, each written `turns` turns away.
    gaps = (np.array([1.0, 4.0]), np.array([1.5, 4.25]))
    phi = np.array([0.5, 0.45, 1.25, 2.0, 1.75, 3.0, 4.125]) + turns * TAU
    width = np.array([0.5 + 1e-9, 0.5, 1.0, 0.5 + 1e-9, 0.2, 0.1, 0.5])
    # reaching just into it, short of it, around it, just back into it, past it,
    # between the gaps, around the second one
    expected = [True, False, True, True, False, False, True]
    assert exact._in_gaps(phi, width, gaps).tolist() == expected


def test_a_range_that_touches_a_gap_meets_it():
    # Exact in binary: the range [0, 1] ends where the gap [1, 1.5] starts, and the range
    # [1.5, 2.5] starts where it ends.
    gaps = (np.array([1.0]), np.array([1.5]))
    touching = exact._in_gaps(np.array([0.5, 2.0]), np.array([0.5, 0.5]), gaps)
    assert touching.tolist() == [True, True]


def stand_in(radii, alive=None):
    """What `_large_disks` reads of an obstacle field: the radii and which disks are live."""
    radii = np.asarray(radii, dtype=float)
    alive = np.ones(len(radii), dtype=bool) if alive is None else np.asarray(alive)
    return SimpleNamespace(disks=SimpleNamespace(radii=radii), alive=alive)


def test_large_disks_are_those_eight_times_the_median_or_more():
    # Median 1: a radius of 8 is on the limit, one float less is not.
    assert exact._large_disks(stand_in([1.0, 1.0, 8.0])).tolist() == [2]
    assert exact._large_disks(stand_in([1.0, 1.0, math.nextafter(8.0, 0.0)])).tolist() == []
    # The eight largest, largest first; a dead one is left out.
    radii = [1.0] * 11 + [20.0 + k for k in range(10)]
    assert exact._large_disks(stand_in(radii)).tolist() == list(range(20, 12, -1))
    alive = np.ones(len(radii), dtype=bool)
    alive[20] = False
    assert exact._large_disks(stand_in(radii, alive)).tolist() == list(range(19, 11, -1))
    assert exact._large_disks(stand_in([2.0, 2.0, 2.0, 16.0, 15.99])).tolist() == [3]
    # One disk is its own median, whatever its size; no disk has none (and no warning of
    # the median of nothing).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert exact._large_disks(stand_in([5.0])).tolist() == []
        assert exact._large_disks(stand_in([])).tolist() == []


def test_a_large_disk_inside_a_larger_one_is_not_planned_around():
    # Of a field's disks, one covered by another is not live.
    small = tuple(Disk((float(x), 30.0), 0.5) for x in range(-3, 4))
    giant, inner = Disk((0.0, 0.0), 10.0), Disk((1.0, 1.0), 6.0)
    field = ObstacleField(Problem((-20.0, 0.0), (20.0, 0.0), (giant, inner, *small)))
    assert exact._large_disks(field).tolist() == [0]


# ---- the circles the nearest disks hide -------------------------------------------------

SLACK = exact.HIDDEN_SLACK


def test_the_cover_of_one_shadow_is_its_distance_inside_it_narrowed_by_the_slack():
    with np.errstate(all="raise"):
        starts, cover = exact._nearest_cover(np.array([1.0]), np.array([0.5]), np.array([2.0]))
    # Round-off of 1e-16 is far below the slack of 1e-9 the cells are narrowed by.
    assert starts.tolist() == pytest.approx([0.0, 1.0 + SLACK, 1.5 - SLACK], abs=1e-15)
    assert cover.tolist() == [math.inf, 2.0, math.inf]


def test_the_cover_where_two_shadows_overlap_is_the_nearer_disk():
    begin, width, dist = np.array([1.0, 1.2]), np.array([0.5, 0.5]), np.array([1.0, 3.0])
    starts, cover = exact._nearest_cover(begin, width, dist)
    expected = [0.0, 1.0 + SLACK, 1.2 + SLACK, 1.5 - SLACK, 1.7 - SLACK]
    assert starts.tolist() == pytest.approx(expected, abs=1e-15)
    assert cover.tolist() == [math.inf, 1.0, 1.0, 3.0, math.inf]


def test_the_cover_of_a_shadow_past_a_full_turn_wraps_round_to_zero():
    starts, cover = exact._nearest_cover(np.array([6.0]), np.array([0.6]), np.array([2.0]))
    assert starts.tolist() == pytest.approx([0.0, 6.6 - SLACK - TAU, 6.0 + SLACK], abs=1e-15)
    assert cover.tolist() == [2.0, math.inf, 2.0]


def test_the_cover_of_a_shadow_a_little_wider_than_both_slacks_is_what_is_left_of_it():
    starts, cover = exact._nearest_cover(np.array([1.0]), np.array([2.5 * SLACK]), np.array([2.0]))
    assert starts.tolist() == pytest.approx([0.0, 1.0 + SLACK, 1.0 + 1.5 * SLACK], abs=1e-15)
    assert cover.tolist() == [math.inf, 2.0, math.inf]


def test_shadows_no_wider_than_the_slack_cover_nothing():
    starts, cover = exact._nearest_cover(np.array([1.0, 2.0]), np.array([0.0, 2 * SLACK]),
                                         np.array([1.0, 2.0]))  # fmt: skip
    assert starts.tolist() == [0.0] and cover.tolist() == [math.inf]


ONE_SHADOW = exact._nearest_cover(np.array([1.0]), np.array([0.5]), np.array([2.0]))


@pytest.mark.parametrize(
    ("phi", "half_width", "reach", "hidden"),
    [
        (1.25, 0.1, 2.5, True),  # the whole cone in the shadow, the disk nearer
        (1.25, 0.1, 2.0, False),  # the disk as far as the shortest tangent: not before it
        (1.45, 0.1, 9.0, False),  # the cone runs past the shadow's end
        (1.0, 0.0, 9.0, False),  # the one direction on the shadow's edge, within the slack
        # The cone from 1.5 slacks past the shadow's start: within it once widened by one.
        (1.2, 0.2 - 1.5 * SLACK, 9.0, False),
        (1.2, 0.2 - 2.5 * SLACK, 9.0, True),
        (1.4, 0.1 - 1.5 * SLACK, 9.0, False),  # the same at the shadow's end
        (1.4, 0.1 - 2.5 * SLACK, 9.0, True),
        (1.25 + TAU, 0.1, 2.5, True),  # directions written a turn off
        (1.25 - TAU, 0.1, 2.5, True),
    ],
)
def test_a_target_is_hidden_when_its_whole_cone_lies_in_nearer_shadows(
    phi, half_width, reach, hidden
):
    result = exact._hidden(ONE_SHADOW, np.array([phi]), np.array([half_width]), np.array([reach]))
    assert result.tolist() == [hidden]


def test_a_cone_across_zero_is_hidden_by_a_shadow_across_zero():
    cells = exact._nearest_cover(np.array([6.0]), np.array([0.6]), np.array([2.0]))
    phi, half_width = np.array([0.05, 0.05, 0.3]), np.array([0.1, 0.1, 0.1])
    reach = np.array([2.5, 1.5, 2.5])
    # Only the first: the second's disk is beyond its shortest tangent, the third's cone
    # runs past the shadow's end at 0.317 rad.
    assert exact._hidden(cells, phi, half_width, reach).tolist() == [True, False, False]


def test_nothing_is_hidden_where_no_disk_casts_a_shadow():
    cells = exact._nearest_cover(np.empty(0), np.empty(0), np.empty(0))
    phi = np.array([0.0, 3.0, 6.2])
    assert not exact._hidden(cells, phi, np.full(3, 0.1), np.full(3, 1e9)).any()


@pytest.mark.parametrize(
    ("reach", "distance", "half_width"),
    [
        (1.0, 2.0, math.pi / 6),
        (0.0, 2.0, 0.0),
        (1.0 - 1e-6, 1.0, math.asin(1.0 - 1e-6)),  # the last ratio asin is trusted with
        (1.0 - 1e-7, 1.0, math.pi / 2),  # beyond it, round-off: a half turn's half
        (1.0, 1.0, math.pi / 2),  # touching
        (3.0, 1.0, math.pi / 2),  # overlapping
        (1.0, 0.0, math.pi / 2),  # concentric
    ],
)
def test_a_tangent_leaves_within_asin_of_the_radii_over_the_distance(reach, distance, half_width):
    with np.errstate(all="raise"):
        result = exact._cone_half_widths(np.array([reach]), np.array([distance]))
    assert result.tolist() == pytest.approx([half_width], abs=1e-15)
