"""Disk perception pinned: scan points and clusters at the jump's edge, circle fits of exact
and offset points, turned and moved, the map's merging at a radius's edge, and matching."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.core.perception import (
    DetectorSpec,
    DiskMap,
    cluster_scan,
    detect_disks,
    fit_circle,
    match_disks,
    scan_points,
)
from sim.core.sensors import cast_exact


def test_scan_points_are_the_hits_seen_from_the_origin():
    ranges = np.array([2.0, np.inf, 0.5, 1.0])
    angles = np.array([-0.5, 0.0, 0.25, 1.0])
    points, beams = scan_points(ranges, angles, (1.0, -1.0, 0.5))
    assert beams.tolist() == [0, 2, 3]
    want = [[1.0 + r * math.cos(0.5 + a), -1.0 + r * math.sin(0.5 + a)]
            for r, a in ((2.0, -0.5), (0.5, 0.25), (1.0, 1.0))]  # fmt: skip
    np.testing.assert_allclose(points, want, rtol=1e-12)


def test_a_cluster_breaks_beyond_the_jump_and_at_a_missed_beam():
    jump = 0.25
    ranges = np.array([1.0, 1.25, 1.5 + 1e-9, np.inf, 2.0, 1.75, np.inf, np.inf, 3.0])
    assert [c.tolist() for c in cluster_scan(ranges, jump)] == [[0, 1], [2], [4, 5], [8]]
    assert cluster_scan(np.full(4, np.inf), jump) == []
    assert [c.tolist() for c in cluster_scan(np.array([5.0]), jump)] == [[0]]


@pytest.mark.parametrize("turn", [0.0, 1.0, 2.5])
@pytest.mark.parametrize("shift", [(0.0, 0.0), (3.0, -4.0)])
def test_a_circle_fit_of_points_on_a_circle_is_that_circle(turn, shift):
    t = turn + np.linspace(0.0, 1.5, 7)
    centre = np.array([0.5, 0.25]) + shift
    points = centre + 0.75 * np.column_stack([np.cos(t), np.sin(t)])
    (cx, cy), radius, rms = fit_circle(points)
    assert (cx, cy, radius) == pytest.approx((*centre, 0.75), abs=1e-9)
    assert rms == pytest.approx(0.0, abs=1e-9)


def test_the_rms_is_the_points_distance_from_the_fitted_circle():
    # Points alternately 0.01 m outside and inside a circle of radius 1, evenly round it:
    # the fit is that circle, and each point is 0.01 m off it.
    t = np.linspace(0.0, 2 * math.pi, 16, endpoint=False)
    r = 1.0 + 0.01 * (-1.0) ** np.arange(16)
    (cx, cy), radius, rms = fit_circle(np.column_stack([2 + r * np.cos(t), r * np.sin(t)]))
    assert (cx, cy) == pytest.approx((2.0, 0.0), abs=1e-12)
    assert radius == pytest.approx(math.sqrt(1 + 0.01**2), rel=1e-9)
    assert rms == pytest.approx(0.01, rel=1e-3)


def test_a_circle_fit_needs_three_points_not_in_a_line():
    with pytest.raises(ValueError, match="at least 3 points, got 2"):
        fit_circle([[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="collinear"):
        fit_circle([[0, 0], [1, 1], [2, 2], [3, 3]])


@pytest.mark.parametrize(
    ("field", "value"),
    [("jump", 0.0), ("min_radius", -1.0), ("fit_tolerance", math.inf), ("corner_angle", 0.0),
     ("corner_baseline", math.nan), ("max_radius", 0.04), ("min_points", 2),
     ("min_points", 3.0), ("min_points", True)],
)  # fmt: skip
def test_a_detector_of_bad_settings_is_refused(field, value):
    with pytest.raises(ValueError, match=f"^{field}: must be"):
        DetectorSpec(**{field: value})


def test_a_detector_at_its_edges_is_accepted():
    assert DetectorSpec(min_radius=0.2, max_radius=0.2, min_points=3).max_radius == 0.2


@pytest.mark.parametrize("heading", [0.0, 1.2, -2.0])
def test_a_disk_is_found_where_it_is_whichever_way_the_scan_faces(heading):
    angles = np.linspace(-0.6, 0.6, 241)
    bearing = heading + 0.1
    centre = np.array([1.0, 2.0]) + 2.5 * np.array([math.cos(bearing), math.sin(bearing)])
    origin = (1.0, 2.0, heading)
    ranges = cast_exact(origin[:2], heading + angles, centre[None], np.array([0.4]), None, 30)
    (found,) = detect_disks(ranges, angles, origin)
    assert found[:3] == pytest.approx((*centre, 0.4), abs=1e-6)
    assert found[3] == np.isfinite(ranges).sum()


def test_a_lone_beam_is_a_disk_of_the_least_radius_behind_it():
    ranges = np.array([np.inf, 2.0, np.inf])
    angles = np.array([-0.1, 0.0, 0.1])
    found = detect_disks(ranges, angles, (0.0, 0.0, math.pi / 2))
    assert found.tolist() == [pytest.approx([0.0, 2.05, 0.05, 1.0], abs=1e-12)]
    wide = detect_disks(ranges, angles, (0.0, 0.0, 0.0), DetectorSpec(min_radius=0.125))
    assert wide.tolist() == [pytest.approx([2.125, 0.0, 0.125, 1.0], abs=1e-12)]
    assert detect_disks(np.full(3, np.inf), angles, (0.0, 0.0, 0.0)).shape == (0, 4)


@pytest.mark.parametrize(("gap", "same"), [(0.2 - 1e-9, True), (0.2 + 1e-9, False)])
def test_a_sighting_is_a_mapped_disk_within_either_radius(gap, same):
    seen = DiskMap()
    seen.add(np.array([[1.0, 1.0, 0.2, 10]]), 0.0)
    added = seen.add(np.array([[1.0 + gap, 1.0, 0.1, 10]]), 0.5)
    assert added.tolist() == ([] if same else [1])
    assert len(seen) == (1 if same else 2)
    if same:
        # Weighted by the points: equal weights, the mean.
        assert seen.disks.tolist() == [pytest.approx([1.0 + gap / 2, 1.0, 0.15])]
    else:
        assert seen.first_seen.tolist() == [0.0, 0.5]
    # The other way round: the larger radius is the sighting's.
    other = DiskMap()
    other.add(np.array([[1.0, 1.0, 0.1, 10]]), 0.0)
    assert len(other.add(np.array([[1.0 - gap, 1.0, 0.2, 10]]), 0.5)) == (0 if same else 1)


def test_glimpses_give_way_to_the_first_fit_and_then_add_nothing():
    seen = DiskMap(fitted_points=4)
    seen.add(np.array([[1.0, 0.0, 0.05, 2]]), 0.0)
    seen.add(np.array([[1.02, 0.0, 0.05, 1]]), 0.1)  # a glimpse averaged with a glimpse
    assert seen.disks.tolist() == [pytest.approx([1.0 + 0.02 / 3, 0.0, 0.05])]
    assert seen.fitted.tolist() == [False]
    seen.add(np.array([[1.05, 0.0, 0.1, 4]]), 0.2)  # the first fit replaces them
    assert seen.disks.tolist() == [pytest.approx([1.05, 0.0, 0.1])]
    assert seen.fitted.tolist() == [True]
    seen.add(np.array([[1.0, 0.0, 0.05, 3]]), 0.3)  # a glimpse of a fitted disk: nothing
    assert seen.disks.tolist() == [pytest.approx([1.05, 0.0, 0.1])]
    seen.add(np.array([[1.15, 0.0, 0.2, 12]]), 0.4)  # a fit: weighted 4 to 12
    assert seen.disks.tolist() == [pytest.approx([1.125, 0.0, 0.175])]
    assert seen.first_seen.tolist() == [0.0]


@pytest.mark.parametrize(
    ("offset", "matched"), [(0.05 - 1e-9, True), (0.05, True), (0.05 + 1e-9, False)]
)
def test_a_found_disk_matches_a_true_one_within_the_tolerance(offset, matched):
    truth = np.array([[0.0, 0.0, 0.1], [3.0, 4.0, 0.1]])
    found = np.array([[3.0 - offset * 0.6, 4.0 - offset * 0.8]])
    of_found, of_truth = match_disks(found, truth, 0.05)
    assert of_found.tolist() == ([1] if matched else [-1])
    assert of_truth.tolist() == ([-1, 0] if matched else [-1, -1])
    per_disk = match_disks(found, truth, [1.0, offset + 1e-9])
    assert per_disk[0].tolist() == [1]


def _scene(shift):
    """A scan from `shift` of two disks and the inside of a wider circle, all moved by it."""
    angles = np.linspace(-1.2, 1.2, 481)
    sensor = np.asarray(shift, dtype=float)
    centers = np.array([[2.0, 0.5], [1.5, -1.0]]) + sensor
    radii = np.array([0.3, 0.2])
    ranges = cast_exact(tuple(sensor), 0.3 + angles, centers, radii, None, 30)
    # The concave inner face of a circle of radius 0.85 about a point beside the sensor.
    inner = sensor + np.array([-0.2, 0.6])
    for k in np.flatnonzero(~np.isfinite(ranges)):
        u = np.array([math.cos(0.3 + angles[k]), math.sin(0.3 + angles[k])])
        w = sensor - inner
        b = u @ w
        ranges[k] = -b + math.sqrt(b * b - (w @ w - 0.85**2))
    return ranges, angles, (float(sensor[0]), float(sensor[1]), 0.3)


@pytest.mark.parametrize("shift", [(0.0, 0.0), (0.0, 10.0), (-7.0, 3.0), (25.0, -40.0)])
def test_the_disks_found_move_with_the_scan(shift):
    found = detect_disks(*_scene(shift))
    # Both disks are found where they are, wherever the scan is taken from.
    for centre, radius in (((2.0, 0.5), 0.3), ((1.5, -1.0), 0.2)):
        near = [row for row in found if np.hypot(*(row[:2] - shift - centre)) < 1e-6]
        assert len(near) == 1 and near[0][2] == pytest.approx(radius, abs=1e-6)
    # The concave face seen from inside is never taken for its own circle.
    concave = np.hypot(found[:, 0] - shift[0] + 0.2, found[:, 1] - shift[1] - 0.6)
    assert (concave > 0.5).all()


def _ray_to(centre, radius, angle):
    """Range from the origin along `angle` to the near face of a circle, by the quadratic."""
    u = np.array([math.cos(angle), math.sin(angle)])
    w = -np.asarray(centre, dtype=float)
    b = u @ w
    return -b - math.sqrt(b * b - (w @ w - radius * radius))


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_smooth_cluster_of_two_circles_is_split_where_they_meet(side):
    # A circle of radius 0.2 inside one of radius 1, touching it at (2, 0): their faces join
    # without a corner, so only the fit can tell them apart.
    small, large = (2.2, 0.0), (3.0, 0.0)
    angles = np.linspace(-0.08, 0.3, 120)[:: int(side)] * side
    ranges = np.array([_ray_to(small, 0.2, a) if side * a < 0 else _ray_to(large, 1.0, a)
                       for a in angles])  # fmt: skip
    order = np.argsort(angles)
    found = detect_disks(ranges[order], angles[order], (0.0, 0.0, 0.0))
    rows = sorted(found.tolist(), key=lambda row: row[2])
    on_small = int((side * angles < 0).sum())
    assert rows == [pytest.approx([2.2, 0.0, 0.2, on_small], abs=1e-6),
                    pytest.approx([3.0, 0.0, 1.0, len(angles) - on_small], abs=1e-6)]  # fmt: skip


def _arc_scan(count, half_width, noise):
    """`count` beams over ±`half_width` [rad] at a disk of radius 0.3 centred 2 m ahead, each
    range moved alternately out and in by `noise` [m]."""
    angles = np.linspace(-half_width, half_width, count)
    ranges = np.array([_ray_to((2.0, 0.0), 0.3, a) for a in angles])
    return ranges + noise * (-1.0) ** np.arange(count), angles


def test_points_off_any_circle_by_more_than_the_tolerance_are_not_one_disk():
    # 6 mm off, one and a half times the fit tolerance of 4 mm.
    ranges, angles = _arc_scan(8, 0.12, 0.006)
    found = detect_disks(ranges, angles, (0.0, 0.0, 0.0))
    assert (found[:, 3] < 8).all()
    # 1 mm off: one disk, the one they lie on.
    ranges, angles = _arc_scan(8, 0.12, 0.001)
    (found,) = detect_disks(ranges, angles, (0.0, 0.0, 0.0))
    assert found[3] == 8 and np.hypot(*(found[:2] - (2.0, 0.0))) < 0.05


def test_a_few_points_no_circle_fits_are_a_disk_of_their_fitted_radius_behind_them():
    # Six beams at a disk of radius 0.3, bent by up to 4 cm: no circle within the tolerance,
    # too few to split; the fitted circle faces the sensor and is kept behind the nearest.
    angles = np.linspace(-0.1, 0.1, 6)
    ranges = np.array([_ray_to((2.0, 0.0), 0.3, a) for a in angles])
    ranges += 0.04 * np.linspace(-1.0, 1.0, 6) ** 3
    points = np.column_stack([ranges * np.cos(angles), ranges * np.sin(angles)])
    assert fit_circle(points)[2] > DetectorSpec().fit_tolerance
    (found,) = detect_disks(ranges, angles, (0.0, 0.0, 0.0))
    x, y, radius, count = found
    assert count == 6 and radius == pytest.approx(0.3, abs=0.01)
    assert math.hypot(x, y) == pytest.approx(ranges.min() + radius)
    assert abs(math.atan2(y, x)) < 0.05


def test_a_straight_wall_is_small_disks_behind_it():
    # A wall 2 m ahead: collinear points no circle fits, halved until they are few.
    angles = np.linspace(-0.2, 0.2, 12)
    ranges = 2.0 / np.cos(angles)
    found = detect_disks(ranges, angles, (0.0, 0.0, 0.0))
    assert found[:, 3].sum() == 12 and len(found) >= 2
    assert (found[:, 0] > 2.0).all() and (found[:, 2] <= DetectorSpec().max_radius).all()


def test_the_two_circles_are_found_through_a_millimetre_of_smooth_noise():
    angles = np.linspace(-0.08, 0.3, 120)
    ranges = np.array([_ray_to((2.2, 0.0), 0.2, a) if a < 0 else _ray_to((3.0, 0.0), 1.0, a)
                       for a in angles])  # fmt: skip
    ranges += 0.001 * np.sin(np.arange(120) / 5)
    found = sorted(detect_disks(ranges, angles, (0.0, 0.0, 0.0)).tolist(), key=lambda r: r[2])
    assert len(found) == 2 and sum(row[3] for row in found) == 120
    assert found[0][:3] == pytest.approx([2.2, 0.0, 0.2], abs=0.01)
    assert found[1][:3] == pytest.approx([3.0, 0.0, 1.0], abs=0.01)


def _polyline(turn_at, turn, step=0.01, after=10):
    """Points `step` apart along +x for `turn_at` steps, then turning left by `turn`."""
    points = [(k * step, 0.0) for k in range(turn_at + 1)]
    corner = np.array(points[-1])
    direction = np.array([math.cos(turn), math.sin(turn)])
    points += [tuple(corner + k * step * direction) for k in range(1, after + 1)]
    return np.array(points)


@pytest.mark.parametrize("turn_at", [3, 6])
@pytest.mark.parametrize("turn", [0.8, math.pi / 2, 2.0])
def test_a_left_turn_beyond_the_angle_is_a_corner_at_its_point(turn_at, turn):
    from sim.core.perception import _concave_corners

    points = _polyline(turn_at, turn)
    # Measured 0.03 m back and ahead: the corner's point, turn_at * 0.01 from the start.
    assert _concave_corners(points, 0.5, 0.03).tolist() == [turn_at]
    # Turned and moved, the same; turning right, none.
    c, s = math.cos(1.1), math.sin(1.1)
    moved = points @ np.array([[c, s], [-s, c]]) + (3.0, -2.0)
    assert _concave_corners(moved, 0.5, 0.03).tolist() == [turn_at]
    assert _concave_corners(points * (1.0, -1.0), 0.5, 0.03).tolist() == []
    assert _concave_corners(points, turn + 0.05, 0.03).tolist() == []
