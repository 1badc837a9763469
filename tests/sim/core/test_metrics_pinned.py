"""The navigation metrics' arithmetic on hand-made inputs: closed forms, a turned copy of each
trace, and the edges of the nearness distance, the seen tolerance and the scan period."""

from __future__ import annotations

import dataclasses
import math
import time
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.core.loop import WheelCommand
from sim.core.metrics import (
    NEAR_OBSTACLE,
    SEEN_TOLERANCE,
    TIMING_KEYS,
    CycleTimer,
    LidarCoverage,
    MapError,
    cycle_stats,
    map_error,
    near_obstacle_share,
    speed_smoothness,
)
from sim.core.sensors import LIDAR, LidarScan


def test_the_timing_keys_and_the_constants():
    assert set(TIMING_KEYS) == {"wall_time", "realtime_factor", "plan_time_s",
                                "cycle_time_mean", "cycle_time_p99", "cycle_time_max"}  # fmt: skip
    assert (NEAR_OBSTACLE, SEEN_TOLERANCE) == (0.1, 0.01)


def test_a_cycle_time_is_the_wall_time_of_the_navigator_s_command():
    class Sleeper:
        period = 0.05

        def command(self, observation):
            time.sleep(0.002)
            return WheelCommand(1.0, 2.0)

    timer = CycleTimer(Sleeper())
    started = time.perf_counter()
    command = timer.command(None)
    elapsed = time.perf_counter() - started
    assert command == WheelCommand(1.0, 2.0) and timer.period == 0.05
    (cycle,) = timer.times
    assert 0.002 <= cycle <= elapsed


def test_cycle_stats_are_the_mean_the_99th_percentile_and_the_largest():
    assert cycle_stats([]) is None
    assert cycle_stats([0.25]) == (0.25, 0.25, 0.25)
    times = list(range(1, 102))  # 1..101: the 99th percentile at rank 0.99 * 100 = 99
    assert cycle_stats(times) == pytest.approx((51.0, 100.0, 101.0))
    mean, p99, largest = cycle_stats([3.0, 1.0, 2.0])
    assert (mean, largest) == (2.0, 3.0)
    assert p99 == pytest.approx(2.0 + 0.98 * 1.0)  # between the two largest, linearly


def test_the_near_share_counts_clearances_below_the_distance_only():
    assert near_obstacle_share([]) is None
    assert near_obstacle_share([0.1, 0.1 - 1e-12, 0.1 + 1e-12, 0.0]) == 0.5
    assert near_obstacle_share([0.3, 0.2], distance=0.25) == 0.5
    assert near_obstacle_share([-0.01]) == 1.0


def _speeds_trace(speeds, heading, dt):
    """Poses along `heading` whose step k covers speeds[k] * dt."""
    s = np.concatenate([[0.0], np.cumsum(np.asarray(speeds) * dt)])
    return np.column_stack([s * math.cos(heading), s * math.sin(heading), np.full(len(s), heading)])


@settings(max_examples=40, deadline=None)
@given(
    speeds=st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=30),
    heading=st.floats(-math.pi, math.pi),
    dt=st.sampled_from([0.01, 0.1, 1 / 240]),
)
def test_smoothness_is_the_mean_change_of_speed_over_time(speeds, heading, dt):
    poses = _speeds_trace(speeds, heading, dt)
    want = np.mean(np.abs(np.diff(speeds))) / dt
    assert speed_smoothness(poses, dt) == pytest.approx(want, rel=1e-6, abs=1e-6)
    # Turned by a quarter, the same; moved sideways only, no speed at all.
    turned = _speeds_trace(speeds, heading + math.pi / 2, dt)
    assert speed_smoothness(turned, dt) == pytest.approx(want, rel=1e-6, abs=1e-6)


def test_smoothness_reads_the_speed_along_the_heading_and_needs_three_poses():
    assert speed_smoothness([], 0.1) is None
    assert speed_smoothness([[0, 0, 0], [1, 0, 0]], 0.1) is None
    sideways = [[0, 0, math.pi / 2], [0.1, 0, math.pi / 2], [0.3, 0, math.pi / 2]]
    assert speed_smoothness(sideways, 0.1) == pytest.approx(0.0, abs=1e-12)
    # 1 m/s then 3 m/s along +x, each heading read at the step's start.
    poses = [[0, 0, 0], [0.1, 0, 0], [0.4, 0, math.pi]]
    assert speed_smoothness(poses, 0.1) == pytest.approx((3.0 - 1.0) / 0.1)
    # 1 m/s along heading 0, then 2 m/s along pi / 3, each read along its own heading.
    turned = [
        [0, 0, 0],
        [0.1, 0, math.pi / 3],
        [0.1 + 0.2 * math.cos(math.pi / 3), 0.2 * math.sin(math.pi / 3), math.pi / 3],
    ]
    assert speed_smoothness(turned, 0.1) == pytest.approx((2.0 - 1.0) / 0.1)
    flat = np.array(poses, dtype=float).ravel()
    assert speed_smoothness(flat, 0.1) == pytest.approx(20.0)


