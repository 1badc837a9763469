"""Hypothesis strategies for random worlds of possibly overlapping disks, scattered and in
clusters."""

import math

from hypothesis import assume
from hypothesis import strategies as st

from planner import Disk, InvalidProblemError, Problem

coordinate = st.floats(-4.0, 4.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate)
disk = st.builds(Disk, point, st.floats(0.1, 1.0))


@st.composite
def cluster(draw, max_size: int):
    """Disks crowded round one point: they overlap into walls, notches and closed pockets."""
    cx, cy = draw(point)
    spread = draw(st.floats(0.2, 1.5))
    offset = st.floats(-spread, spread)
    count = draw(st.integers(2, max_size))
    return [
        Disk((cx + draw(offset), cy + draw(offset)), draw(st.floats(0.1, 0.6)))
        for _ in range(count)
    ]


@st.composite
def problems(draw, max_disks: int = 24):
    """A start, a goal and up to `max_disks` disks that may overlap, touch or contain each
    other: some scattered, the rest in up to three clusters. Past 8 disks (`exact` checks a
    tangent at once only against the 8 nearest its ends), `exact` defers checks to the search,
    and clusters make `shortest-distance` retry its turns on further obstacles."""
    clusters = draw(st.lists(cluster(max_size=max(2, max_disks // 3)), max_size=3))
    disks = [d for group in clusters for d in group]
    disks += draw(st.lists(disk, max_size=max(0, max_disks - len(disks))))
    inflation = draw(st.floats(0.0, 0.3))
    start, goal = draw(point), draw(point)
    assume(math.dist(start, goal) > 1e-3)
    try:
        return Problem(start, goal, tuple(disks[:max_disks]), inflation)
    except InvalidProblemError:
        assume(False)
