"""`exact`'s sight pruning: the tangents it never generates, because the nearest disks
shadow them, change no path. Checked against the same search with pruning turned off."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from planner import Disk, Problem, exact, plan
from planner.budget import Budget
from planner.geometry import tangent_normals
from planner.obstacles import ObstacleField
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


def jittered_lattice(side: int, radii: tuple[float, float], seed: int) -> Problem:
    """A `side` x `side` lattice of disks 1 m apart, jittered, of radii in `radii`: they
    touch and overlap, with gaps between some; the start and goal lie on either side."""
    rng = np.random.default_rng(seed)
    disks = tuple(
        Disk((x + rng.uniform(-0.1, 0.1), y + rng.uniform(-0.1, 0.1)), rng.uniform(*radii))
        for x in range(side)
        for y in range(side)
    )
    middle = (side - 1) / 2
    return Problem((-2, middle), (side + 1, middle), disks, inflation=0.05)


@pytest.mark.parametrize(("shadow_disks", "far_shadow_disks"), [(4, 16), (20, 60), (160, 1280)])
def test_sight_pruning_keeps_the_way_through_a_dense_field(shadow_disks, far_shadow_disks):
    problem = jittered_lattice(12, (0.3, 0.5), seed=7)
    pruned, full = plans_with_and_without_sight(problem, shadow_disks, far_shadow_disks)
    assert full.found and pruned.found
    assert pruned.length == pytest.approx(full.length, rel=1e-12)
    assert pruned.tree.counts()["nodes"] <= full.tree.counts()["nodes"]


def unseen_tangents(
    problem: Problem, shadow_disks: int = 160, hiding_disks: int = exact.HIDING_DISKS
) -> tuple[int, list[str]]:
    """How many circles (and the goal) the fans of the large-world search leave out, as out
    of sight or hidden behind the nearest disks, and the tangents toward them that are free
    all the same."""
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    every = set(search.alive.tolist())
    unseen, free = 0, []
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(exact, "SIGHT_FROM_DISKS", 0)
        patch.setattr(exact, "SHADOW_DISKS", shadow_disks)
        patch.setattr(exact, "FAR_SHADOW_DISKS", 4 * shadow_disks)
        patch.setattr(exact, "HIDING_DISKS", hiding_disks)
        for origin, side in [(-1, 1)] + [(i, side) for i in sorted(every) for side in (1, -1)]:
            if origin < 0:
                center, radius = field.start, 0.0
            else:
                center, radius = field.center(origin), field.radius(origin)
            shown, goal_shown = search._targets(center, radius, side, origin)
            gone = every - set(shown.tolist()) - {origin}
            targets = [(field.center(j), field.radius(j), s) for j in gone for s in (1, -1)]
            if not goal_shown:
                targets.append((field.goal, 0.0, 1))
            unseen += len(gone) + (not goal_shown)
            for target, target_radius, target_side in targets:
                nx, ny, ok = tangent_normals(
                    center, radius, side, target, target_radius, target_side, field.tol
                )
                start = center - side * radius * np.array([nx, ny])
                end = np.asarray(target) - target_side * target_radius * np.array([nx, ny])
                if ok and field.segment_clear(start, end):
                    free.append(f"{origin}/{side} -> {target} on {target_side}")
    return unseen, free


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_disks=40))
def test_a_circle_a_fan_leaves_out_has_no_free_tangent_from_it(problem):
    # 12 shadowing disks leave directions open, which reaches every stage of the sight.
    for shadow_disks in (12, 160):
        _, free = unseen_tangents(problem, shadow_disks)
        assert free == []


def test_the_fans_of_a_dense_field_leave_out_most_circles_and_no_free_tangent():
    problem = jittered_lattice(10, (0.2, 0.35), seed=3)
    unseen, free = unseen_tangents(problem)
    assert free == []
    # 201 fans each see at most the other 100 circles and the goal.
    assert unseen > 0.5 * 201 * 100
    # Without the hiding disks, only the sight leaves circles out: far fewer.
    out_of_sight, _ = unseen_tangents(problem, hiding_disks=0)
    assert out_of_sight < 0.5 * unseen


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
