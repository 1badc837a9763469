"""The `exact` method: the globally shortest path in the full tangent graph of the inflated disks.

The graph's nodes are tangent points with a direction of travel around their circle, so every
path in it is G1 by construction. Its edges (an arc along a circle, then a tangent line) are
never built in full: that would be O(n²) tangents each checked against n disks. Instead A*
with the Euclidean distance to the goal (consistent, so the result is still optimal) expands
only promising nodes, and the collision check of a tangent is deferred until its far end is
popped. All edges into a node share that node's tangent line, so one failed check removes the
node for good and laziness costs no optimality.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from planner.geometry import tangent_segment
from planner.obstacles import ObstacleField
from planner.problem import Problem, SearchTree
from planner.trajectory import Line, Trajectory

__all__ = ["Options", "solve"]

SIDES = (1, -1)


@dataclass(frozen=True, slots=True)
class Options:
    """The exact method takes no parameters."""


@dataclass(slots=True)
class _Fan:
    """Every tangent leaving one circle on one side (or leaving the start), unchecked."""

    node_ids: np.ndarray
    circles: np.ndarray
    sides: np.ndarray
    departure_angles: np.ndarray
    arrival_angles: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    lengths: np.ndarray
    to_goal: np.ndarray


class _Search:
    def __init__(self, field: ObstacleField, start, goal) -> None:
        self.field = field
        self.start = np.asarray(start, dtype=float)
        self.goal = np.asarray(goal, dtype=float)
        n = len(field)
        self.n = n
        self.base = 4 * n * n
        self.goal_direct = self.base + 4 * n
        self.start_id = self.goal_direct + 1
        size = self.start_id + 1
        self.g_best = np.full(size, np.inf)
        self.closed = np.zeros(size, dtype=bool)
        self.parent: dict[int, tuple[int, float]] = {}
        self.where: dict[int, tuple[_Fan, int]] = {}
        self.fans: dict[tuple[int, int], _Fan] = {}
        self.expanded = 0

    # Node ids: an arrival on circle k side sk by the tangent from circle i side si is
    # ((i*2 + si)*n + k)*2 + sk; from the start, base + 2k + sk; the goal reached from
    # circle j side s, base + 2n + 2j + s; the goal reached directly, goal_direct.

    def is_goal(self, node: int) -> bool:
        return self.base + 2 * self.n <= node <= self.goal_direct

    def _fan(self, origin: int, side: int) -> _Fan:
        key = (origin, side)
        fan = self.fans.get(key)
        if fan is not None:
            return fan
        field, n = self.field, self.n
        others = np.flatnonzero(field.alive)
        if origin >= 0:
            others = others[others != origin]
        circles = np.repeat(others, 2)
        sides = np.tile(np.array(SIDES), len(others))
        side_index = (sides == -1).astype(int)
        if origin >= 0:
            c1, r1 = field.center(origin), field.radius(origin)
            ids = (((origin * 2 + (side == -1)) * n + circles) * 2 + side_index).astype(np.int64)
        else:
            c1, r1 = self.start, 0.0
            ids = self.base + circles * 2 + side_index
        p1, p2, ok = tangent_segment(
            c1, r1, side, field.disks.centers[circles], field.disks.radii[circles], sides
        )
        arrival = field.angles_of(circles, p2)
        ok &= ~field.boundary_blocked(circles, arrival)
        if origin >= 0:
            departure = field.angles_of(np.full(len(circles), origin), p1)
            ok &= ~field.boundary_blocked(np.full(len(circles), origin), departure)
        else:
            departure = np.zeros(len(circles))
        # The tangent to the goal, then the whole fan filtered by what exists.
        g1, _, g_ok = tangent_segment(c1, r1, side, self.goal, 0.0, 1)
        goal_id = self.goal_direct if origin < 0 else self.base + 2 * n + origin * 2 + (side == -1)
        goal_departure = field.angle_of(origin, g1) if origin >= 0 else 0.0
        if origin >= 0 and g_ok:
            g_ok = not field.boundary_blocked([origin], [goal_departure])[0]
        keep = np.flatnonzero(ok)
        fan = _Fan(
            node_ids=np.append(ids[keep], goal_id),
            circles=np.append(circles[keep], -1),
            sides=np.append(sides[keep], 0),
            departure_angles=np.append(departure[keep], goal_departure),
            arrival_angles=np.append(arrival[keep], 0.0),
            starts=np.vstack([p1[keep], g1[None]]),
            ends=np.vstack([p2[keep], self.goal[None]]),
            lengths=np.append(np.hypot(*(p2[keep] - p1[keep]).T), math.dist(g1, self.goal)),
            to_goal=np.append(np.hypot(*(p2[keep] - self.goal).T), 0.0),
        )
        if not g_ok:
            for name in ("node_ids", "circles", "sides", "departure_angles", "arrival_angles"):
                setattr(fan, name, getattr(fan, name)[:-1])
            for name in ("starts", "ends", "lengths", "to_goal"):
                setattr(fan, name, getattr(fan, name)[:-1])
        self.fans[key] = fan
        return fan

    def _expand(self, node: int, heap: list) -> None:
        self.expanded += 1
        g = self.g_best[node]
        if node == self.start_id:
            fan = self._fan(-1, 1)
            sweep = np.zeros(len(fan.node_ids))
            radius = 0.0
        else:
            arrival_fan, index = self.where[node]
            circle = int(arrival_fan.circles[index])
            side = int(arrival_fan.sides[index])
            angle = float(arrival_fan.arrival_angles[index])
            fan = self._fan(circle, side)
            sweep = self.field.sweep_between(angle, fan.departure_angles, side)
            radius = self.field.radius(circle)
            reachable = sweep <= self.field.free_sweep(circle, angle, side) + 1e-12
        cost = g + radius * sweep + fan.lengths
        improves = cost < self.g_best[fan.node_ids] - 1e-12
        improves &= ~self.closed[fan.node_ids]
        if node != self.start_id:
            improves &= reachable
        for k in np.flatnonzero(improves):
            target = int(fan.node_ids[k])
            self.g_best[target] = cost[k]
            self.parent[target] = (node, float(sweep[k]))
            self.where[target] = (fan, int(k))
            heapq.heappush(heap, (float(cost[k] + fan.to_goal[k]), float(cost[k]), target))

    def run(self) -> int | None:
        """Search; the goal node reached, or None."""
        self.g_best[self.start_id] = 0.0
        heap: list = []
        self._expand(self.start_id, heap)
        while heap:
            _, g, node = heapq.heappop(heap)
            if self.closed[node] or g > self.g_best[node]:
                continue
            self.closed[node] = True
            fan, index = self.where[node]
            if not self.field.segment_clear(fan.starts[index], fan.ends[index]):
                del self.parent[node]
                continue
            if self.is_goal(node):
                return node
            self._expand(node, heap)
        return None

    # ---- results ------------------------------------------------------------------------

    def _edge_segments(self, node: int) -> list:
        parent, sweep = self.parent[node]
        fan, index = self.where[node]
        segments = []
        if parent != self.start_id and sweep > 0:
            parent_fan, parent_index = self.where[parent]
            circle = int(parent_fan.circles[parent_index])
            side = int(parent_fan.sides[parent_index])
            angle = float(parent_fan.arrival_angles[parent_index])
            segments.append(self.field.arc(circle, angle, side * sweep))
        start, end = fan.starts[index], fan.ends[index]
        if math.dist(start, end) > 0:
            segments.append(Line(start, end))
        return segments

    def trajectory(self, goal_node: int) -> Trajectory:
        chain = [goal_node]
        while self.parent[chain[-1]][0] != self.start_id:
            chain.append(self.parent[chain[-1]][0])
        segments = [seg for node in reversed(chain) for seg in self._edge_segments(node)]
        return Trajectory.from_segments(segments)

    def tree(self, found: bool) -> SearchTree:
        graph = nx.DiGraph()
        graph.add_node(self.start_id, pos=tuple(self.start), kind="start")
        for node in self.parent:
            if not self.closed[node]:
                continue
            fan, index = self.where[node]
            kind = "goal" if self.is_goal(node) else "tangent"
            graph.add_node(node, pos=tuple(fan.ends[index]), kind=kind)
        for node in list(graph.nodes):
            if node == self.start_id:
                continue
            segments = tuple(self._edge_segments(node))
            parent = self.parent[node][0]
            if parent in graph:
                graph.add_edge(
                    parent, node, segments=segments, length=sum(s.length for s in segments)
                )
        return SearchTree(graph=graph, paths=1 if found else 0)


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest collision-free path for `problem`; None when the goal is unreachable."""
    search = _Search(ObstacleField(problem), problem.start, problem.goal)
    goal_node = search.run()
    if goal_node is None:
        return None, search.tree(found=False)
    return search.trajectory(goal_node), search.tree(found=True)
