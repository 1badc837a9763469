"""The paper's tree of paths (§IV.A), shared by `tangent-graph` and `shortest-distance`.

From the start, and from every point where a branch lands on an obstacle, the robot heads for
the goal: straight from the start, or along the obstacle's boundary until a tangent line
leaves it toward the goal. When that line is blocked, the method's `avoid` step replaces it by
ways around the first obstacle hit, one on each side. States reached twice are merged (the
same tangent point, reached the same way) and Dijkstra picks the shortest path (§IV.C).
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from enum import Enum

import networkx as nx
import numpy as np

from planner._boundary import UNBLOCKED, BoundaryTable, Walk, sweep_between
from planner.budget import Budget
from planner.obstacles import ObstacleField
from planner.problem import SearchTree
from planner.trajectory import Line, Segment, Trajectory

__all__ = [
    "GOAL",
    "START",
    "Fate",
    "Origin",
    "TreeBuilder",
    "Verdict",
    "grow_tree",
    "tangent_branch",
]

START = "start"
GOAL = "goal"
SIDES = (1, -1)


@dataclass(frozen=True, slots=True)
class Origin:
    """Where a branch continues from: the start point, or a point on circle `circle`
    reached while travelling on `side` (+1 counter-clockwise) at `angle` [rad], from where
    the boundary is free for `walk`."""

    key: Hashable
    point: np.ndarray
    circle: int = -1
    side: int = 0
    angle: float = 0.0
    walk: Walk = UNBLOCKED

    @property
    def on_circle(self) -> bool:
        return self.circle >= 0

    @property
    def node_id(self) -> Hashable:
        """What fixes the point a branch from here lands on: the circle and side, or start."""
        return (self.circle, self.side) if self.on_circle else START


class Verdict(Enum):
    """What becomes of a branch that reaches an obstacle."""

    LANDS = "lands"  # on the obstacle, where it can walk on
    FAILS = "fails"  # nowhere: it is blocked where no other obstacle can be aimed at
    MOVES = "moves"  # aim at `other` on the same side: the arrival is in it, or in its notch
    SPLITS = "splits"  # `other` blocks the way: aim at both its sides


@dataclass(frozen=True, slots=True)
class Fate:
    """A `verdict` on a branch and the obstacle it sends the branch to (-1: none); for
    a line that ends in a pinch, `beside` is the pinch's other disk (-1: none)."""

    verdict: Verdict
    other: int = -1
    beside: int = -1

    def follow(self, side: int, aim: Callable[[int, int], bool], land: Callable[[], bool]):
        """True if a branch was added: by `land()`, or by `aim(obstacle, side)` at the
        obstacle the verdict names."""
        match self.verdict:
            case Verdict.LANDS:
                return land()
            case Verdict.MOVES:
                return aim(self.other, side)
            case Verdict.SPLITS:
                added = any([aim(self.other, other_side) for other_side in SIDES])
                if self.beside >= 0:
                    # Branches around the pinch's other disk join the tree without standing
                    # in for this one: where the split finds no way, the search still goes
                    # up the tree as before, and finds what it found before.
                    for other_side in SIDES:
                        aim(self.beside, other_side)
                return added
        return False


FAILS = Fate(Verdict.FAILS)
LANDS = Fate(Verdict.LANDS)


@dataclass(frozen=True, slots=True)
class Tangent:
    """The tangent line from `p1` (at `departure` [rad] on its circle, if it leaves one)
    to `p2` (at `arrival` [rad] on its obstacle), and the `fate` of a branch along it."""

    p1: np.ndarray
    p2: np.ndarray
    departure: float
    arrival: float
    fate: Fate


@dataclass(frozen=True, slots=True)
class Exit:
    """Where the tangent toward the goal leaves a circle walked on one side: `point`, at
    `angle` [rad] on the circle."""

    point: np.ndarray
    angle: float


