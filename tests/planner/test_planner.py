"""The three planning methods: analytic cases, property tests on random worlds, and an
independent check of `exact` against polygon visibility graphs built with shapely."""

import math
import re

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from planner import (
    METHODS,
    Disk,
    InvalidProblemError,
    PlannerError,
    PlanStatus,
    Problem,
    UnknownMethodError,
    plan,
)
from tests.strategies import problems


@pytest.mark.parametrize("method", METHODS)
def test_a_clear_line_is_the_straight_distance(method):
    result = plan(Problem((0, 0), (3, 4), (Disk((5, 5), 0.5),), inflation=0.1), method)
    assert result.status is PlanStatus.FOUND
    assert result.length == pytest.approx(5.0, abs=1e-12)
    assert len(result.trajectory.segments) == 1


@pytest.mark.parametrize("method", ["tangent-graph", "exact"])
@pytest.mark.parametrize(("d", "radius"), [(3.0, 1.0), (2.0, 1.9), (10.0, 0.1)])
def test_one_disk_midway_gives_the_closed_form_length(method, d, radius):
    # The inflated disk of radius R sits midway between start and goal, each d away.
    problem = Problem((-d, 0), (d, 0), (Disk((0, 0), radius - 0.05),), inflation=0.05)
    expected = 2 * math.sqrt(d * d - radius**2) + radius * (math.pi - 2 * math.acos(radius / d))
    assert plan(problem, method).length == pytest.approx(expected, rel=1e-12)


def test_shortest_distance_pays_for_its_turning_arcs():
    problem = Problem((-3, 0), (3, 0), (Disk((0, 0), 0.8),), inflation=0.2)
    tangent = plan(problem, "tangent-graph")
    turning = plan(problem, "shortest-distance", turn_radius=0.3)
    assert turning.length > tangent.length
    radii = sorted({round(s.radius, 9) for s in turning.trajectory.segments if hasattr(s, "sweep")})
    assert radii == [0.3, 1.0]


def ring(center, radius, count, disk_radius):
    return tuple(
        Disk((center[0] + radius * math.cos(a), center[1] + radius * math.sin(a)), disk_radius)
        for a in np.linspace(0, 2 * math.pi, count, endpoint=False)
    )


@pytest.mark.parametrize("method", METHODS)
def test_a_goal_walled_in_by_overlapping_disks_has_no_path(method):
    problem = Problem((-5, 0), (0, 0), ring((0, 0), 2.0, 12, 0.5), inflation=0.1)
    result = plan(problem, method)
    assert result.status is PlanStatus.NO_PATH
    assert result.trajectory is None and result.length == math.inf


