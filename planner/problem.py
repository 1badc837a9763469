"""The planning problem (input) and the plan (outcome) shared by every method."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import networkx as nx
import numpy as np

from planner.checks import finite, point
from planner.errors import InvalidProblemError
from planner.frame import CONTACT_TOL, Frame
from planner.geometry import Disk
from planner.trajectory import Trajectory

__all__ = ["Plan", "PlanStatus", "Problem", "SearchTree"]


@dataclass(frozen=True, slots=True)
class Problem:
    """Plan for a point from `start` to `goal` [m] among `obstacles` grown by `inflation` [m].

    `obstacles` are the real disks; `inflation` is the robot radius plus the clearance.
    Start and goal must lie outside every inflated obstacle (touching is allowed, within
    a tolerance relative to the world's size). `bounds`, when given, are the field's walls
    ``(xmin, ymin, xmax, ymax)`` [m]: the robot's centre stays inside them shrunk by
    `inflation` on every side.

    Examples
    --------
    >>> p = Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), inflation=0.25)
    >>> p.inflated_obstacles[0].radius
    0.75
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    obstacles: tuple[Disk, ...] = ()
    inflation: float = 0.0
    bounds: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", point(self.start, "start", InvalidProblemError))
        object.__setattr__(self, "goal", point(self.goal, "goal", InvalidProblemError))
        if isinstance(self.obstacles, Disk) or not isinstance(self.obstacles, Iterable):
            raise InvalidProblemError(
                f"expected a sequence of Disk, got {self.obstacles!r}", "obstacles"
            )
        obstacles = tuple(self.obstacles)
        for index, disk in enumerate(obstacles):
            if not isinstance(disk, Disk):
                raise InvalidProblemError(
                    f"expected a Disk, got {type(disk).__name__}", f"obstacles[{index}]"
                )
        object.__setattr__(self, "obstacles", obstacles)
        inflation = finite(self.inflation, "inflation", InvalidProblemError)
        if inflation < 0:
            raise InvalidProblemError(f"must be finite and >= 0, got {inflation}", "inflation")
        object.__setattr__(self, "inflation", inflation)
        if self.bounds is not None:
            object.__setattr__(self, "bounds", _checked_bounds(self.bounds, inflation))
        centers = np.array([d.center for d in obstacles], dtype=float).reshape(-1, 2)
        radii = np.array([d.radius for d in obstacles], dtype=float) + inflation
        tol = CONTACT_TOL * Frame.of_world(centers, radii, self.start, self.goal, self.bounds).scale
        if math.dist(self.start, self.goal) <= tol:
            raise InvalidProblemError(f"coincides with the start {list(self.start)}", "goal")
        for name, end in (("start", self.start), ("goal", self.goal)):
            depth = radii - np.hypot(*(centers - end).T)
            if len(depth) and depth.max() > tol:
                index = int(np.argmax(depth))
                raise InvalidProblemError(
                    f"lies {depth[index]:.3g} m inside obstacles[{index}] "
                    f"(center {list(obstacles[index].center)}, inflated radius "
                    f"{radii[index]:.3g} m)",
                    name,
                )
            if self.bounds is not None:
                xmin, ymin, xmax, ymax = self.bounds
                beyond = max(xmin + inflation - end[0], end[0] - xmax + inflation,
                             ymin + inflation - end[1], end[1] - ymax + inflation)  # fmt: skip
                if beyond > tol:
                    raise InvalidProblemError(
                        f"lies {beyond:.3g} m beyond the field bounds {list(self.bounds)} "
                        f"shrunk by the inflation {inflation:g} m",
                        name,
                    )

    @property
    def inflated_obstacles(self) -> tuple[Disk, ...]:
        return tuple(d.inflated(self.inflation) for d in self.obstacles)


def _checked_bounds(bounds, inflation: float) -> tuple[float, float, float, float]:
    if isinstance(bounds, str | bytes | dict) or not hasattr(bounds, "__len__") or len(bounds) != 4:
        raise InvalidProblemError(f"expected [xmin, ymin, xmax, ymax], got {bounds!r}", "bounds")
    xmin, ymin, xmax, ymax = (finite(v, "bounds", InvalidProblemError) for v in bounds)
    if xmin + inflation >= xmax - inflation or ymin + inflation >= ymax - inflation:
        raise InvalidProblemError(
            f"leave no room for the robot: [{xmin:g}, {ymin:g}, {xmax:g}, {ymax:g}] shrunk by "
            f"the inflation {inflation:g} m is empty",
            "bounds",
        )
    return (xmin, ymin, xmax, ymax)


