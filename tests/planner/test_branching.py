"""The paper methods' tree of paths: cases that random worlds once found, and the tree
builder's own rules (the shorter of two branches, where a stopped walk goes)."""

import dataclasses
import math

import pytest

from planner import Disk, Line, PlanStatus, Problem, check_trajectory, plan
from planner._boundary import Walk
from planner._branching import (
    GOAL,
    START,
    Exit,
    Fate,
    Origin,
    Tangent,
    TreeBuilder,
    Verdict,
    _fate,
    tangent_branch,
)
from planner.budget import Budget
from planner.obstacles import ObstacleField
from planner.tangent_graph import Options as TangentGraphOptions


@pytest.mark.parametrize("method", ["tangent-graph", "shortest-distance"])
def test_a_turn_that_only_leaves_the_bounds_is_no_way_and_no_error(method):
    # The turn off the line onto the disk leaves the bounds and enters no disk: there was no
    # obstacle to aim at instead, and shortest-distance raised.
    problem = Problem(
        (0.0, -1.0),
        (-2.0, -1.125),
        (Disk((-1.25, -1.75), 0.75),),
        inflation=0.15625,
        bounds=(-3.0, -1.5, 3.0, 1.5),
    )
    result = plan(problem, method)
    assert result.status is PlanStatus.FOUND
    assert check_trajectory(problem, result.trajectory, 1e-6) == []


def builder_of(problem: Problem) -> TreeBuilder:
    return TreeBuilder(ObstacleField(problem), Budget.of(TangentGraphOptions()))


@pytest.mark.parametrize("lengths", [(2.0, 1.0), (1.0, 2.0)])
def test_of_two_branches_into_one_node_the_tree_keeps_the_shorter(lengths):
    builder = builder_of(Problem((-3, 0), (3, 0), (Disk((0, 0), 1),)))
    start = builder.origins[START]
    for length in lengths:
        line = Line(tuple(builder.field.start), (builder.field.start[0], length))
        assert builder.add_edge(start, "there", [line], (0, 1, 0.5 * math.pi))
    assert builder.graph.edges[START, "there"]["length"] == pytest.approx(1.0)
    assert builder.graph.number_of_edges() == 1


def test_a_branch_that_cannot_walk_on_moves_to_the_neighbour_it_runs_into():
    # Unit disks 1.5 apart cross at 41.4 degrees on the first. Walking clockwise from 60
    # degrees runs into the second there, short of both the tangent toward the goal below
    # and the outer tangent onto the second at the top (90 degrees): the branch moves on.
    builder = builder_of(Problem((-3, 3), (0, -4), (Disk((0, 0), 1), Disk((1.5, 0), 1))))
    fate = builder.landing(0, -1, math.radians(60))
    assert (fate.verdict, fate.other) == (Verdict.MOVES, 1)
    # Walking counter-clockwise from there reaches the top tangent: it lands.
    assert builder.landing(0, 1, math.radians(60)).verdict is Verdict.LANDS


def test_a_branch_whose_walk_ends_at_a_wall_lands():
    # The field's top wall cuts the disk 30 degrees above its right side; nothing else
    # stops the walk, and no neighbour is there to move to.
    problem = Problem((-2.5, -0.5), (-1.5, 1.5), (Disk((0, 1.5), 1),), 0.0, (-3, -1, 3, 2))
    builder = builder_of(problem)
    assert builder.table.walk(0, -0.5 * math.pi, 1).blocker == -1
    assert builder.landing(0, 1, -0.5 * math.pi).verdict is Verdict.LANDS


@pytest.mark.parametrize("value_type", [Fate, Tangent, Exit, Origin])
def test_the_branches_values_are_frozen_with_slots(value_type):
    fields = {f.name: f for f in dataclasses.fields(value_type)}
    sample = value_type(**{name: 0 for name in fields})
    assert not hasattr(sample, "__dict__")
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(sample, next(iter(fields)), 1)


def test_a_tangent_arriving_inside_a_neighbour_moves_to_it_and_beyond_a_wall_fails():
    # Disk 1 overlaps disk 0 on its right; the top wall cuts disk 0's top.
    problem = Problem(
        (-2.5, -0.5), (2.5, -0.5), (Disk((0, 0.5), 1), Disk((1.5, 0.5), 1)), 0.0, (-3, -1, 3, 1.2)
    )
    builder = builder_of(problem)
    field = builder.field
    start = field.frame.to_frame([-2.5, -0.5])
    inside_neighbour, beyond_wall = 0.0, 0.5 * math.pi
    cases = ((inside_neighbour, Verdict.MOVES, 1), (beyond_wall, Verdict.FAILS, -1))
    for angle, verdict, other in cases:
        p2 = field.point_on(0, angle)
        fate = _fate(builder, 0, 1, start, p2, angle)
        assert (fate.verdict, fate.other) == (verdict, other)


@pytest.mark.parametrize(("free", "added"), [(0.3, False), (0.7, True)])
def test_a_branch_walks_no_further_than_its_boundary_is_free(free, added):
    # A branch on circle 0, half a radian (walking clockwise) before where its tangent to
    # disk 1 leaves: it takes that tangent only if its walk is free that far.
    builder = builder_of(Problem((-3, 0), (6, 0), (Disk((0, 0), 1), Disk((4, 1.5), 1))))
    departure = builder.tangent(Origin("probe", None, 0, -1), 1, -1).departure
    angle = departure + 0.5
    point = builder.field.point_on(0, angle)
    origin = Origin("here", point, 0, -1, angle, Walk(free, -1))
    assert tangent_branch(builder, origin, 1, -1) is added
    assert (("tangent", origin.node_id, 1, -1) in builder.graph) is added


def test_a_split_aims_at_the_blocker_and_at_the_pinchs_other_disk_even_disk_0():
    aimed = []
    fate = Fate(Verdict.SPLITS, 2, 0)
    added = fate.follow(1, lambda other, side: aimed.append((other, side)) or other == 2, None)
    assert added
    assert sorted(aimed) == [(0, -1), (0, 1), (2, -1), (2, 1)]


def test_a_branch_keeps_no_segment_of_zero_length():
    builder = builder_of(Problem((-3, 0), (3, 0), (Disk((0, 0), 1),)))
    start = builder.origins[START]
    here = tuple(builder.field.start)
    segments = [Line(here, here), Line(here, (here[0], here[1] + 1.0))]
    assert builder.add_edge(start, "there", segments, (0, 1, 0.5 * math.pi))
    assert len(builder.graph.edges[START, "there"]["segments"]) == 1


def test_a_full_tree_drops_a_branch_to_a_new_node_and_says_so():
    field = ObstacleField(Problem((-3, 0), (3, 0), (Disk((0, 0), 1),)))
    builder = TreeBuilder(field, Budget.of(TangentGraphOptions(max_nodes=2)))
    start = builder.origins[START]
    line = Line(tuple(field.start), tuple(field.goal))
    assert not builder.add_edge(start, "there", [line], (0, 1, 0.5 * math.pi))
    assert builder.truncated and "there" not in builder.graph
    # A branch into a node the tree has is still taken.
    assert builder.add_edge(start, GOAL, [line])


def test_the_paths_of_a_tree_are_counted_once_each():
    builder = builder_of(Problem((-3, 0), (3, 0), (Disk((0, 0), 1),)))
    for u, v in [(START, "a"), (START, "b"), ("a", "b"), ("a", GOAL), ("b", GOAL), ("b", "c")]:
        builder.graph.add_edge(u, v)
    # start-a-goal, start-b-goal, start-a-b-goal.
    assert builder.count_paths() == 3