@pytest.mark.parametrize("method", METHODS)
def test_a_line_through_the_touching_point_of_two_disks_is_blocked(method):
    wall = (Disk((0, -1), 1.0), Disk((0, 1), 1.0), Disk((0, 3), 1.0), Disk((0, -3), 1.0))
    result = plan(Problem((-3, 0), (3, 0), wall), method)
    assert result.found
    assert result.length > 6.0 + 1.0  # it goes around the wall, not through the pinch


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("offset", [0.0, 1e-4, 5e-4, 1e-3])
def test_an_arc_along_a_disk_does_not_slip_through_its_touching_point(method, offset):
    # Unit disks touching at (1, 0); start and goal straight above and below the pinch,
    # `offset` to its left, so that hugging the left disk through the pinch (length about
    # 4) would be shortest. The walk along the left disk stops about 5e-4 rad before the
    # pinch: the way must go around that disk's far side instead, which `exact` finds and
    # the paper's heuristics may beat by nothing.
    start, goal = (1.0 - offset, 2.0), (1.0 - offset, -2.0)
    result = plan(Problem(start, goal, (Disk((0, 0), 1.0), Disk((2, 0), 1.0))), method)
    distance = math.hypot(*start)
    tangent_angle = math.atan2(start[1], start[0]) + math.acos(1.0 / distance)
    around = 2.0 * math.sqrt(distance**2 - 1.0) + 2.0 * (math.pi - tangent_angle)
    assert result.found
    assert result.length > around * (1.0 - 1e-9)
    if method == "exact":
        assert result.length == pytest.approx(around, rel=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_a_gap_in_a_wall_of_overlapping_disks_is_found(method):
    wall = tuple(Disk((0, y), 0.3) for y in np.arange(-3, 3.01, 0.4) if abs(y) > 0.5)
    result = plan(Problem((-2, 0.2), (2, -0.2), wall, inflation=0.05), method)
    assert result.found
    assert result.length < 4.5  # through the gap, not around a 6 m wall


def test_start_inside_an_inflated_obstacle_names_it():
    with pytest.raises(InvalidProblemError, match=r"start: lies .* inside obstacles\[1\]"):
        Problem((1, 0), (5, 0), (Disk((9, 9), 1), Disk((1.2, 0), 0.3)), inflation=0.1)


def test_unknown_method_and_option_are_refused_with_the_choices():
    problem = Problem((0, 0), (1, 0))
    with pytest.raises(UnknownMethodError, match="choose one of tangent-graph, shortest-distance"):
        plan(problem, "a-star")
    with pytest.raises(PlannerError, match="unknown option 'turning'"):
        plan(problem, "exact", turning=0.3)
    with pytest.raises(PlannerError, match="turn_radius: must be finite and > 0"):
        plan(problem, "shortest-distance", turn_radius=-1)


def test_plan_does_not_mutate_the_problem_and_is_deterministic():
    problem = Problem((-4, 0.1), (4, -0.2), ring((0, 0), 1.5, 7, 0.6), inflation=0.15)
    before = repr(problem)
    first = [plan(problem, m).to_json() for m in METHODS]
    second = [plan(problem, m).to_json() for m in METHODS]
    for a, b in zip(first, second, strict=True):
        a.pop("plan_time_s"), b.pop("plan_time_s")
        assert a == b
    assert repr(problem) == before


def _clearance(problem, trajectory):
    poses = trajectory.sample(0.002)[:, :2]
    disks = problem.inflated_obstacles
    if not disks:
        return math.inf
    centers = np.array([d.center for d in disks])
    radii = np.array([d.radius for d in disks])
    gaps = np.hypot(*(poses[:, None, :] - centers[None]).transpose(2, 0, 1)) - radii
    return gaps.min()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(), st.floats(0.02, 1.0))
def test_every_method_returns_a_g1_collision_free_path_and_exact_is_shortest(problem, turn_radius):
    results = {m: plan(problem, m, turn_radius=turn_radius) for m in METHODS}
    exact = results["exact"]
    for method, result in results.items():
        if not result.found:
            continue
        assert exact.found, f"{method} found a path that exact missed"
        trajectory = result.trajectory
        assert trajectory.start == pytest.approx(problem.start, abs=1e-9)
        assert trajectory.end == pytest.approx(problem.goal, abs=1e-9)
        assert trajectory.is_g1(), (method, trajectory.g1_gaps())
        assert _clearance(problem, trajectory) >= -1e-6, method
        assert exact.length <= result.length + 1e-9, method
        assert result.length == pytest.approx(trajectory.length)


# ---- exact against an independent computation ------------------------------------------


