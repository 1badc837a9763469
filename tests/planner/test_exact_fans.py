"""What `exact` keeps of a fan, checked tangent by tangent against the field's own scalar
queries: each is a true tangent, leaves and reaches free boundary, and passes the disks
near the circle it leaves. The search would find the same paths if the check against those disks
let a tangent through (the deferred check of each tangent is the arbiter), so only this
catches one that stops working."""

import itertools
import math
import pickle

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from planner import Disk, Problem, exact, plan
from planner.budget import Budget
from planner.geometry import segment_distances
from planner.obstacles import ObstacleField
from tests.planner.test_exact_sight import jittered_lattice
from tests.strategies import problems

#: Points this close to the edge of a blocked arc [rad], or tangents this close to a disk's
#: reach (in units of the field's tolerance), may round either way.
EDGE = 1e-9
REACH_MARGIN = 2.0


def searched(problem):
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    search.run()
    return field, search


def blocked_deep_inside(field: ObstacleField, circle: int, angle: float) -> bool:
    return all(field.point_blocked(circle, angle + d) for d in (-EDGE, 0.0, EDGE))


def misfits(field: ObstacleField, search) -> list[str]:
    """Every kept tangent of every fan that is not what the fan promises."""
    centers, radii, tol = field.disks.centers, field.disks.radii, field.tol
    found = []
    for (origin, side), index in search.fan_index.items():
        fan = search.fans[index]
        c1 = field.start if origin < 0 else centers[origin]
        r1 = 0.0 if origin < 0 else radii[origin]
        for k in range(len(fan.circles)):
            circle, start, end = int(fan.circles[k]), fan.starts[k], fan.ends[k]
            name = f"{origin}/{side} -> {circle}/{fan.sides[k]}"
            c2 = field.goal if circle < 0 else centers[circle]
            r2 = 0.0 if circle < 0 else radii[circle]
            # A tangent: it touches both circles where it is perpendicular to their radii.
            along = end - start
            for centre, radius, point in ((c1, r1, start), (c2, r2, end)):
                scale = max(radius, 1.0)
                if abs(math.dist(point, centre) - radius) > 1e-9 * scale:
                    found.append(f"{name}: an end is off its circle")
                if radius > 0 and abs(np.dot(point - centre, along)) > 1e-9 * scale * max(
                    np.linalg.norm(along), 1.0
                ):
                    found.append(f"{name}: not tangent")
            if circle >= 0 and blocked_deep_inside(field, circle, fan.arrival_angles[k]):
                found.append(f"{name}: reaches a point inside another disk")
            if origin >= 0 and blocked_deep_inside(field, origin, fan.departure_angles[k]):
                found.append(f"{name}: leaves from a point inside another disk")
            # The disks surely among the LOCAL_DISKS nearest the centre it leaves.
            distance = np.hypot(*(centers - c1).T)
            near = np.ones(len(distance), dtype=bool)
            if len(distance) > exact.LOCAL_DISKS:
                nearest = np.partition(distance, exact.LOCAL_DISKS - 1)[exact.LOCAL_DISKS - 1]
                near = distance < nearest
            gap = segment_distances(start, end, centers[near]) - radii[near]
            if (gap < -REACH_MARGIN * tol).any():
                found.append(f"{name}: enters a disk near its start")
    return found


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_disks=40))
def test_every_tangent_a_fan_keeps_is_one_from_free_boundary_to_free_boundary(problem):
    field, search = searched(problem)
    assert misfits(field, search) == []


def test_the_fans_of_a_dense_field_are_sound():
    problem = jittered_lattice(8, (0.3, 0.5), seed=5)
    field, search = searched(problem)
    assert len(search.fans) > 5
    assert misfits(field, search) == []