TRUTH = np.array([[0.0, 0.0, 0.5], [2.0, 0.0, 0.25], [0.0, 3.0, 1.0]])


def test_a_perfect_map_has_no_error():
    assert map_error(TRUTH, TRUTH, [True] * 3) == MapError(3, 3, 3, 0, 0, 0)
    # A map of nothing yet, a world of nothing: counted, not refused.
    assert map_error(np.empty((0, 3)), TRUTH, [True, False, True]) == MapError(3, 2, 0, 2, 0, 0)
    assert map_error([], TRUTH, [False] * 3) == MapError(3, 0, 0, 0, 0, 0)
    assert map_error(TRUTH, np.empty((0, 3)), []) == MapError(0, 0, 3, 0, 3, 0)
    assert map_error(np.empty((0, 3)), np.empty(0), []) == MapError(0, 0, 0, 0, 0, 0)


@pytest.mark.parametrize("inside", [True, False])
def test_a_mapped_centre_just_inside_or_outside_a_true_disk(inside):
    edge = 0.25 * (1 - 1e-9) if inside else 0.25 * (1 + 1e-9)
    mapped = np.array([[2.0 + edge, 0.0, 0.1]])
    error = map_error(mapped, TRUTH, [False, True, False])
    assert error == MapError(3, 1, 1, 0 if inside else 1, 0 if inside else 1, 0)


