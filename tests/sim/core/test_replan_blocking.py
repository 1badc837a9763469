"""When a disk seen later blocks the rest of the path: its depth into the inflated disk
against the tolerance, just inside and outside, the same on a turned path; the disks shrunk
off the robot and the goal; the tail of the path beyond a distance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Arc, Line, Trajectory
from sim.core.replan import ReplanNavigator, ReplanOptions, _points, trajectory_tail
from sim.core.scenario import parse_scenario

#: The robot's radius (the default robot's footprint) and the default planner clearance.
FOOTPRINT, CLEARANCE = 0.1, 0.02


def _navigator(goal=(6.0, 0.0), clearance=CLEARANCE, options=None):
    scenario = parse_scenario(
        {
            "name": "blocking",
            "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": 0.5},
            "goal": {"position": list(goal), "tolerance": 0.05},
            "planner": {"clearance": clearance},
            "sim": {"max_time": 40.0},
            "sensor": {"lidar": {"noise": 0.0}},
        },
        "blocking.toml",
    )
    assert scenario.robot_radius() == pytest.approx(FOOTPRINT)
    return ReplanNavigator(scenario, "exact", options)


def _with_disks(navigator, disks):
    sightings = np.column_stack([np.asarray(disks, dtype=float), np.full(len(disks), 50.0)])
    navigator.map.add(sightings, 0.0)
    np.testing.assert_allclose(navigator.map.disks, disks)
    return navigator


def _turned(point, quarter_turns):
    x, y = point
    for _ in range(quarter_turns):
        x, y = -y, x
    return (x, y)


@pytest.mark.parametrize("quarter_turns", [0, 1, 2, 3])
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_disk_blocks_once_its_inflation_reaches_past_the_tolerance(quarter_turns, side):
    # A straight path along x; a disk of radius 0.2 beside it at y. Inflated by 0.12 it
    # reaches 0.32 - |y| across the path, which blocks beyond the tolerance 0.01: |y| < 0.31.
    inflation, tolerance = FOOTPRINT + CLEARANCE, 0.5 * CLEARANCE
    edge = 0.2 + inflation - tolerance
    goal = _turned((6.0, 0.0), quarter_turns)
    tail = Trajectory([Line(_turned((1.0, 0.0), quarter_turns), goal)])
    for offset, blocked in [(edge - 1e-4, True), (edge + 1e-4, False), (0.0, True), (1.0, False)]:
        navigator = _with_disks(
            _navigator(goal), [(*_turned((3.0, side * offset), quarter_turns), 0.2)]
        )
        assert navigator._blocks(tail, (0.0, 0.0)) is blocked, offset


def test_the_tolerance_is_half_the_clearance_at_least_a_millimetre_or_as_given():
    tail = Trajectory([Line((1.0, 0.0), (6.0, 0.0))])
    for clearance, options, tolerance in [
        (0.04, None, 0.02), (0.001, None, 0.001), (0.0, None, 0.001),
        (0.04, ReplanOptions(block_tolerance=0.05), 0.05),
    ]:  # fmt: skip
        edge = 0.2 + FOOTPRINT + clearance - tolerance
        for offset, blocked in [(edge - 2e-4, True), (edge + 2e-4, False)]:
            navigator = _with_disks(_navigator(clearance=clearance, options=options),
                                    [(3.0, offset, 0.2)])  # fmt: skip
            assert navigator._blocks(tail, (0.0, 0.0)) is blocked, (clearance, offset)


def test_only_the_tail_counts_and_no_disk_never_blocks():
    tail = Trajectory([Line((3.0, 0.0), (6.0, 0.0))])
    navigator = _navigator()
    assert navigator._blocks(tail, (0.0, 0.0)) is False
    # A disk across the path behind the tail's start, clear of its end circle.
    _with_disks(navigator, [(2.0, 0.0, 0.5)])
    assert navigator._blocks(tail, (0.0, 0.0)) is False
    assert navigator._blocks(Trajectory([Line((1.0, 0.0), (6.0, 0.0))]), (0.0, 0.0)) is True


def test_disks_are_shrunk_off_the_robot_and_the_goal_once_inflated():
    navigator = _with_disks(_navigator(), [(0.3, 0.0, 0.4), (6.0, 0.5, 0.6), (3.0, 1.0, 0.2)])
    inflation = 0.15
    got = navigator._effective_disks((0.0, 0.0), inflation)
    # 0.3 from the robot: 0.3 - 0.15 - 1e-4; 0.5 from the goal: 0.5 - 0.15 - 1e-4.
    np.testing.assert_allclose(got, [(0.3, 0.0, 0.1499), (6.0, 0.5, 0.3499), (3.0, 1.0, 0.2)],
                               atol=1e-12)  # fmt: skip
    # The robot elsewhere: the first disk shrinks by its distance to there instead.
    got = navigator._effective_disks((0.3, 0.35), inflation)
    assert got[0, 2] == pytest.approx(0.35 - inflation - 1e-4)
    # The map itself is left as it was seen.
    assert navigator.map.disks[:, 2].tolist() == [0.4, 0.6, 0.2]


def test_a_disk_is_shrunk_off_a_robot_that_stands_off_both_axes():
    navigator = _with_disks(_navigator(), [(1.0, 2.3, 0.4), (-2.0, -1.0, 0.5)])
    inflation = 0.1
    got = navigator._effective_disks((1.0, 2.0), inflation)
    np.testing.assert_allclose(got, [(1.0, 2.3, 0.3 - inflation - 1e-4), (-2.0, -1.0, 0.5)],
                               atol=1e-12)  # fmt: skip


def test_a_disk_of_exactly_a_millimetre_is_dropped_and_one_an_ulp_larger_kept():
    far = [(3.0, 3.0, 1e-3), (3.0, -3.0, np.nextafter(1e-3, 1.0))]
    got = _with_disks(_navigator(), far)._effective_disks((0.0, 0.0), 0.1)
    assert got.tolist() == [list(far[1])]


def test_a_disk_shrunk_to_a_millimetre_or_less_is_dropped():
    # One disk near the robot, one near the goal at (6, 0).
    inflation = 0.12
    kept = inflation + 1e-4 + 1.5e-3
    dropped = inflation + 1e-4 + 0.5e-3
    navigator = _with_disks(_navigator(), [(kept, 0.0, 0.3), (6.0, -dropped, 0.3)])
    got = navigator._effective_disks((0.0, 0.0), inflation)
    np.testing.assert_allclose(got, [(kept, 0.0, 1.5e-3)], atol=1e-12)
    assert _navigator()._effective_disks((0.0, 0.0), inflation).shape == (0, 3)


def test_scan_points_are_the_finite_ranges_from_the_lidars_pose():
    ranges = np.array([1.0, np.inf, 2.0, 0.5])
    angles = np.array([0.0, 0.3, math.pi / 2, -math.pi / 2])
    origin = (1.0, -2.0, math.pi / 2)
    got = _points(ranges, angles, origin)
    # Facing +y: ahead is +y, a quarter turn left is -x, right is +x.
    np.testing.assert_allclose(got, [(1.0, -1.0), (-1.0, -2.0), (1.5, -2.0)], atol=1e-12)
    assert _points(np.array([np.inf]), np.array([0.0]), origin).shape == (0, 2)


def test_a_tail_cut_on_a_clockwise_arc_keeps_its_centre_and_turns_the_same_way():
    arc = Arc((1.0, -1.0), 1.0, math.pi / 2, -math.pi / 2)  # from (1, 0) clockwise to (2, -1)
    path = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), arc])
    s = 1.0 + math.pi / 6
    tail = trajectory_tail(path, s)
    (piece,) = tail.segments
    assert piece.center == pytest.approx((1.0, -1.0))
    assert piece.radius == 1.0
    assert piece.start_angle == pytest.approx(math.pi / 2 - math.pi / 6)
    assert piece.sweep == pytest.approx(-math.pi / 2 + math.pi / 6)
    assert tail.start == pytest.approx((1.0 + math.sin(math.pi / 6), -1.0 + math.cos(math.pi / 6)))
    assert tail.end == pytest.approx((2.0, -1.0))


def test_a_tail_cut_on_a_wide_arc_turns_by_the_length_cut_over_the_radius():
    # Counter-clockwise about (2, 1) with radius 2.5, from angle -pi/2; 1.25 m along it has
    # turned 0.5 rad.
    arc = Arc((2.0, 1.0), 2.5, -math.pi / 2, math.pi / 2)
    tail = trajectory_tail(Trajectory([arc]), 1.25)
    (piece,) = tail.segments
    assert piece.start_angle == pytest.approx(-math.pi / 2 + 0.5)
    assert piece.sweep == pytest.approx(math.pi / 2 - 0.5)
    assert tail.start == pytest.approx((2.0 + 2.5 * math.sin(0.5), 1.0 - 2.5 * math.cos(0.5)))
    assert tail.length == pytest.approx(arc.length - 1.25)


def test_a_tail_cut_at_a_breakpoint_starts_with_the_next_segment_whole():
    second = Line((1.0, 0.0), (1.0, 2.0))
    path = Trajectory([Line((0.0, 0.0), (1.0, 0.0)), second])
    tail = trajectory_tail(path, 1.0)
    assert tail.segments == (second,)
    whole = trajectory_tail(path, 0.0)
    assert whole.segments == path.segments
    assert trajectory_tail(path, -0.5).segments == path.segments
    assert trajectory_tail(path, 3.0) is None
    cut = trajectory_tail(path, 2.5)
    assert cut.segments == (Line((1.0, 1.5), (1.0, 2.0)),)


def test_a_depth_exactly_at_the_tolerance_does_not_block_and_one_ulp_more_does():
    # "Depth beyond which the path counts as blocked": at the tolerance itself it is not.
    tolerance = 0.25
    navigator = _navigator(options=ReplanOptions(block_tolerance=tolerance))
    reach = 0.5 + FOOTPRINT + CLEARANCE  # the disk's radius, inflated
    offset = reach - tolerance
    assert reach - offset == tolerance  # the depth, exactly, on a path through (3, 0)
    tail = Trajectory([Line((1.0, 0.0), (6.0, 0.0))])
    _with_disks(navigator, [(3.0, offset, 0.5)])
    assert navigator._blocks(tail, (0.0, 0.0)) is False
    nearer = _with_disks(_navigator(options=ReplanOptions(block_tolerance=tolerance)),
                         [(3.0, math.nextafter(offset, 0.0), 0.5)])  # fmt: skip
    assert nearer._blocks(tail, (0.0, 0.0)) is True