class TreeBuilder:
    """The growing tree of paths as a networkx graph, with a queue of states to expand."""

    def __init__(self, field: ObstacleField, budget: Budget) -> None:
        self.field = field
        self.goal = field.goal
        self.budget = budget
        self.graph = nx.DiGraph()
        self.graph.add_node(START, pos=tuple(field.start), kind="start")
        self.graph.add_node(GOAL, pos=tuple(field.goal), kind="goal")
        start = Origin(START, field.start)
        self.origins: dict[Hashable, Origin] = {START: start}
        self.queue: deque[Origin] = deque([start])
        self.truncated = False
        budget.check_time()
        self.table = BoundaryTable(field)
        budget.check_time()
        # A chain of retargeted branches longer than the number of disks is going round.
        self.depth_limit = len(field)
        # Whether a tangent branch from an origin to (obstacle, side) was added: asked again
        # and again as branches retry from further up the tree.
        self.branched: dict[tuple[Hashable, int, int], bool] = {}
        # Every origin on one circle and side shares its tangents to each obstacle and its
        # line toward the goal: keyed by `Origin.node_id`.
        self._tangents: dict[tuple[Hashable, int, int], Tangent | None] = {}
        self._goal_lines: dict[Hashable, int | None] = {}
        self._exits: dict[tuple[int, int], Exit | None] = {}
        # The origins of the branches into each node, in the order the graph has them.
        self._predecessors: dict[Hashable, list[Origin]] = {}

    def add_edge(
        self, origin: Origin, key: Hashable, segments: Sequence[Segment], state=None
    ) -> bool:
        """Add the branch `origin` -> `key`; `state` (circle, side, angle) for a new node.

        False if the tree is full and the branch was dropped.
        """
        segments = [seg for seg in segments if seg.length > 1e-12]
        length = float(sum(seg.length for seg in segments))
        if key not in self.graph:
            if self.budget.full(self.graph.number_of_nodes()):
                self.truncated = True
                return False
            circle, side, angle = state
            point = self.field.point_on(circle, angle)
            self.graph.add_node(key, pos=tuple(point), kind="tangent")
            walk = self.table.walk(circle, angle, side)
            self.origins[key] = Origin(key, point, circle, side, angle, walk)
            self.queue.append(self.origins[key])
        old = self.graph.get_edge_data(origin.key, key)
        if old is None:
            self._predecessors.setdefault(key, []).append(origin)
        if old is None or length < old["length"]:
            self.graph.add_edge(origin.key, key, segments=tuple(segments), length=length)
        return True

    def tangent(self, origin: Origin, obstacle: int, side: int) -> Tangent | None:
        """The tangent from `origin` to `obstacle` arriving on `side`; None if there is
        none, or if it leaves from a blocked point of the origin's circle."""
        asked = (origin.node_id, obstacle, side)
        if asked not in self._tangents:
            self._tangents[asked] = _tangent(self, origin, obstacle, side)
        return self._tangents[asked]

    def exit_toward_goal(self, circle: int, side: int) -> Exit | None:
        """Where the tangent toward the goal leaves `circle` on `side`; None if the goal is
        inside the circle."""
        asked = (circle, side)
        if asked not in self._exits:
            point = self.field.departure_toward(circle, side, self.goal)
            if point is None:
                self._exits[asked] = None
            else:
                self._exits[asked] = Exit(point, self.table.angle_of(circle, point))
        return self._exits[asked]

    def goal_line_blocker(self, origin: Origin, line_start) -> int | None:
        """None if the line from `line_start` (where `origin` leaves toward the goal) to the
        goal is clear; else the first obstacle it hits (-1: it leaves the bounds)."""
        if origin.node_id not in self._goal_lines:
            field = self.field
            clear = field.segment_clear(line_start, self.goal)
            self._goal_lines[origin.node_id] = (
                None if clear else field.first_hit(line_start, self.goal)
            )
        return self._goal_lines[origin.node_id]

    def landing(self, circle: int, side: int, angle: float) -> Fate:
        """Of a branch that lands on `circle` at `angle`: it lands if it can walk on,
        else it moves to the neighbour that traps it in the notch between two overlapping
        disks.

        A branch can walk on if its walk reaches the tangent toward the goal, or reaches the
        outer tangent that hops onto the neighbour it runs into.
        """
        exit_ = self.exit_toward_goal(circle, side)
        if exit_ is None:
            return LANDS
        walk = self.table.walk(circle, angle, side)
        if sweep_between(angle, exit_.angle, side) <= walk.sweep + 1e-12:
            return LANDS
        if walk.blocker < 0:
            return LANDS  # the walk ends at a wall: a dead end, but no neighbour to aim at
        p1, _, ok = self.field.bitangent(circle, side, walk.blocker, side)
        if ok:
            departure = self.table.angle_of(circle, p1)
            if sweep_between(angle, departure, side) <= walk.sweep + 1e-12:
                return LANDS
        return Fate(Verdict.MOVES, walk.blocker)

    def predecessors(self, origin: Origin) -> list[Origin]:
        return list(self._predecessors.get(origin.key, ()))

    def count_paths(self) -> int:
        """Start-to-goal paths; cycles (rare) are broken by discovery order."""
        graph = self.graph
        if not nx.is_directed_acyclic_graph(graph):
            order = {node: i for i, node in enumerate(graph.nodes)}
            order[GOAL] = len(order)
            graph = nx.DiGraph((u, v) for u, v in graph.edges if order[u] < order[v])
            graph.add_nodes_from([START, GOAL])
        ways = dict.fromkeys(graph.nodes, 0)
        ways[START] = 1
        for node in nx.topological_sort(graph):
            for succ in graph.successors(node):
                ways[succ] += ways[node]
        return ways[GOAL]

    def result(self) -> tuple[Trajectory | None, SearchTree]:
        """The shortest path and the tree, in world coordinates."""
        frame = self.field.frame
        tree = SearchTree(
            graph=frame.graph_to_world(self.graph),
            paths=self.count_paths(),
            truncated=self.truncated,
            cut=self.budget.cut,
        )
        # networkx's Dijkstra is a small share of a plan here (the tree is a few thousand
        # nodes at most), and scipy.sparse.csgraph would first need the graph converted.
        try:
            nodes = nx.dijkstra_path(self.graph, START, GOAL, weight="length")
        except nx.NetworkXNoPath:
            return None, tree
        segments = [
            seg for u, v in itertools.pairwise(nodes) for seg in self.graph[u][v]["segments"]
        ]
        return Trajectory.from_segments(segments, 1e-12 * frame.scale), tree