def test_a_second_mapped_disk_on_one_true_disk_is_a_duplicate():
    mapped = np.array([[0.1, 0.0, 0.5], [-0.3, 0.0, 0.2], [9.0, 9.0, 0.1], [0.0, 2.5, 0.9]])
    error = map_error(mapped, TRUTH, [True, True, True])
    assert error == MapError(true=3, seen=3, mapped=4, missed=1, invented=1, duplicates=1)
    assert error.to_json() == {"true": 3, "seen": 3, "mapped": 4, "missed": 1, "invented": 1,
                               "duplicates": 1}  # fmt: skip
    # Two more on the disk at (0, 3): one matched, the other a duplicate.
    more = np.vstack([mapped, [[0.25, 3.25, 0.5], [-0.5, 3.5, 0.5]]])
    assert map_error(more, TRUTH, [True] * 3) == MapError(3, 3, 6, 1, 1, 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        error.invented = 0
    # Mirrored across the y axis: the same counts.
    assert map_error(mapped * (-1, 1, 1), TRUTH * (-1, 1, 1), [True] * 3) == error


def test_a_mapped_centre_on_a_true_disk_s_edge_is_on_it_as_it_would_match_it():
    # The disk at (0, 0) matched by its own copy; a second centre exactly on its edge is a
    # duplicate, as it would have matched the disk had it been alone; an ulp beyond, invented.
    on_edge = np.array([[0.0, 0.0, 0.5], [0.5, 0.0, 0.1]])
    assert map_error(on_edge[1:], TRUTH[:1], [True]) == MapError(1, 1, 1, 0, 0, 0)
    assert map_error(on_edge, TRUTH[:1], [True]) == MapError(1, 1, 2, 0, 0, 1)
    beyond = on_edge.copy()
    beyond[1, 0] = np.nextafter(0.5, 1.0)
    assert map_error(beyond, TRUTH[:1], [True]) == MapError(1, 1, 2, 0, 1, 0)


@pytest.mark.parametrize("shift", [(3.0, -2.0), (-1.5, 4.0)])
def test_the_map_error_is_the_same_for_the_world_moved(shift):
    mapped = np.array([[0.1, 0.0, 0.5], [-0.3, 0.0, 0.2], [9.0, 9.0, 0.1], [0.0, 2.5, 0.9],
                       [0.25, 3.25, 0.5], [-0.5, 3.5, 0.5]])  # fmt: skip
    moved = np.array([*shift, 0.0])
    expected = MapError(3, 3, 6, 1, 1, 3)
    assert map_error(mapped, TRUTH, [True] * 3) == expected
    assert map_error(mapped + moved, TRUTH + moved, [True] * 3) == expected


def _reading(at, points_at):
    """A lidar reading at time `at` whose beams hit `points_at` from the origin."""
    points = np.asarray(points_at, dtype=float).reshape(-1, 2)
    scan = LidarScan((0.0, 0.0, 0.0), np.arctan2(points[:, 1], points[:, 0]),
                     np.hypot(points[:, 0], points[:, 1]))  # fmt: skip
    return SimpleNamespace(readings={LIDAR: SimpleNamespace(time=at, value=scan)})


DISKS = np.array([[2.0, 0.0, 0.5], [0.0, 2.0, 0.5], [-3.0, 0.0, 1.0]])


@pytest.mark.parametrize(("gap", "seen"), [(0.01 - 1e-9, True), (0.01 + 1e-9, False)])
def test_a_point_within_the_tolerance_of_a_surface_marks_it_seen(gap, seen):
    for sign in (1, -1):  # just outside the surface or just inside it
        coverage = LidarCoverage(DISKS)
        coverage.observe(None, _reading(0.0, [[1.5 - sign * gap, 0.0]]))
        assert coverage.seen.tolist() == [seen, False, False]


def test_scans_are_checked_once_a_period():
    coverage = LidarCoverage(DISKS, period=0.1)
    assert coverage.observe(None, _reading(0.0, [[1.5, 0.0]])) is None
    coverage.observe(None, _reading(0.05, [[0.0, 1.5]]))  # too soon: not checked
    assert coverage.seen.tolist() == [True, False, False]
    coverage.observe(None, _reading(0.1 - 1e-10, [[0.0, 1.5]]))  # a period, to round-off
    assert coverage.seen.tolist() == [True, True, False]
    coverage.observe(None, _reading(0.1 - 1e-10, [[-2.0, 0.0]]))  # the same scan again
    coverage.observe(None, _reading(0.15, [[-2.0, 0.0]]))
    assert coverage.seen.tolist() == [True, True, False]
    coverage.observe(None, _reading(0.2 - 1e-10, [[-2.0, 0.0]]))
    assert coverage.seen.tolist() == [True, True, True]


def test_a_point_at_the_centre_of_a_disk_as_small_as_the_tolerance_marks_it_seen():
    # Its distance from the surface is the radius: exactly the tolerance, or an ulp more.
    for radius, seen in ((SEEN_TOLERANCE, True), (np.nextafter(SEEN_TOLERANCE, 1.0), False)):
        coverage = LidarCoverage(np.array([[2.0, 0.0, radius]]))
        coverage.observe(None, _reading(0.0, [[2.0, 0.0]]))
        assert coverage.seen.tolist() == [seen]


def test_by_default_scans_are_checked_every_tenth_of_a_second():
    coverage = LidarCoverage(DISKS)
    coverage.observe(None, _reading(0.0, [[9.0, 9.0]]))
    coverage.observe(None, _reading(0.05, [[1.5, 0.0]]))  # too soon
    assert coverage.seen.tolist() == [False, False, False]
    coverage.observe(None, _reading(0.1, [[0.0, 1.5]]))
    assert coverage.seen.tolist() == [False, True, False]


def test_a_scan_a_period_early_by_the_round_off_allowed_is_checked():
    # The allowance is 1e-9 s: a scan that early is checked, one an ulp earlier is not.
    for early, checked in ((0.1 - 1e-9, True), (np.nextafter(0.1 - 1e-9, 0.0), False)):
        coverage = LidarCoverage(DISKS, period=0.1)
        coverage.observe(None, _reading(0.0, [[9.0, 9.0]]))
        coverage.observe(None, _reading(early, [[1.5, 0.0]]))
        assert coverage.seen.tolist() == [checked, False, False]


def test_coverage_without_a_reading_points_or_disks():
    coverage = LidarCoverage(DISKS)
    assert coverage.observe(None, SimpleNamespace(readings={})) is None
    nothing = SimpleNamespace(readings={LIDAR: SimpleNamespace(
        time=0.0, value=LidarScan((0.0, 0.0, 0.0), np.zeros(3), np.full(3, np.inf)))})  # fmt: skip
    assert coverage.observe(None, nothing) is None and not coverage.seen.any()
    empty = LidarCoverage(np.empty((0, 3)))
    assert empty.observe(None, _reading(0.0, [[1.5, 0.0]])) is None
    assert empty.seen.tolist() == []
    # One scan seeing two disks marks both.
    both = LidarCoverage(DISKS)
    both.observe(None, _reading(0.0, [[1.5, 0.0], [0.0, 1.5], [5.0, 5.0]]))
    assert both.seen.tolist() == [True, True, False]