def test_the_disks_within_a_distance_are_those_whatever_the_nearest_list_holds():
    # Many small disks round the origin, and one large disk further out whose edge comes
    # within the distance though its centre is beyond every disk of the nearest list.
    rng = np.random.default_rng(2)
    small = [Disk(tuple(rng.uniform(-1.5, 1.5, 2)), 0.05) for _ in range(40)]
    problem = Problem((-4, -4), (4, -4), (*small, Disk((3.5, 0), 1.5)), 0.0)
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    centre = np.zeros(2)
    reach = np.hypot(*(field.disks.centers - centre).T) - field.disks.radii
    for count in (5, 20, 60):
        nearest = search._nearest(centre, -1, count)
        for distance in (0.3, 1.0, 2.2, 2.6):
            expected = np.flatnonzero((reach <= distance) & field.alive)
            assert search._within(centre, distance, nearest).tolist() == expected.tolist()


def test_the_nearest_disks_are_the_nearest_and_complete_only_when_they_are_all():
    rng = np.random.default_rng(4)
    disks = [Disk(tuple(rng.uniform(-3, 3, 2)), 0.1) for _ in range(30)]
    field = ObstacleField(Problem((-4, -4), (4, 4), disks, 0.0))
    search = exact._Search(field, Budget.of(exact.Options()))
    n = len(field.disks.radii)
    for origin, centre in ((-1, field.start), (0, field.center(0))):
        others = [j for j in range(n) if j != origin]
        by_distance = sorted(others, key=lambda j: math.dist(field.center(j), centre))
        for count in (1, 5, n - 2, n - 1, n, n + 5):
            nearest = search._nearest(centre, origin, count)
            assert nearest.idx.tolist() == by_distance[: len(nearest.idx)]
            assert len(nearest.idx) >= min(count, len(others))
            assert nearest.complete == (len(nearest.idx) == len(others))


#: Disks round a circle of radius 0.5 at the origin, as (distance, radius, angle): a ring of
#: 24 overlapping disks 3 from it, all looked at for the sight; or 12 of them on its right
#: and 16 further ones, 5 from it, on its left, where the sight looks at the near twelve
#: first and finds the left open.
RINGS = {
    "closed": [(3.0, 0.45, math.radians(15 * k)) for k in range(24)],
    "near and far": [(3.0, 0.45, math.radians(-82.5 + 15 * k)) for k in range(12)]
    + [(5.0, 0.6, math.radians(95.625 + 11.25 * k)) for k in range(16)],
}


@pytest.mark.parametrize(
    ("ring", "shadow_disks", "hiding_disks"),
    [("closed", 30, 2), ("near and far", 12, 2), ("closed", 30, 32)],
)
def test_a_fan_inside_a_ring_of_disks_sees_the_goal_inside_it(ring, shadow_disks, hiding_disks):
    # The nearest disks shadow every direction within their distance (3) of the circle,
    # or the right half of them, and the further ones the rest. The goal, 2.55
    # from the centre between two of the near disks, is within that distance of the
    # circle: in sight. With enough hiding disks to cover every direction, their cover
    # alone gives the sight.
    disks = [Disk((d * math.cos(a), d * math.sin(a)), r) for d, r, a in RINGS[ring]]
    goal = (2.55 * math.cos(math.pi / 24), 2.55 * math.sin(math.pi / 24))
    problem = Problem((-1.0, -1.5), goal, (Disk((0, 0), 0.5), *disks), 0.0)
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    with pytest.MonkeyPatch.context() as patch:
        # The sight of a small world.
        patch.setattr(exact, "SIGHT_FROM_DISKS", 0)
        patch.setattr(exact, "SHADOW_DISKS", shadow_disks)
        patch.setattr(exact, "FAR_SHADOW_DISKS", 40)
        patch.setattr(exact, "HIDING_DISKS", hiding_disks)
        for side in (1, -1):
            _, goal_seen = search._targets(field.center(0), field.radius(0), side, 0)
            assert goal_seen
    assert plan(problem, "exact").found