# avoid(builder, origin, prefix, line_start, obstacle, side) adds ways around `obstacle`
# and says whether it added any.
Avoid = Callable[[TreeBuilder, Origin, list[Segment], np.ndarray, int, int], bool]


def _retry_upstream(builder: TreeBuilder, origin: Origin, obstacle: int, side: int) -> None:
    """Aim at `obstacle` from the points the branch to `origin` came from, and further up
    the tree, one generation at a time, until a tangent to it can be taken."""
    seen = {origin.key}
    generation = builder.predecessors(origin)
    while generation and not builder.budget.out_of_time():
        seen.update(previous.key for previous in generation)
        added = [tangent_branch(builder, previous, obstacle, side) for previous in generation]
        if any(added):
            return
        earlier = {
            before.key: before
            for previous in generation
            for before in builder.predecessors(previous)
            if before.key not in seen
        }
        generation = list(earlier.values())


def _branch_or_retry(builder: TreeBuilder, origin: Origin, obstacle: int, side: int) -> None:
    """Tangent to `obstacle` from `origin`; if none can be taken from where the branch
    landed (the landing point lies past it, in the notch of a wall), aim at `obstacle`
    from where the branch came from instead."""
    if not tangent_branch(builder, origin, obstacle, side):
        _retry_upstream(builder, origin, obstacle, side)


def _expand(builder: TreeBuilder, origin: Origin, avoid: Avoid) -> None:
    field, goal = builder.field, builder.goal
    if origin.on_circle:
        exit_ = builder.exit_toward_goal(origin.circle, origin.side)
        if exit_ is None:
            return
        sweep = sweep_between(origin.angle, exit_.angle, origin.side)
        if sweep > origin.walk.sweep + 1e-12:
            # The boundary runs into an overlapping neighbour: hop onto it by their outer
            # tangent, as a wall of overlapping disks is walked around its outside.
            if origin.walk.blocker >= 0:
                _branch_or_retry(builder, origin, origin.walk.blocker, origin.side)
            return
        prefix: list[Segment] = (
            [field.arc(origin.circle, origin.angle, origin.side * sweep)] if sweep > 0 else []
        )
        line_start = exit_.point
    else:
        prefix, line_start = [], origin.point
    blocker = builder.goal_line_blocker(origin, line_start)
    if blocker is None:
        builder.add_edge(origin, GOAL, [*prefix, Line(_xy(line_start), _xy(goal))])
        return
    for side in SIDES:
        if not avoid(builder, origin, prefix, line_start, blocker, side) and origin.on_circle:
            _retry_upstream(builder, origin, blocker, side)


