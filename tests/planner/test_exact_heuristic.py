"""`exact`'s heuristic around disks much larger than the rest: the true distance in a world
of that disk alone, so the search stays optimal while it skips what the straight line
would send it to."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import Disk, Problem, exact, plan
from planner.geometry import distances_around_disk

coordinate = st.floats(-6.0, 6.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.tuples(coordinate, coordinate), st.tuples(coordinate, coordinate))
def test_the_way_around_one_disk_is_what_exact_plans_around_it(start, goal):
    disk = Disk((0.3, -0.2), 2.0)
    if disk.signed_distance(start) <= 1e-3 or disk.signed_distance(goal) <= 1e-3:
        return
    if math.dist(start, goal) < 1e-3:
        return
    planned = plan(Problem(start, goal, (disk,)), "exact")
    around = distances_around_disk(np.array([start]), goal, disk.center, disk.radius)[0]
    assert around == pytest.approx(planned.length, rel=1e-9)


def giant_among_small(count: int, seed: int) -> tuple[Disk, ...]:
    rng = np.random.default_rng(seed)
    small = [
        Disk((float(x), float(y)), float(r))
        for x, y, r in zip(
            *rng.uniform(-12, 12, size=(2, count)), rng.uniform(0.05, 0.2, count), strict=True
        )
        if math.hypot(x, y) > 8.4
    ]
    return (Disk((0.0, 0.0), 8.0), *small)


@pytest.mark.parametrize("seed", range(4))
def test_planning_around_a_giant_disk_finds_the_same_shortest_path(seed):
    disks = giant_among_small(60, seed)
    problem = Problem((-11.5, 0.3), (11.5, -0.4), disks, inflation=0.05)
    guided = plan(problem, "exact")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(exact, "LARGE_DISKS", 0)
        unguided = plan(problem, "exact")
    assert guided.found and unguided.found
    assert guided.length == pytest.approx(unguided.length, rel=1e-12)
    # The guided search verifies fewer nodes: what the heuristic is for.
    assert guided.tree.counts()["nodes"] < unguided.tree.counts()["nodes"]
