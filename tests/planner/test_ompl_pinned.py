"""The box OMPL samples in and its validity checker pinned: the box's margin worked out, the
checker at the edge of touching, with a margin, in a turned copy, and the options refused."""

from __future__ import annotations

import math

import pytest

from planner import Disk, Problem
from planner.errors import PlannerError
from planner.geometry import CONTACT_TOL
from planner.ompl_methods import DiskChecker, Options, _disk_arrays, bounds_of


def test_the_box_is_the_ends_and_the_inflated_disks_with_a_tenth_of_its_side():
    problem = Problem((0.0, 0.0), (4.0, 1.0), (Disk((2.0, 2.0), 0.5),), inflation=0.25)
    # x spans 0..4 and y 0..2.75: a margin of 0.4 all round.
    assert bounds_of(problem) == pytest.approx((-0.4, -0.4, 4.4, 3.15))
    below = Problem((0.0, 0.0), (4.0, 1.0), (Disk((-1.0, -1.0), 0.5),), inflation=0.25)
    # x spans -1.75..4 and y -1.75..1: a margin of 0.575.
    assert bounds_of(below) == pytest.approx((-2.325, -2.325, 4.575, 1.575))
    bare = Problem((1.0, -1.0), (-1.0, 2.0), ())
    assert bounds_of(bare) == pytest.approx((-1.3, -1.3, 1.3, 2.3))
    # Lowest x and lowest y apart: 0..4 by 1..3, a margin of 0.4.
    apart = Problem((0.0, 1.0), (4.0, 3.0), ())
    assert bounds_of(apart) == pytest.approx((-0.4, 0.6, 4.4, 3.4))


def test_disks_are_grown_by_no_margin_unless_given():
    centers, radii = _disk_arrays([Disk((1.0, 2.0), 0.5)])
    assert centers.tolist() == [[1.0, 2.0]] and radii.tolist() == [0.5]
    assert _disk_arrays([Disk((1.0, 2.0), 0.5)], 0.25)[1].tolist() == [0.75]


@pytest.mark.parametrize("turn", [0.0, math.pi / 2, 2.5])
def test_a_point_and_a_motion_may_touch_a_disk_but_not_enter_it(turn):
    c, s = math.cos(turn), math.sin(turn)

    def rotate(x, y):
        return (c * x - s * y, s * x + c * y)

    disks = [Disk(rotate(2.0, 0.0), 0.5), Disk(rotate(-3.0, 1.0), 0.25)]
    checker = DiskChecker(disks)
    for slack, free in ((1e-9, True), (-1e-6, False)):
        assert checker.point_is_free(*rotate(2.0, 0.5 + slack)) is free
        assert checker.point_is_free(*rotate(-3.0 - 0.25 - slack, 1.0)) is free
        assert checker.motion_is_free(rotate(0.0, 0.5 + slack), rotate(4.0, 0.5 + slack)) is free
        assert checker.motion_is_free(rotate(1.0, -0.5 - slack), rotate(3.0, -0.5 - slack)) is free
    # A motion ending just short of the disk, and one ending just inside it.
    assert checker.motion_is_free(rotate(0.0, 0.0), rotate(1.5 - 1e-9, 0.0))
    assert not checker.motion_is_free(rotate(0.0, 0.0), rotate(1.5 + 1e-6, 0.0))
    assert not checker.motion_is_free(rotate(2.0, 0.0), rotate(2.0, 0.0))
    assert checker.motion_is_free(rotate(0.0, 0.0), rotate(0.0, 0.0))


def test_the_contact_tolerance_is_given_to_touching():
    checker = DiskChecker([Disk((0.0, 0.0), 1.0)])
    assert checker.point_is_free(1.0 - CONTACT_TOL, 0.0)  # touching, to the bit
    assert checker.point_is_free(0.0, -(1.0 - CONTACT_TOL))
    assert checker.point_is_free(1.0 - 0.5 * CONTACT_TOL, 0.0)
    assert not checker.point_is_free(1.0 - 2.0 * CONTACT_TOL, 0.0)


def test_a_disk_thinner_than_the_contact_tolerance_blocks_nothing():
    checker = DiskChecker([Disk((0.0, 0.0), 0.5e-7), Disk((3.0, 0.0), 0.5e-7)])
    assert checker.point_is_free(0.0, 0.0) and checker.point_is_free(3.0, 1e-8)
    assert checker.motion_is_free((-2e-6, 0.0), (2e-6, 0.0))
    # One in the middle of a cell of the grid: still nothing.
    mid = DiskChecker([Disk((0.0, 0.0), 0.5e-7), Disk((3.0000005, 2.0000005), 0.5e-7)])
    assert mid.point_is_free(3.0000005, 2.0000005)


def test_a_margin_grows_every_disk():
    checker = DiskChecker([Disk((0.0, 0.0), 1.0), Disk((5.0, 5.0), 0.5)], margin=0.25)
    assert not checker.point_is_free(1.2, 0.0) and checker.point_is_free(1.3, 0.0)
    assert not checker.point_is_free(5.0, 5.7) and checker.point_is_free(5.0, 5.8)
    assert not checker.motion_is_free((-2.0, 1.2), (2.0, 1.2))
    assert checker.motion_is_free((-2.0, 1.3), (2.0, 1.3))


def test_a_long_motion_meets_a_disk_many_cells_away():
    disks = [Disk((float(x), 0.0), 0.1) for x in range(0, 40, 4)]
    checker = DiskChecker(disks)
    assert not checker.motion_is_free((-1.0, -1.0), (37.0, 0.05))
    assert checker.motion_is_free((-1.0, 0.5), (37.0, 0.5))
    assert not checker.motion_is_free((38.0, 0.0), (-1.0, 0.0))  # backwards
    assert checker.motion_is_free((1.0, -30.0), (1.0, 30.0))
    assert not checker.motion_is_free((36.0, -30.0), (36.0, 30.0))
    # Disks of cells wider than a metre, a motion far from the grid's origin either way.
    big = DiskChecker([Disk((0.0, float(y)), 2.0) for y in range(0, 40, 10)])
    assert not big.motion_is_free((0.0, 25.0), (0.0, 35.0))
    assert not big.motion_is_free((-5.0, 30.0), (5.0, 30.0))
    assert not big.motion_is_free((0.0, 35.0), (0.0, 25.0))
    assert big.motion_is_free((0.0, 24.0), (0.0, 26.0))
    wide = DiskChecker([Disk((float(x), 0.0), 2.0) for x in range(0, 40, 10)])
    assert not wide.motion_is_free((25.0, 0.0), (35.0, 0.0))
    assert not wide.motion_is_free((30.0, -5.0), (30.0, 5.0))
    empty = DiskChecker([])
    assert empty.point_is_free(0.0, 0.0) and empty.motion_is_free((0, 0), (1, 1))


@pytest.mark.parametrize(
    ("options", "field"),
    [({"time_limit": 0.0}, "time_limit"), ({"time_limit": -1.0}, "time_limit"),
     ({"time_limit": math.inf}, "time_limit"), ({"seed": 0}, "seed"),
     ({"simplify": 1}, "simplify")],
)  # fmt: skip
def test_bad_options_are_refused(options, field):
    with pytest.raises(PlannerError) as refused:
        Options(**options)
    assert refused.value.field == field


def test_good_options_are_kept():
    assert Options(time_limit=1e-3, seed=1, simplify=True).time_limit == 1e-3
    assert Options(time_limit=2).time_limit == 2.0 and isinstance(Options(2).time_limit, float)
