"""Pure-geometry path planning among circular obstacles: lines, arcs, tangent graphs, Dijkstra.

>>> from planner import Disk, Problem, plan
>>> result = plan(Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), inflation=0.1), "exact")
>>> result.status, round(result.length, 4)
(<PlanStatus.FOUND: 'found'>, 4.1814)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import fields, is_dataclass
from typing import Any

from planner import exact, shortest_distance, tangent_graph
from planner.check import check_trajectory
from planner.dda import DDAPath, dda
from planner.errors import (
    InvalidProblemError,
    InvalidTrajectoryError,
    PlannerError,
    UnknownMethodError,
)
from planner.geometry import Disk
from planner.problem import Plan, PlanStatus, Problem, SearchTree
from planner.trajectory import Arc, Line, Trajectory

__all__ = [
    "METHODS",
    "Arc",
    "DDAPath",
    "Disk",
    "InvalidProblemError",
    "InvalidTrajectoryError",
    "Line",
    "Plan",
    "PlanStatus",
    "PlannerError",
    "Problem",
    "SearchTree",
    "Trajectory",
    "UnknownMethodError",
    "check_trajectory",
    "dda",
    "method_options",
    "plan",
]

# Each method: (options dataclass, solve(problem, options) -> (trajectory | None, tree)).
_METHODS: dict[str, tuple[type, Callable[..., Any]]] = {
    "tangent-graph": (tangent_graph.Options, tangent_graph.solve),
    "shortest-distance": (shortest_distance.Options, shortest_distance.solve),
    "exact": (exact.Options, exact.solve),
}

#: The planning methods, in the order the paper introduces them.
METHODS: tuple[str, ...] = tuple(_METHODS)


def _lookup(method: str) -> tuple[type, Callable[..., Any]]:
    try:
        return _METHODS[method]
    except (KeyError, TypeError) as err:
        raise UnknownMethodError(
            f"unknown method {method!r}; choose one of {', '.join(METHODS)}", "method"
        ) from err


def method_options(method: str) -> dict[str, Any]:
    """The options `method` accepts, with their defaults."""
    options_type, _ = _lookup(method)
    return {f.name: f.default for f in fields(options_type)}


def plan(problem: Problem, method: str = "exact", **options: Any) -> Plan:
    """Plan a collision-free line/arc path for `problem` with `method`.

    Parameters
    ----------
    problem : Problem
        Start, goal, obstacles and inflation [m].
    method : str
        One of `METHODS`: ``"tangent-graph"`` and ``"shortest-distance"`` are the paper's
        two algorithms, ``"exact"`` the globally shortest path in the full tangent graph.
    **options
        Method parameters, such as ``turn_radius`` [m] for ``"shortest-distance"``.
        Options another method takes are accepted and ignored, so one scenario can be
        planned with every method. Every method takes the hard bounds ``time_limit`` [s]
        and ``max_nodes``; a plan stopped by one says so in `Plan.cut`.

    Returns
    -------
    Plan
        Status ``found`` with the trajectory, or ``no_path``; always with the searched tree
        and the planning time [s].

    Raises
    ------
    UnknownMethodError
        If `method` is not one of `METHODS`.
    PlannerError
        If an option is unknown to every method or has an invalid value.
    """
    options_type, solve = _lookup(method)
    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"expected a Problem, got {type(problem).__name__}", "problem")
    known = {f.name for _, (t, _) in _METHODS.items() for f in fields(t)}
    unknown = sorted(set(options) - known)
    if unknown:
        raise PlannerError(f"unknown option {unknown[0]!r}; known: {', '.join(sorted(known))}")
    assert is_dataclass(options_type)
    own = {f.name for f in fields(options_type)}
    chosen = options_type(**{k: v for k, v in options.items() if k in own})
    started = time.perf_counter()
    trajectory, tree = solve(problem, chosen)
    elapsed = time.perf_counter() - started
    status = PlanStatus.FOUND if trajectory is not None else PlanStatus.NO_PATH
    return Plan(
        method=method,
        status=status,
        problem=problem,
        trajectory=trajectory,
        tree=tree,
        plan_time=elapsed,
        options={f.name: getattr(chosen, f.name) for f in fields(options_type)},
        cut=tree.cut,
    )