def _polygon_shortest_path(problem, sides: int, circumscribed: bool) -> float:
    """Shortest path around the disks drawn as regular polygons, by a visibility graph."""
    scale = 1 / math.cos(math.pi / sides) if circumscribed else 1.0
    polygons = [
        Polygon(
            [
                (
                    d.center[0] + scale * d.radius * math.cos(a),
                    d.center[1] + scale * d.radius * math.sin(a),
                )
                for a in np.linspace(0, 2 * math.pi, sides, endpoint=False)
            ]
        )
        for d in problem.inflated_obstacles
    ]
    union = shapely.unary_union(polygons)
    start, goal = Point(problem.start), Point(problem.goal)
    if union.contains(start) or union.contains(goal):
        return math.inf
    corners = [problem.start, problem.goal]
    for geom in getattr(union, "geoms", [union]):
        if geom.is_empty:
            continue
        corners += list(geom.exterior.coords)[:-1]
        for ring_ in geom.interiors:
            corners += list(ring_.coords)[:-1]
    points = np.array(corners)
    i, j = np.triu_indices(len(points), k=1)
    lines = shapely.linestrings(np.stack([points[i], points[j]], axis=1))
    if union.is_empty:
        visible = np.ones(len(i), dtype=bool)
    else:
        visible = ~shapely.relate_pattern(lines, union, "T********")
    graph = nx.Graph()
    lengths = np.hypot(*(points[i] - points[j]).T)
    for a, b, length in zip(i[visible], j[visible], lengths[visible], strict=True):
        graph.add_edge(int(a), int(b), weight=float(length))
    try:
        return nx.dijkstra_path_length(graph, 0, 1)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return math.inf


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems(max_disks=4))
def test_exact_lies_between_inscribed_and_circumscribed_polygon_paths(problem):
    sides = 48
    lower = _polygon_shortest_path(problem, sides, circumscribed=False)
    upper = _polygon_shortest_path(problem, sides, circumscribed=True)
    exact = plan(problem, "exact")
    if exact.found:
        assert lower <= exact.length + 1e-7
        assert exact.length <= upper + 1e-7
    else:
        assert upper == math.inf


def test_exact_matches_polygon_bounds_on_a_hand_made_maze():
    problem = Problem(
        (-4, -3),
        (4, 3),
        (*ring((0, 0), 2.2, 9, 0.55)[1:], Disk((-2, 2), 0.8), Disk((2.5, -2), 1.0)),
        inflation=0.1,
    )
    exact = plan(problem, "exact").length
    assert _polygon_shortest_path(problem, 64, False) <= exact + 1e-9
    assert exact <= _polygon_shortest_path(problem, 64, True) + 1e-9
    assert LineString([problem.start, problem.goal]).length < exact


def test_a_tree_cut_at_its_size_bound_says_so():
    problem = Problem((-4, 0.1), (4, -0.2), ring((0, 0), 1.5, 7, 0.6), inflation=0.15)
    full = plan(problem, "tangent-graph")
    cut = plan(problem, "tangent-graph", max_nodes=3)
    assert not full.tree.truncated and full.to_json()["tree"]["truncated"] is False
    assert cut.tree.truncated and cut.tree.nodes <= 3
    assert cut.to_json()["tree"]["truncated"] is True


@pytest.mark.parametrize("overlap", [0.0, 0.5e-7, 1e-7, 1.5e-7, 2e-7, 2.5e-7, 1e-6])
@pytest.mark.parametrize("method", METHODS)
def test_disks_that_barely_overlap_are_a_wall(method, overlap):
    c = 1 - overlap / 2
    result = plan(Problem((0, 5), (0, -5), (Disk((-c, 0), 1.0), Disk((c, 0), 1.0))), method)
    assert result.found
    assert result.length > 10.5  # around the pair, never through the lens between them


def test_shortest_distance_never_teleports_onto_an_obstacle_off_its_line():
    # A turn retried onto an obstacle that is not on the line used to end far from it.
    five = tuple(
        Disk((2 * math.cos(a), 2 * math.sin(a)), 1.0) for a in np.arange(1, 6) * math.pi / 3
    )
    problem = Problem((0, 0), (-4, -3.2), five)
    result = plan(problem, "shortest-distance", turn_radius=0.05)
    assert result.found, "the ring is open towards +x: there is a way out"
    trajectory = result.trajectory
    assert trajectory.is_g1(), trajectory.g1_gaps()
    assert trajectory.start == pytest.approx(problem.start, abs=1e-9)
    assert trajectory.end == pytest.approx(problem.goal, abs=1e-9)
    assert _clearance(problem, trajectory) >= -1e-9
    # A path of the tree, never shorter than the shortest, which shapely bounds independently.
    assert _polygon_shortest_path(problem, 96, circumscribed=False) - 1e-7 <= result.length


