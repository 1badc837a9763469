"""The plain-float table of blocked arcs that the branching methods walk on gives exactly
the answers of the obstacle field's array queries, finds the disk that holds a blocked point
most deeply among the few that block its circle, and finds the pinches of touching disks."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner import Disk, Problem
from planner._boundary import BoundaryTable, sweep_between
from planner.obstacles import ObstacleField
from tests.strategies import problems

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
angles = st.lists(st.floats(-4 * math.pi, 4 * math.pi), min_size=1, max_size=8)


@SETTINGS
@given(problems(), angles)
def test_walks_blocked_points_and_angles_are_those_of_the_field(problem, angles):
    field = ObstacleField(problem)
    table = BoundaryTable(field)
    for i in range(len(field)):
        # The arcs' own edges are where a float comparison can tip either way.
        edges = [arc.mid + s * width for arc in table.arcs(i)
                 for width in (arc.half, arc.inner_half) for s in (1, -1)]  # fmt: skip
        for angle in [*angles, *edges]:
            assert table.point_blocked(i, angle) == field.point_blocked(i, angle)
            point = field.point_on(i, angle)
            assert table.angle_of(i, point) == field.angle_of(i, point)
            deepest = table.deepest_neighbour(i, point)
            if deepest >= 0:
                distances = field.disks.signed_distances(point)
                distances[i] = np.inf
                assert distances[deepest] == pytest.approx(distances.min(), abs=1e-15)
            for side in (1, -1):
                walk = table.walk(i, angle, side)
                assert walk.sweep == field.free_sweep(i, angle, side)
                if walk.sweep < 2 * math.pi:
                    assert walk.blocker == field.first_blocker_of_walk(i, angle, side)


@SETTINGS
@given(st.floats(-10, 10), st.floats(-10, 10), st.sampled_from([1, -1]))
def test_sweep_between_is_that_of_the_field(start, end, side):
    assert sweep_between(start, end, side) == float(ObstacleField.sweep_between(start, end, side))


def test_the_touching_point_of_two_disks_is_a_pinch_and_a_crossing_is_not():
    touching = Disk((-1, 0), 1.0), Disk((1, 0), 1.0), Disk((-1, 1.5), 1.0)
    table = BoundaryTable(ObstacleField(Problem((0, 5), (0, -5), touching)))
    assert table.pinching(0, 0.0) == 1 and table.pinching(1, math.pi) == 0
    assert table.pinching(0, 0.01) == -1
    # Disks 0 and 2 overlap: where their circles cross is no pinch.
    assert table.pinching(0, math.asin(0.75)) == -1
    assert table.pinching(0, math.pi - math.asin(0.75)) == -1
