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
from scipy.spatial import cKDTree

from planner.geometry import segments_enter_disks, tangent_segment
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
    """Every tangent leaving one circle on one side (or leaving the start), not yet checked
    against distant disks. Row k is the tangent to node ``node_ids[k]``."""

    node_ids: np.ndarray
    circles: np.ndarray
    sides: np.ndarray
    departure_angles: np.ndarray
    arrival_angles: np.ndarray
    starts: np.ndarray
    ends: np.ndarray
    lengths: np.ndarray
    to_goal: np.ndarray


#: Tangents are checked at once against the disks nearest both their ends; most blocked
#: tangents are blocked there, and the rest are checked lazily when popped.
LOCAL_DISKS = 8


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
        # Per node, the best edge found so far: the node it comes from, the sweep of its arc
        # [rad], and the fan row that holds its tangent. Only entries with a finite g_best
        # are meaningful, so the arrays are left uninitialised.
        self.parent = np.empty(size, dtype=np.int64)
        self.parent_sweep = np.empty(size)
        self.fan_of = np.empty(size, dtype=np.int32)
        self.row_of = np.empty(size, dtype=np.int32)
        self.fans: list[_Fan] = []
        self.fan_index: dict[tuple[int, int], int] = {}
        self.expanded = 0
        self.neighbours = self._nearest_disks()
        # Every tangent a fan may hold: to both sides of every live circle, then the goal
        # (a circle of radius 0, row -1, circle -1).
        alive = np.flatnonzero(field.alive)
        self.targets = np.append(np.repeat(alive, 2), -1)
        self.target_sides = np.append(np.tile(np.array(SIDES), len(alive)), 1)
        self.target_centers = np.append(field.disks.centers[self.targets[:-1]], self.goal[None], 0)
        self.target_radii = np.append(field.disks.radii[self.targets[:-1]], 0.0)

    def _nearest_disks(self) -> np.ndarray:
        if self.n == 0:
            return np.empty((0, 0), dtype=int)
        self.kdtree = cKDTree(self.field.disks.centers)
        k = min(LOCAL_DISKS, self.n)
        _, idx = self.kdtree.query(self.field.disks.centers, k=k)
        return np.asarray(idx).reshape(self.n, k)

    # Node ids: an arrival on circle k side sk by the tangent from circle i side si is
    # ((i*2 + si)*n + k)*2 + sk; from the start, base + 2k + sk; the goal reached from
    # circle j side s, base + 2n + 2j + s; the goal reached directly, goal_direct.

    def is_goal(self, node: int) -> bool:
        return self.base + 2 * self.n <= node <= self.goal_direct

    def _locally_clear(self, starts, ends, near_start, near_end) -> np.ndarray:
        """False for tangents that enter one of the disks nearest either end."""
        if self.n == 0 or len(starts) == 0:
            return np.ones(len(starts), dtype=bool)
        local = np.concatenate([near_start, near_end], axis=1)
        disks = self.field.disks
        return ~segments_enter_disks(starts, ends, disks.centers[local], disks.radii[local])

    def _fan(self, origin: int, side: int) -> int:
        key = (origin, side)
        if key in self.fan_index:
            return self.fan_index[key]
        field, n = self.field, self.n
        circles, sides = self.targets, self.target_sides
        side_index = (sides == -1).astype(np.int64)
        if origin >= 0:
            c1, r1 = field.center(origin), field.radius(origin)
            ids = ((origin * 2 + (side == -1)) * n + circles) * 2 + side_index
            ids[-1] = self.base + 2 * n + origin * 2 + (side == -1)
            near_origin = self.neighbours[origin]
        else:
            c1, r1 = self.start, 0.0
            ids = self.base + circles * 2 + side_index
            ids[-1] = self.goal_direct
            k = min(LOCAL_DISKS, n)
            near_origin = np.asarray(self.kdtree.query(self.start, k=k)[1]).reshape(k) if n else []
        starts, ends, ok = tangent_segment(
            c1, r1, side, self.target_centers, self.target_radii, sides
        )
        if origin >= 0:
            ok &= circles != origin
        # Filter from the cheapest test on, so that only the few tangents that survive get
        # their angles and lengths. The goal is the last row, with circle -1.
        rows = np.flatnonzero(ok[:-1])
        to_p2 = (ends[rows] - self.target_centers[rows]) / self.target_radii[rows, None]
        rows = rows[~field.directions_blocked(circles[rows], to_p2[:, 0], to_p2[:, 1])]
        if ok[-1]:
            rows = np.append(rows, len(circles) - 1)
        if origin >= 0:
            to_p1 = (starts[rows] - c1) / r1
            rows = rows[~field.directions_blocked(np.full(len(rows), origin), *to_p1.T)]
        targets = circles[rows]
        near_end = (
            np.where((targets >= 0)[:, None], self.neighbours[np.maximum(targets, 0)], near_origin)
            if n
            else np.empty((len(rows), 0), dtype=np.int64)
        )
        near_start = np.broadcast_to(np.asarray(near_origin, dtype=np.int64), near_end.shape)
        rows = rows[self._locally_clear(starts[rows], ends[rows], near_start, near_end)]
        starts, ends, circles = starts[rows], ends[rows], circles[rows]
        on_circle = circles >= 0
        arrival = np.zeros(len(rows))
        arrival[on_circle] = field.angles_of(circles[on_circle], ends[on_circle])
        departure = (
            field.angles_of(np.full(len(rows), origin), starts)
            if origin >= 0
            else np.zeros(len(rows))
        )
        fan = _Fan(
            node_ids=ids[rows],
            circles=circles,
            sides=sides[rows],
            departure_angles=departure,
            arrival_angles=arrival,
            starts=starts,
            ends=ends,
            lengths=np.hypot(*(ends - starts).T),
            to_goal=np.hypot(*(ends - self.goal).T),
        )
        self.fans.append(fan)
        self.fan_index[key] = len(self.fans) - 1
        return self.fan_index[key]

    def _arrival(self, node: int) -> tuple[int, int, float]:
        fan = self.fans[self.fan_of[node]]
        row = self.row_of[node]
        return int(fan.circles[row]), int(fan.sides[row]), float(fan.arrival_angles[row])

    def _expand(self, node: int, heap: list) -> None:
        self.expanded += 1
        if node == self.start_id:
            fan_id = self._fan(-1, 1)
            fan = self.fans[fan_id]
            sweep = np.zeros(len(fan.node_ids))
            reachable = np.ones(len(fan.node_ids), dtype=bool)
            radius = 0.0
        else:
            circle, side, angle = self._arrival(node)
            fan_id = self._fan(circle, side)
            fan = self.fans[fan_id]
            sweep = self.field.sweep_between(angle, fan.departure_angles, side)
            reachable = sweep <= self.field.free_sweep(circle, angle, side) + 1e-12
            radius = self.field.radius(circle)
        cost = self.g_best[node] + radius * sweep + fan.lengths
        ids = fan.node_ids
        rows = np.flatnonzero(reachable & (cost < self.g_best[ids] - 1e-12) & ~self.closed[ids])
        if len(rows) == 0:
            return
        targets = ids[rows]
        self.g_best[targets] = cost[rows]
        self.parent[targets] = node
        self.parent_sweep[targets] = sweep[rows]
        self.fan_of[targets] = fan_id
        self.row_of[targets] = rows
        # One heap entry per expansion: its candidates sorted by f, popped in turn.
        f = cost[rows] + fan.to_goal[rows]
        order = np.argsort(f, kind="stable")
        batch = (f[order], targets[order], cost[rows][order])
        heapq.heappush(heap, (float(batch[0][0]), self.expanded, 0, batch))

    def run(self) -> int | None:
        """Search; the goal node reached, or None."""
        self.g_best[self.start_id] = 0.0
        heap: list = []
        self._expand(self.start_id, heap)
        while heap:
            _, tie, position, batch = heapq.heappop(heap)
            f, nodes, costs = batch
            if position + 1 < len(f):
                heapq.heappush(heap, (float(f[position + 1]), tie, position + 1, batch))
            node = int(nodes[position])
            if self.closed[node] or costs[position] > self.g_best[node]:
                continue
            self.closed[node] = True
            fan = self.fans[self.fan_of[node]]
            row = self.row_of[node]
            if not self.field.segment_clear(fan.starts[row], fan.ends[row]):
                self.g_best[node] = np.inf
                continue
            if self.is_goal(node):
                return node
            self._expand(node, heap)
        return None

    # ---- results ------------------------------------------------------------------------

    def _edge_segments(self, node: int) -> list:
        parent = int(self.parent[node])
        sweep = float(self.parent_sweep[node])
        segments = []
        if parent != self.start_id and sweep > 0:
            circle, side, angle = self._arrival(parent)
            segments.append(self.field.arc(circle, angle, side * sweep))
        fan = self.fans[self.fan_of[node]]
        start, end = fan.starts[self.row_of[node]], fan.ends[self.row_of[node]]
        if math.dist(start, end) > 0:
            segments.append(Line(start, end))
        return segments

    def trajectory(self, goal_node: int) -> Trajectory:
        chain = [goal_node]
        while self.parent[chain[-1]] != self.start_id:
            chain.append(int(self.parent[chain[-1]]))
        segments = [seg for node in reversed(chain) for seg in self._edge_segments(node)]
        return Trajectory.from_segments(segments)

    def tree(self, found: bool) -> SearchTree:
        """The verified part of the search: every node whose tangent passed its check."""
        graph = nx.DiGraph()
        graph.add_node(self.start_id, pos=tuple(self.start), kind="start")
        verified = np.flatnonzero(self.closed & np.isfinite(self.g_best))
        for node in verified.tolist():
            if node == self.start_id:
                continue
            fan = self.fans[self.fan_of[node]]
            kind = "goal" if self.is_goal(node) else "tangent"
            graph.add_node(node, pos=tuple(fan.ends[self.row_of[node]]), kind=kind)
        for node in verified.tolist():
            if node == self.start_id:
                continue
            segments = tuple(self._edge_segments(node))
            length = sum(s.length for s in segments)
            graph.add_edge(int(self.parent[node]), node, segments=segments, length=length)
        return SearchTree(graph=graph, paths=1 if found else 0)


def solve(problem: Problem, options: Options) -> tuple[Trajectory | None, SearchTree]:
    """Shortest collision-free path for `problem`; None when the goal is unreachable."""
    search = _Search(ObstacleField(problem), problem.start, problem.goal)
    goal_node = search.run()
    if goal_node is None:
        return None, search.tree(found=False)
    return search.trajectory(goal_node), search.tree(found=True)
