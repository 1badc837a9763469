"""Example planner plugins for diffbot-testbed: `straight_line`, the smallest there is, and
`VISIBILITY`, a polygon visibility graph with options, a search tree and corners."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

import planner
from planner.geometry import segment_distances

__all__ = ["VISIBILITY", "VisibilityOptions", "straight_line", "visibility_graph"]

#: Distance [m] a line may reach into a disk and still count as touching it.
TOUCH = 1e-7


def _clear(problem: planner.Problem, p, q) -> bool:
    disks = problem.inflated_obstacles
    if not disks:
        return True
    centers = np.array([d.center for d in disks])
    radii = np.array([d.radius for d in disks])
    return bool((segment_distances(p, q, centers) >= radii - TOUCH).all())


def straight_line(problem: planner.Problem) -> planner.Trajectory | None:
    """The straight line from the start to the goal, if no inflated obstacle is in its way."""
    if not _clear(problem, problem.start, problem.goal):
        return None
    return planner.Trajectory([planner.Line(problem.start, problem.goal)])


@dataclass(frozen=True, slots=True)
class VisibilityOptions:
    """Options of `example:visibility`.

    Attributes
    ----------
    sides : int
        Sides of the polygon circumscribed about each inflated disk; more sides give
        shorter paths and a larger graph.
    """

    sides: int = 12

    def __post_init__(self) -> None:
        if isinstance(self.sides, bool) or not isinstance(self.sides, int) or self.sides < 3:
            raise planner.PlannerError(f"must be an integer >= 3, got {self.sides!r}", "sides")


def visibility_graph(problem: planner.Problem, sides: int) -> nx.Graph:
    """The visibility graph of the start, the goal and the corners of polygons of `sides`
    sides circumscribed about the inflated disks; corners inside another disk are left out."""
    disks = problem.inflated_obstacles
    points = [problem.start, problem.goal]
    angles = 2.0 * math.pi * (np.arange(sides) + 0.5) / sides
    for disk in disks:
        # A little beyond the circumscribed radius, so that polygon edges clear the disk.
        reach = disk.radius / math.cos(math.pi / sides) * (1 + 1e-9)
        ring = np.column_stack([np.cos(angles), np.sin(angles)])
        points.extend(map(tuple, np.asarray(disk.center) + reach * ring))
    inside = [any(d.signed_distance(p) < 0 for d in disks) for p in points]
    graph = nx.Graph()
    for i, p in enumerate(points):
        if i < 2 or not inside[i]:
            graph.add_node(i, pos=p)
    nodes = list(graph.nodes)
    for a, i in enumerate(nodes):
        for j in nodes[a + 1 :]:
            if _clear(problem, points[i], points[j]):
                graph.add_edge(i, j, length=math.dist(points[i], points[j]))
    return graph


def _solve(problem: planner.Problem, options: VisibilityOptions):
    """Shortest polyline in the visibility graph of polygons about the inflated disks."""
    graph = visibility_graph(problem, options.sides)
    tree = nx.DiGraph()
    tree.add_nodes_from(graph.nodes(data=True))
    try:
        route = nx.shortest_path(graph, 0, 1, weight="length")
    except nx.NetworkXNoPath:
        return None, planner.SearchTree(tree, paths=0)
    lines = []
    for i, j in itertools.pairwise(route):
        line = planner.Line(graph.nodes[i]["pos"], graph.nodes[j]["pos"])
        tree.add_edge(i, j, length=line.length, segments=(line,))
        lines.append(line)
    return planner.Trajectory(lines), planner.SearchTree(tree, paths=1)


VISIBILITY = planner.Method(
    _solve,
    VisibilityOptions,
    corners="stop-and-turn",
    description="Shortest polyline in a visibility graph of polygons about the disks (example)",
)