# The tangent from the ring's centre to each of its disks lands exactly on a pinch where two
# disks touch, and a point within tolerance of a neighbour counts as on its edge: unless the
# pinch's other disk is aimed at too, both paper methods leave through the far side of the
# ring (13.3 m instead of 9.37 m).
@pytest.mark.parametrize("method", ["tangent-graph", "shortest-distance"])
def test_the_paper_methods_find_the_way_out_of_a_ring_of_touching_disks(method):
    five = tuple(
        Disk((2 * math.cos(a), 2 * math.sin(a)), 1.0) for a in np.arange(1, 6) * math.pi / 3
    )
    problem = Problem((0, 0), (-4, -3.2), five)
    result = plan(problem, method, turn_radius=0.05)
    lower = _polygon_shortest_path(problem, 96, circumscribed=False)
    upper = _polygon_shortest_path(problem, 96, circumscribed=True)
    assert lower - 1e-7 <= result.length <= upper + 1e-7


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(("start", "goal"), [((1, 0), (-3, 0)), ((3, 0), (-1, 0))])
def test_a_start_or_goal_touching_an_inflated_obstacle_is_planned_from(method, start, goal):
    result = plan(Problem(start, goal, (Disk((0, 0), 1.0),)), method)
    assert result.found and result.trajectory.is_g1()
    # Along the unit circle to the tangent toward the far point 3 m from its centre.
    closed_form = math.pi / 2 + math.asin(1 / 3) + math.sqrt(8)
    if method == "shortest-distance":
        assert result.length >= closed_form - 1e-9
    else:
        assert result.length == pytest.approx(closed_form, rel=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_a_disk_touching_another_from_inside_does_not_cut_its_boundary(method):
    outer = Problem((-0.8, 2), (-0.8, -2), (Disk((0, 0), 1.0),))
    nested = Problem((-0.8, 2), (-0.8, -2), (Disk((0, 0), 1.0), Disk((-0.5, 0), 0.5)))
    assert plan(nested, method).length == pytest.approx(plan(outer, method).length, rel=1e-9)


@pytest.mark.parametrize("method", ["tangent-graph", "shortest-distance"])
def test_a_chain_of_disks_is_passed_by_aiming_from_further_back(method):
    # Only the tangent from the start straight to the big disk gets round the chain.
    chain = (Disk((2, 0), 1.0), Disk((0, 0), 0.5), Disk((1, 0), 0.5))
    result = plan(Problem((-5, 0), (5, 0.3), chain), method)
    assert result.found and result.trajectory.is_g1()
    assert result.length >= plan(Problem((-5, 0), (5, 0.3), chain), "exact").length - 1e-9


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"obstacles": None}, "obstacles: expected a sequence of Disk"),
        ({"obstacles": Disk((5, 5), 1)}, "obstacles: expected a sequence of Disk"),
        ({"inflation": "abc"}, "inflation: expected a number, got 'abc'"),
        ({"inflation": True}, "inflation: expected a number, got True"),
        ({"start": "12"}, "start: expected a point"),
        ({"start": {1: 0, 2: 0}}, "start: expected a point"),
        ({"goal": (1, math.nan)}, "goal: must be finite, got nan"),
    ],
)
def test_malformed_problems_are_refused_naming_the_field(arguments, message):
    with pytest.raises(InvalidProblemError, match=re.escape(message)):
        Problem(**{"start": (0, 0), "goal": (3, 0), **arguments})


def test_a_disk_names_the_field_that_is_wrong():
    with pytest.raises(InvalidProblemError, match=r"disk\.radius: must be finite, got nan"):
        Disk((0, 0), math.nan)
    with pytest.raises(InvalidProblemError, match=r"disk\.center: expected a point"):
        Disk("12", 1.0)


@pytest.mark.parametrize("offset", [0.0, 1e-7, 1e-6, 1e-4, 4e-4])
@pytest.mark.parametrize("method", METHODS)
def test_near_duplicate_disks_are_planned_around_as_one(method, offset):
    single = plan(Problem((-3, 0), (3, 0), (Disk((0, 0), 1.0),)), method).length
    pair = plan(Problem((-3, 0), (3, 0), (Disk((0, 0), 1.0), Disk((offset, 0), 1.0))), method)
    assert pair.found and pair.trajectory.is_g1()
    assert single <= pair.length <= single + 2 * offset + 1e-9
