"""The planning problem (input) and the plan (outcome) shared by every method."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import networkx as nx

from planner._checks import finite, point
from planner.errors import InvalidProblemError
from planner.geometry import Disk
from planner.trajectory import Trajectory

__all__ = ["Plan", "PlanStatus", "Problem", "SearchTree"]


@dataclass(frozen=True, slots=True)
class Problem:
    """Plan for a point from `start` to `goal` [m] among `obstacles` grown by `inflation` [m].

    `obstacles` are the real disks; `inflation` is the robot radius plus the clearance.
    Start and goal must lie outside every inflated obstacle (touching is allowed).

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
        if math.dist(self.start, self.goal) < 1e-9:
            raise InvalidProblemError(f"coincides with the start {list(self.start)}", "goal")
        for name, end in (("start", self.start), ("goal", self.goal)):
            for index, disk in enumerate(self.inflated_obstacles):
                depth = -disk.signed_distance(end)
                if depth > 1e-9:
                    raise InvalidProblemError(
                        f"lies {depth:.3g} m inside obstacles[{index}] "
                        f"(center {list(disk.center)}, inflated radius {disk.radius:.3g} m)",
                        name,
                    )

    @property
    def inflated_obstacles(self) -> tuple[Disk, ...]:
        return tuple(d.inflated(self.inflation) for d in self.obstacles)


class PlanStatus(StrEnum):
    """Outcome of planning."""

    FOUND = "found"
    NO_PATH = "no_path"


@dataclass(frozen=True, slots=True)
class SearchTree:
    """The candidate paths a method built or searched.

    `graph` is a directed graph whose nodes carry ``pos`` ([x, y] in metres) and whose edges
    carry ``length`` [m] and ``segments`` (the lines and arcs of that edge). `paths` counts
    the distinct start-to-goal paths it holds (the paper's "number of paths"). `truncated`
    is True when the tree reached its size bound and branches were dropped.
    """

    graph: nx.DiGraph
    paths: int
    truncated: bool = False

    @property
    def nodes(self) -> int:
        return self.graph.number_of_nodes()

    @property
    def edges(self) -> int:
        return self.graph.number_of_edges()

    def counts(self) -> dict[str, int]:
        return {"paths": self.paths, "nodes": self.nodes, "edges": self.edges}


@dataclass(frozen=True, slots=True)
class Plan:
    """What a method returns: status, chosen trajectory, searched tree and planning time [s]."""

    method: str
    status: PlanStatus
    problem: Problem
    trajectory: Trajectory | None
    tree: SearchTree
    plan_time: float
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    @property
    def length(self) -> float:
        """Path length [m]; infinite when no path was found."""
        return self.trajectory.length if self.trajectory is not None else math.inf

    def to_json(self) -> dict[str, Any]:
        """The JSON form of DESIGN §6."""
        return {
            "method": self.method,
            "status": str(self.status),
            "length": self.length if self.found else None,
            "inflation": self.problem.inflation,
            "segments": self.trajectory.to_json() if self.trajectory is not None else [],
            "tree": {**self.tree.counts(), "truncated": self.tree.truncated},
            "plan_time_s": self.plan_time,
            "options": dict(self.options),
        }
