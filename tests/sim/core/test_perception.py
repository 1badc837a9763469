"""Disks from scans: the circle fit against closed forms, detection against known disks (a lone
disk exactly, touching BARN disks one by one, a noisy BARN world within the noise), the
radius clamp, and the map that merges repeated sightings."""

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

UST10 = np.linspace(-math.radians(135), math.radians(135), 720)


def _scan(disks, origin=(0.0, 0.0, 0.0), angles=UST10, noise=0.0, seed=0):
    disks = np.asarray(disks, dtype=float).reshape(-1, 3)
    x, y, heading = origin
    ranges = cast_exact((x, y), heading + angles, disks[:, :2], disks[:, 2], None, 30.0)
    if noise:
        ranges = ranges + np.random.default_rng(seed).normal(0.0, noise, len(ranges))
    return ranges


def test_three_points_give_their_circumcircle():
    # (0, 0), (2, 0) and (0, 2) lie on the circle about (1, 1) of radius sqrt(2).
    centre, radius, rms = fit_circle([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    assert centre == pytest.approx((1.0, 1.0), abs=1e-12)
    assert radius == pytest.approx(math.sqrt(2.0), abs=1e-12)
    assert rms == pytest.approx(0.0, abs=1e-12)


def test_collinear_points_fit_no_circle():
    with pytest.raises(ValueError, match="collinear"):
        fit_circle([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    with pytest.raises(ValueError, match="at least 3"):
        fit_circle([[0.0, 0.0], [1.0, 0.0]])


def test_a_lone_disk_seen_without_noise_is_found_exactly():
    # Every beam's point lies on the circle, so the algebraic fit is exact.
    ranges = _scan([[3.0, 1.0, 0.4]], origin=(0.5, -0.5, 0.3))
    found = detect_disks(ranges, UST10, (0.5, -0.5, 0.3))
    assert len(found) == 1
    x, y, radius, points = found[0]
    assert (x, y, radius) == pytest.approx((3.0, 1.0, 0.4), abs=1e-9)
    assert points == np.isfinite(ranges).sum()


def test_a_row_of_touching_disks_is_split_into_its_disks():
    # BARN's cylinders: 0.075 m, centres a diameter apart, so each touches the next. One
    # cluster of beams sees them all; it must come back as five disks.
    row = [[2.0, y, 0.075] for y in np.arange(-2, 3) * 0.15]
    ranges = _scan(row)
    assert len(cluster_scan(ranges, DetectorSpec().jump)) == 1
    found = detect_disks(ranges, UST10, (0.0, 0.0, 0.0))
    of_found, of_truth = match_disks(found, np.array(row), 0.005)
    assert (of_truth >= 0).all() and (of_found >= 0).all(), found
    np.testing.assert_allclose(found[:, 2], 0.075, atol=0.002)


def test_a_noisy_barn_scan_finds_the_disks_within_the_noise():
    # A field of touching and free cylinders seen through the UST-10's 1 mm noise.
    rng = np.random.default_rng(4)
    cells = rng.choice(np.arange(-10, 11), size=(60, 2), replace=True)
    centres = np.unique(cells, axis=0) * 0.15 + (3.0, 0.0)
    disks = np.column_stack([centres, np.full(len(centres), 0.075)])
    ranges = _scan(disks, noise=0.001, seed=1)
    found = detect_disks(ranges, UST10, (0.0, 0.0, 0.0))
    # Every sighting is of a true disk, one to one: its centre lies within a radius and a
    # centimetre (a disk glimpsed by one beam at its edge) of the true one.
    of_found, _ = match_disks(found, disks, 0.085)
    assert (of_found >= 0).all(), found[of_found < 0]
    # Those fitted (four points or more) are within the noise: millimetres.
    fitted = found[:, 3] >= DetectorSpec().min_points
    error = np.hypot(*(found[fitted, :2] - disks[of_found[fitted], :2]).T)
    assert fitted.sum() >= 0.6 * len(found)
    assert np.median(error) < 0.005 and error.max() < 0.03
    assert np.median(np.abs(found[fitted, 2] - 0.075)) < 0.003


def test_a_fitted_radius_is_clamped_to_the_stated_range():
    ranges = _scan([[8.0, 0.0, 5.0]])
    found = detect_disks(ranges, UST10, (0.0, 0.0, 0.0), DetectorSpec(max_radius=1.0))
    assert (found[:, 2] <= 1.0).all() and len(found) >= 1
    # A small disk fitted exactly keeps its centre; its radius is raised to the minimum.
    small = _scan([[1.0, 0.0, 0.012]])
    assert np.isfinite(small).sum() >= DetectorSpec().min_points
    found = detect_disks(small, UST10, (0.0, 0.0, 0.0), DetectorSpec(min_radius=0.05))
    np.testing.assert_allclose(found[:, :3], [[1.0, 0.0, 0.05]], atol=1e-9)


def test_a_cluster_too_small_to_fit_lies_behind_its_nearest_point():
    # A disk 20 m away covers two beams: it becomes a disk as wide as its points are apart
    # (at least the smallest radius), whose near side is at the nearest point's range, on
    # the points' mean bearing.
    ranges = _scan([[20.0, 0.0, 0.075]])
    beams = np.flatnonzero(np.isfinite(ranges))
    assert 1 <= len(beams) < DetectorSpec().min_points
    ((x, y, radius, points),) = detect_disks(ranges, UST10, (0.0, 0.0, 0.0))
    ends, _ = scan_points(ranges[beams[[0, -1]]], UST10[beams[[0, -1]]], (0.0, 0.0, 0.0))
    assert radius == pytest.approx(max(0.05, 0.5 * math.dist(*ends)), abs=1e-12)
    assert points == len(beams)
    assert math.hypot(x, y) == pytest.approx(ranges[beams].min() + radius, abs=1e-9)
    assert math.atan2(y, x) == pytest.approx(np.mean(UST10[beams]), abs=1e-9)


def test_scan_points_and_clusters():
    ranges = np.array([1.0, 1.02, np.inf, 5.0, 1.0])
    angles = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    points, beams = scan_points(ranges, angles, (1.0, 2.0, math.pi / 2))
    assert beams.tolist() == [0, 1, 3, 4]
    assert points[0] == pytest.approx((1.0, 3.0))
    assert [c.tolist() for c in cluster_scan(ranges, 0.1)] == [[0, 1], [3], [4]]


def test_the_detector_refuses_bad_settings():
    with pytest.raises(ValueError, match="max_radius"):
        DetectorSpec(min_radius=0.5, max_radius=0.1)
    with pytest.raises(ValueError, match="min_points"):
        DetectorSpec(min_points=2)
    with pytest.raises(ValueError, match="jump"):
        DetectorSpec(jump=0.0)


def test_repeated_sightings_merge_and_neighbours_do_not():
    seen = DiskMap()
    assert seen.add(np.array([[1.0, 0.0, 0.075, 4.0]]), time=0.0).tolist() == [0]
    # The same disk seen better (more points) pulls the estimate towards it, by weight.
    assert seen.add(np.array([[1.012, 0.0, 0.08, 8.0]]), time=0.5).tolist() == []
    np.testing.assert_allclose(seen.disks[0], [1.008, 0.0, (0.075 * 4 + 0.08 * 8) / 12])
    # Its touching neighbour, a diameter away, is another disk.
    assert seen.add(np.array([[1.15, 0.0, 0.075, 5.0]]), time=1.0).tolist() == [1]
    assert len(seen) == 2
    assert seen.first_seen.tolist() == [0.0, 1.0]


def test_a_map_of_many_scans_holds_each_disk_once():
    disks = np.array([[2.0, 0.5, 0.3], [3.5, -1.0, 0.25], [5.0, 1.0, 0.4]])
    seen = DiskMap()
    for k, x in enumerate(np.linspace(0.0, 1.5, 6)):
        origin = (x, 0.0, 0.0)
        seen.add(detect_disks(_scan(disks, origin, noise=0.001, seed=k), UST10, origin), k)
    of_found, of_truth = match_disks(seen.disks, disks, 0.05)
    assert (of_found >= 0).all() and (of_truth >= 0).all()
    assert len(seen) == 3


def test_matching_is_one_to_one_nearest_first():
    truth = np.array([[0.0, 0.0, 0.1], [1.0, 0.0, 0.1]])
    found = np.array([[0.05, 0.0], [0.01, 0.0], [0.95, 0.0]])
    of_found, of_truth = match_disks(found, truth, [0.1, 0.1])
    assert of_found.tolist() == [-1, 0, 1] and of_truth.tolist() == [1, 2]


@pytest.mark.parametrize(
    ("found", "truth"),
    [(np.empty((0, 3)), np.ones((2, 3))), (np.ones((2, 3)), np.empty((0, 3))), ([], [])],
)
def test_matching_against_nothing_matches_nothing(found, truth):
    of_found, of_truth = match_disks(found, truth, 0.1)
    assert of_found.tolist() == [-1] * len(found) and of_truth.tolist() == [-1] * len(truth)
