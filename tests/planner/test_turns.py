"""shortest-distance's turn off a line onto an obstacle, against the geometry it must have:
an arc tangent to the line where the approach ends, and to the obstacle where it ends."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from planner import Disk, Problem
from planner.obstacles import ObstacleField
from planner.shortest_distance import MIN_TURN_RADIUS, turn_onto

#: Both are computed in floats from the same few numbers: they agree to round-off.
TOL = 1e-9


def field_of(obstacle: Disk, start, goal) -> ObstacleField:
    return ObstacleField(Problem(start, goal, (obstacle,)))


def check_turn(field, obstacle: int, side: int, pieces):
    """The approach runs along the line from its start, the arc leaves it tangentially,
    turning away from the obstacle's side, and ends on the obstacle, touching it."""
    approach, turn = pieces
    start, goal = field.start, field.goal
    u = (goal - start) / np.linalg.norm(goal - start)
    assert np.allclose(approach.start, start, atol=TOL)
    end = np.asarray(approach.end)
    along = float((end - start) @ u)
    assert np.allclose(end, start + along * u, atol=TOL)
    assert along >= -TOL
    centre, rho = np.asarray(turn.center), turn.radius
    # Tangent to the line where the approach ends: the centre lies rho off it, abeam.
    normal = np.array([-u[1], u[0]])
    assert (centre - end) @ u == pytest.approx(0.0, abs=TOL)
    # Travelling on `side` round the obstacle means turning the other way first.
    assert (centre - end) @ normal == pytest.approx(-side * rho, abs=TOL)
    assert np.allclose(turn.start, end, atol=TOL)
    assert math.copysign(1.0, turn.sweep) == -side
    # Touching the obstacle from outside, at the arc's end.
    c, r = field.center(obstacle), field.radius(obstacle)
    assert np.linalg.norm(centre - c) == pytest.approx(r + rho, abs=TOL)
    assert np.linalg.norm(np.asarray(turn.end) - c) == pytest.approx(r, abs=TOL)
    return along, rho


# A diagonal line, so that both components of its direction count.
START, GOAL = (0.0, 0.0), (6.0, 4.5)
# For each side of travel round it, an obstacle on the other side of the line (mirror
# images across it): the turn swings away from it first, then curves back onto it.
OFF_LINE = {-1: Disk((3.2, 3.9), 0.8), 1: Disk((4.64, 1.98), 0.8)}


@pytest.mark.parametrize("side", [1, -1])
def test_the_widest_turn_starts_where_the_line_does(side):
    # With no bound on the radius the turn is the widest that fits: it leaves the line at
    # its start, and its radius is what tangency to both line and obstacle then allows.
    field = field_of(OFF_LINE[side], START, GOAL)
    pieces = turn_onto(field, field.start, field.goal, 0, side, math.inf)
    along, rho = check_turn(field, 0, side, pieces)
    assert along == pytest.approx(0.0, abs=TOL)
    # Tangent to the line at its start, centre at -side * rho along the normal: its distance
    # to the obstacle's centre is r + rho, which fixes rho.
    start, goal = field.start, field.goal
    u = (goal - start) / np.linalg.norm(goal - start)
    rel = field.center(0) - start
    cx, cy = rel @ u, rel @ np.array([-u[1], u[0]])
    r = field.radius(0)
    assert math.hypot(cx, cy + side * rho) == pytest.approx(r + rho, rel=1e-12)


@pytest.mark.parametrize("side", [1, -1])
def test_a_bounded_turn_has_that_radius_and_comes_later(side):
    field = field_of(OFF_LINE[side], START, GOAL)
    widest = turn_onto(field, field.start, field.goal, 0, side, math.inf)[1].radius
    pieces = turn_onto(field, field.start, field.goal, 0, side, 0.5 * widest)
    along, rho = check_turn(field, 0, side, pieces)
    assert rho == 0.5 * widest
    assert along > 1e-3


def test_an_obstacle_behind_the_line_start_gets_no_turn():
    # Reaching it would need a turn that begins before the line does.
    field = field_of(Disk((-3.0, 2.0), 0.5), (0.0, 0.0), (6.0, 0.0))
    assert turn_onto(field, field.start, field.goal, 0, 1, 0.1) is None
    assert turn_onto(field, field.start, field.goal, 0, -1, 0.1) is None


def test_a_turn_of_exactly_the_least_radius_is_taken():
    # The obstacle reaches across the line, so that a turn of any small radius meets it.
    field = field_of(Disk((3.0, -0.3), 0.8), (0.0, 0.0), (6.0, 0.0))
    pieces = turn_onto(field, field.start, field.goal, 0, 1, MIN_TURN_RADIUS)
    assert check_turn(field, 0, 1, pieces)[1] == MIN_TURN_RADIUS
    assert turn_onto(field, field.start, field.goal, 0, 1, 0.5 * MIN_TURN_RADIUS) is None


def test_an_obstacle_as_far_off_the_line_as_the_turn_reaches_is_touched_abeam():
    # Turning right with radius 1/4 from a line along x, the turn's circle reaches 1/2
    # below the line: a disk of radius 1 centred 3/2 below it is touched exactly there,
    # at the bottom of the turn, half a turn after leaving the line. Every number is exact.
    field = SimpleNamespace(
        start=np.array([0.0, 0.0]),
        goal=np.array([6.0, 0.0]),
        center=lambda i: np.array([3.0, -1.5]),
        radius=lambda i: 1.0,
    )
    pieces = turn_onto(field, field.start, field.goal, 0, 1, 0.25)
    along, rho = check_turn(field, 0, 1, pieces)
    assert (along, rho) == (3.0, 0.25)
    assert abs(pieces[1].sweep) == pytest.approx(math.pi, abs=1e-12)