def _xy(point) -> tuple[float, float]:
    """A point of the field (an array) as the (x, y) [m] a `Line` holds."""
    return (float(point[0]), float(point[1]))


def grow_tree(
    field: ObstacleField, avoid: Avoid, budget: Budget
) -> tuple[Trajectory | None, SearchTree]:
    """Grow the tree of paths breadth-first with `avoid` and pick its shortest path."""
    builder = TreeBuilder(field, budget)
    while builder.queue and not budget.out_of_time():
        _expand(builder, builder.queue.popleft(), avoid)
    return builder.result()


def _containing_neighbour(builder: TreeBuilder, circle: int, point) -> int:
    """The disk other than `circle` that holds `point`, a point of it, most deeply."""
    deepest = builder.table.deepest_neighbour(circle, point)
    if deepest >= 0:
        return deepest
    distances = builder.field.disks.signed_distances(point)
    distances[circle] = np.inf
    return int(np.argmin(distances))


def _fate(builder: TreeBuilder, obstacle: int, side: int, p1, p2, arrival: float) -> Fate:
    """Of a branch along the tangent p1-p2 that arrives on `obstacle` at `arrival`."""
    field = builder.field
    if builder.table.point_blocked(obstacle, arrival):
        if field.outside_box(p2):
            return FAILS
        return Fate(Verdict.MOVES, _containing_neighbour(builder, obstacle, p2))
    if not field.segment_clear(p1, p2):
        blocker = field.first_hit(p1, p2)
        # A tangent that arrives at the touching point of two disks is blocked by that pinch,
        # and the first hit may be either disk; the way on may be around the other one.
        pinching = builder.table.pinching(obstacle, arrival)
        return Fate(Verdict.SPLITS, blocker, pinching if pinching != blocker else -1)
    return builder.landing(obstacle, side, arrival)


def _tangent(builder: TreeBuilder, origin: Origin, obstacle: int, side: int) -> Tangent | None:
    field = builder.field
    if origin.on_circle:
        p1, p2, ok = field.bitangent(origin.circle, origin.side, obstacle, side)
        if not ok:
            return None
        departure = builder.table.angle_of(origin.circle, p1)
        if builder.table.point_blocked(origin.circle, departure):
            return None
    else:
        p1, departure = origin.point, 0.0
        p2, ok = field.tangent_from_point(p1, obstacle, side)
        if not ok:
            return None
    arrival = builder.table.angle_of(obstacle, p2)
    return Tangent(p1, p2, departure, arrival, _fate(builder, obstacle, side, p1, p2, arrival))


def tangent_branch(
    builder: TreeBuilder, origin: Origin, obstacle: int, side: int, depth: int = 0, tried=None
) -> bool:
    """Branch from `origin` by the tangent to `obstacle` that arrives on `side`; True if
    a branch was added.

    A tangent blocked by another obstacle branches again, to both sides of that obstacle
    (paper §IV.A, step 3); a tangent point inside an overlapping neighbour, or in the notch
    between it and a neighbour, moves to that neighbour.
    """
    if tried is None:
        asked = (origin.key, obstacle, side)
        if asked not in builder.branched:
            builder.branched[asked] = tangent_branch(builder, origin, obstacle, side, 0, set())
        return builder.branched[asked]
    if (obstacle, side) in tried or depth > builder.depth_limit or builder.budget.out_of_time():
        return False
    tried.add((obstacle, side))
    tangent = builder.tangent(origin, obstacle, side)
    if tangent is None:
        return False
    if origin.on_circle:
        sweep = sweep_between(origin.angle, tangent.departure, origin.side)
        if sweep > origin.walk.sweep + 1e-12:
            return False

    def land() -> bool:
        key = ("tangent", origin.node_id, obstacle, side)
        segments: list[Segment] = [Line(_xy(tangent.p1), _xy(tangent.p2))]
        if origin.on_circle:
            segments.insert(0, builder.field.arc(origin.circle, origin.angle, origin.side * sweep))
        return builder.add_edge(origin, key, segments, state=(obstacle, side, tangent.arrival))

    def aim(other: int, other_side: int) -> bool:
        return tangent_branch(builder, origin, other, other_side, depth + 1, tried)

    return tangent.fate.follow(side, aim, land)
