"""Hypothesis strategies for random worlds of possibly overlapping disks."""

import math

from hypothesis import assume
from hypothesis import strategies as st

from planner import Disk, InvalidProblemError, Problem

coordinate = st.floats(-4.0, 4.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate)
disk = st.builds(Disk, point, st.floats(0.1, 1.0))


@st.composite
def problems(draw, max_disks: int = 8):
    """A start, a goal and disks that may overlap, touch or contain each other."""
    disks = tuple(draw(st.lists(disk, max_size=max_disks)))
    inflation = draw(st.floats(0.0, 0.3))
    start, goal = draw(point), draw(point)
    assume(math.dist(start, goal) > 1e-3)
    try:
        return Problem(start, goal, disks, inflation)
    except InvalidProblemError:
        assume(False)
