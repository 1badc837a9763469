"""Pure-geometry path planning among circular obstacles: lines, arcs, tangent graphs, Dijkstra.

>>> from planner import Disk, Problem, plan
>>> result = plan(Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), inflation=0.1), "exact")
>>> result.status, round(result.length, 4)
(<PlanStatus.FOUND: 'found'>, 4.1814)
"""

from __future__ import annotations

import time
from typing import Any

from planner import registry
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
from planner.registry import Method, PluginError
from planner.trajectory import Arc, Line, Trajectory

__all__ = [
    "METHODS",
    "Arc",
    "DDAPath",
    "Disk",
    "InvalidProblemError",
    "InvalidTrajectoryError",
    "Line",
    "Method",
    "Plan",
    "PlanStatus",
    "PlannerError",
    "PluginError",
    "Problem",
    "SearchTree",
    "Trajectory",
    "UnknownMethodError",
    "check_options",
    "check_trajectory",
    "dda",
    "method_options",
    "methods",
    "plan",
    "plan_from_trajectory",
]

#: The built-in planning methods, in the order the paper introduces them. `methods()` adds
#: OMPL's planners and the installed plugins.
METHODS: tuple[str, ...] = ("tangent-graph", "shortest-distance", "exact")


def methods() -> tuple[str, ...]:
    """Every method name: `METHODS`, then ``ompl:*``, then the installed plugins, sorted.

    Finding the names loads no plugin; a plugin is imported when it is first used.
    """
    return registry.method_names()


def method_options(method: str) -> dict[str, Any]:
    """The options `method` accepts, with their defaults (`planner.registry.REQUIRED` for
    an option without one).

    Raises
    ------
    UnknownMethodError
        If no method has that name.
    PluginError
        If the method's plugin cannot be loaded.
    """
    return registry.method_info(method).options


def check_options(method: str, **options: Any) -> dict[str, Any]:
    """The options `method` would plan with, given `options`; checks without planning.

    Raises
    ------
    PlannerError
        As `plan` does for an unknown option or a refused value.
    """
    return registry.bind_options(registry.method_info(method), options)[1]


def plan(problem: Problem, method: str = "exact", **options: Any) -> Plan:
    """Plan a collision-free path for `problem` with `method`.

    Parameters
    ----------
    problem : Problem
        Start, goal, obstacles and inflation [m].
    method : str
        One of `methods()`: ``"tangent-graph"`` and ``"shortest-distance"`` are the paper's
        two algorithms, ``"exact"`` the globally shortest path in the full tangent graph,
        ``"ompl:NAME"`` OMPL's planners, and any other name a plugin of the entry-point
        group ``diffbot_testbed.planners``.
    **options
        Method parameters, such as ``turn_radius`` [m] for ``"shortest-distance"``. Options
        that only other *built-in* methods take are accepted and ignored, so one scenario
        can be planned with every method; any other option the method does not take is an
        error (a plugin with ``**options`` in its signature is passed every option that is
        not a built-in's).
        Every built-in method takes the hard bounds ``time_limit`` [s] and ``max_nodes``; a
        plan stopped by one says so in `Plan.cut`. The time limit bounds the building of the
        world's field too, checked between its stages (`benchmarks/plan_time_limit.py`
        measures how far a limit is overshot).

    Returns
    -------
    Plan
        Status ``found`` with the trajectory, or ``no_path``; always with the searched tree
        (a chain of the path's joints for a method that gives none) and the planning time
        [s].

    Raises
    ------
    UnknownMethodError
        If `method` is not one of `methods()`.
    PlannerError
        If an option is unknown or has an invalid value.
    PluginError
        If a plugin cannot be loaded, raises, or returns something other than a
        `Trajectory` or None; the message names it.
    """
    info = registry.method_info(method)
    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"expected a Problem, got {type(problem).__name__}", "problem")
    bound, used = registry.bind_options(info, options)
    started = time.perf_counter()
    trajectory, tree = registry.solve(info, problem, bound, used)
    elapsed = time.perf_counter() - started
    status = PlanStatus.FOUND if trajectory is not None else PlanStatus.NO_PATH
    return Plan(
        method=method,
        status=status,
        problem=problem,
        trajectory=trajectory,
        tree=tree,
        plan_time=elapsed,
        options=used,
        cut=tree.cut,
    )


def plan_from_trajectory(
    problem: Problem, trajectory: Trajectory | None, method: str = "hand-made"
) -> Plan:
    """A `Plan` of a path made elsewhere, to drive with ``sim.run(scenario, plan=...)``.

    Examples
    --------
    >>> p = plan_from_trajectory(Problem((0, 0), (2, 0)), Trajectory([Line((0, 0), (2, 0))]))
    >>> p.found, p.length, p.tree.counts()
    (True, 2.0, {'paths': 1, 'nodes': 2, 'edges': 1})
    """
    status = PlanStatus.FOUND if trajectory is not None else PlanStatus.NO_PATH
    tree = registry.trivial_tree(problem, trajectory)
    return Plan(method, status, problem, trajectory, tree, plan_time=0.0)