class PlanStatus(StrEnum):
    """Outcome of planning."""

    FOUND = "found"
    NO_PATH = "no_path"


class SearchTree:
    """The candidate paths a method built or searched.

    `graph` is a directed graph whose nodes carry ``pos`` ([x, y] in metres) and whose edges
    carry ``length`` [m] and ``segments`` (the lines and arcs of that edge). `paths` counts
    the distinct start-to-goal paths it holds (the paper's "number of paths"). `truncated`
    is True when the tree reached its size bound and branches were dropped; `cut` says
    why the search stopped before it was complete (None when it was).

    A method that knows its tree's size without drawing it gives `SearchTree.deferred` a
    function that draws it: the graph is then built when first asked for (by a figure),
    not while planning. Either way the tree pickles with its graph.
    """

    __slots__ = ("_build", "_counts", "_cut", "_graph", "_paths", "_truncated")

    def __init__(
        self, graph: nx.DiGraph, paths: int, truncated: bool = False, cut: str | None = None
    ) -> None:
        self._graph: nx.DiGraph | None = graph
        self._build: Callable[[], nx.DiGraph] | None = None
        self._counts: tuple[int, int] = (0, 0)
        self._paths, self._truncated, self._cut = paths, truncated, cut

    @classmethod
    def deferred(
        cls,
        build: Callable[[], nx.DiGraph],
        nodes: int,
        edges: int,
        paths: int,
        truncated: bool = False,
        cut: str | None = None,
    ) -> SearchTree:
        """A tree of `nodes` nodes and `edges` edges whose graph ``build()`` draws."""
        tree = cls(None, paths, truncated, cut)
        tree._build, tree._counts = build, (nodes, edges)
        return tree

    @property
    def graph(self) -> nx.DiGraph:
        if self._graph is None:
            assert self._build is not None  # a tree without its graph is deferred
            graph = self._build()
            drawn = (graph.number_of_nodes(), graph.number_of_edges())
            if drawn != self._counts:
                raise RuntimeError(
                    f"a deferred search tree drew {drawn[0]} nodes and {drawn[1]} edges, not "
                    f"the {self._counts[0]} and {self._counts[1]} it was given"
                )
            self._graph, self._build = graph, None
        return self._graph

    @property
    def paths(self) -> int:
        return self._paths

    @property
    def truncated(self) -> bool:
        return self._truncated

    @property
    def cut(self) -> str | None:
        return self._cut

    @property
    def nodes(self) -> int:
        return self._counts[0] if self._graph is None else self._graph.number_of_nodes()

    @property
    def edges(self) -> int:
        return self._counts[1] if self._graph is None else self._graph.number_of_edges()

    def counts(self) -> dict[str, int]:
        return {"paths": self.paths, "nodes": self.nodes, "edges": self.edges}

    def _fields(self) -> tuple:
        return (self.graph, self.paths, self.truncated, self.cut)

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash(self._fields())

    def __reduce__(self):
        return (type(self), self._fields())

    def __repr__(self) -> str:
        return (
            f"SearchTree(<{self.nodes} nodes, {self.edges} edges>, paths={self.paths}, "
            f"truncated={self.truncated}, cut={self.cut!r})"
        )


@dataclass(frozen=True, slots=True)
class Plan:
    """What a method returns: status, chosen trajectory, searched tree and planning time [s].

    `cut` is None when the search ran to completion, else why it stopped early (its time
    limit or node bound); a cut plan holds the best path found so far, or none.
    """

    method: str
    status: PlanStatus
    problem: Problem
    trajectory: Trajectory | None
    tree: SearchTree
    plan_time: float
    options: dict[str, Any] = field(default_factory=dict)
    cut: str | None = None

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def length(self) -> float:
        """Path length [m]; infinite when no path was found."""
        return self.trajectory.length if self.trajectory is not None else math.inf

    def to_json(self) -> dict[str, Any]:
        """The JSON of `testbed plan --json` (see docs/architecture.md)."""
        return {
            "method": self.method,
            "status": str(self.status),
            "length": self.length if self.found else None,
            "inflation": self.problem.inflation,
            "segments": self.trajectory.to_json() if self.trajectory is not None else [],
            "tree": {**self.tree.counts(), "truncated": self.tree.truncated},
            "plan_time_s": self.plan_time,
            "options": dict(self.options),
            "cut": self.cut,
        }
