"""`exact`'s sight pruning: the tangents it never generates, because the nearest disks
shadow them, change no path. Checked against the same search with pruning turned off."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from planner import Disk, Problem, exact, plan
from tests.strategies import problems


def plans_with_and_without_sight(problem: Problem, shadow_disks: int, far_shadow_disks: int):
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(exact, "SIGHT_FROM_DISKS", 0)
        patch.setattr(exact, "SHADOW_DISKS", shadow_disks)
        patch.setattr(exact, "FAR_SHADOW_DISKS", far_shadow_disks)
        pruned = plan(problem, "exact")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(exact, "SIGHT_FROM_DISKS", math.inf)
        full = plan(problem, "exact")
    return pruned, full


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_disks=40))
def test_sight_pruning_never_changes_the_shortest_path(problem):
    # Few shadowing disks leave directions open, which reaches the further stages too:
    # disks further out that shadow those, and every disk when they do not.
    for shadow_disks, far_shadow_disks in ((3, 12), (12, 30)):
        pruned, full = plans_with_and_without_sight(problem, shadow_disks, far_shadow_disks)
        assert pruned.found == full.found
        if full.found:
            assert pruned.length == pytest.approx(full.length, rel=1e-12)


@pytest.mark.parametrize(("shadow_disks", "far_shadow_disks"), [(4, 16), (20, 60), (160, 1280)])
def test_sight_pruning_keeps_the_way_through_a_dense_field(shadow_disks, far_shadow_disks):
    # A jittered lattice of touching and overlapping disks with gaps between some.
    rng = np.random.default_rng(7)
    disks = tuple(
        Disk((x + rng.uniform(-0.1, 0.1), y + rng.uniform(-0.1, 0.1)), rng.uniform(0.3, 0.5))
        for x in range(12)
        for y in range(12)
    )
    problem = Problem((-2, 5.5), (13, 5.5), disks, inflation=0.05)
    pruned, full = plans_with_and_without_sight(problem, shadow_disks, far_shadow_disks)
    assert full.found and pruned.found
    assert pruned.length == pytest.approx(full.length, rel=1e-12)
    assert pruned.tree.counts()["nodes"] <= full.tree.counts()["nodes"]


def test_open_directions_count_an_arc_that_wraps_past_a_full_turn():
    # [6.0, 7.5) wraps to 1.217 rad and covers the hole between [0.5, 0.6) and [1.1, 6.1).
    begin, width = np.array([6.0, 0.5, 1.1]), np.array([1.5, 0.1, 5.0])
    starts, ends = exact._open_directions(begin, width)
    assert starts.tolist() == [] and ends.tolist() == []
    starts, ends = exact._open_directions(np.array([0.5, 2.0]), np.array([1.0, 1.0]))
    assert starts == pytest.approx([1.5, 3.0], abs=1e-11)
    assert ends == pytest.approx([2.0, 0.5 + 2 * math.pi], abs=1e-11)


@pytest.mark.parametrize(
    ("phi", "width", "meets"),
    [(-1.832, 0.2314, True), (-1.832, 0.1, False), (3.0, 0.01, False), (-3.2, 0.2, True)],
)
def test_directions_meet_a_gap_whichever_turn_they_are_written_in(phi, width, meets):
    # The gap [4.6457, 4.7184] is [-1.6375, -1.5648] one turn down.
    gaps = (np.array([4.6457, 2.9]), np.array([4.7184, 2.95]))
    assert exact._in_gaps(np.array([phi]), np.array([width]), gaps).tolist() == [meets]