def test_the_tree_of_a_plan_has_one_start_and_one_goal_where_they_are():
    problem = jittered_lattice(6, (0.3, 0.5), seed=1)
    tree = plan(problem, "exact").tree.graph
    kinds = [data["kind"] for _, data in tree.nodes(data=True)]
    assert kinds.count("start") == 1 and kinds.count("goal") == 1
    assert kinds.count("tangent") == len(kinds) - 2 > 0
    positions = {data["kind"]: data["pos"] for _, data in tree.nodes(data=True)}
    assert positions["start"] == pytest.approx(problem.start, abs=1e-12)
    assert positions["goal"] == pytest.approx(problem.goal, abs=1e-9)


def test_the_tree_of_a_plan_is_in_metres_each_edge_from_its_parent_to_its_node():
    problem = jittered_lattice(6, (0.3, 0.5), seed=1)
    result = plan(problem, "exact")
    tree = result.tree.graph
    for parent, node, data in tree.edges(data=True):
        segments = data["segments"]
        assert segments[0].start == pytest.approx(tree.nodes[parent]["pos"], abs=1e-9)
        assert segments[-1].end == pytest.approx(tree.nodes[node]["pos"], abs=1e-9)
        assert data["length"] == pytest.approx(sum(s.length for s in segments), rel=1e-12)
    goal = next(n for n, kind in tree.nodes(data="kind") if kind == "goal")
    start = next(n for n, kind in tree.nodes(data="kind") if kind == "start")
    way = nx.shortest_path(tree, start, goal)
    length = sum(tree.edges[a, b]["length"] for a, b in itertools.pairwise(way))
    assert length == pytest.approx(result.length, rel=1e-12)


def test_the_heuristic_is_the_straight_distance_to_the_goal_among_disks_of_one_size():
    problem = jittered_lattice(5, (0.3, 0.5), seed=4)
    field = ObstacleField(problem)
    search = exact._Search(field, Budget.of(exact.Options()))
    points = np.random.default_rng(0).uniform(-1, 1, (50, 2))
    expected = np.hypot(points[:, 0] - field.goal[0], points[:, 1] - field.goal[1])
    assert search._to_goal(points) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("options", [{}, {"max_nodes": 5}])
@pytest.mark.parametrize("seed", [1, 2])
def test_the_tree_of_a_plan_is_drawn_when_asked_for_and_has_the_size_it_said(seed, options):
    problem = jittered_lattice(6, (0.3, 0.5), seed=seed)
    result = plan(problem, "exact", **options)
    said = result.tree.counts()
    graph = result.tree.graph
    assert said == {"paths": int(result.found), "nodes": len(graph), "edges": graph.size()}
    assert result.tree.counts() == said
    # A pickled plan carries its tree's graph, drawn.
    again = pickle.loads(pickle.dumps(result))
    assert again.tree.counts() == said
    assert sorted(again.tree.graph.nodes) == sorted(graph.nodes)
    assert (result.cut is not None) == bool(options)


def test_the_tree_of_a_start_walled_in_is_the_start_alone():
    ring = [Disk((math.cos(a), math.sin(a)), 0.3) for a in np.arange(12) * math.pi / 6]
    result = plan(Problem((0, 0), (3, 0), ring), "exact")
    assert not result.found
    assert result.tree.counts() == {"paths": 0, "nodes": 1, "edges": 0}
    assert list(result.tree.graph.nodes(data="kind")) == [(0, "start")]


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_checking_tangents_when_pushed_finds_the_search_checking_them_when_popped(
    seed, monkeypatch
):
    # A small field checks the tangents it pushes all at once; a large one each as it is
    # popped. Both must pop the same nodes in the same order, so give the same plan.
    problem = jittered_lattice(7, (0.3, 0.5), seed=seed)
    eager = plan(problem, "exact")
    monkeypatch.setattr(ObstacleField, "tests_all_blockers", property(lambda field: False))
    lazy = plan(problem, "exact")
    assert eager.found and lazy.found
    assert eager.trajectory.length == lazy.trajectory.length
    assert eager.tree.counts() == lazy.tree.counts()
    assert eager.trajectory.segments == lazy.trajectory.segments
