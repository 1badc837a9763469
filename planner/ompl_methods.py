"""OMPL's geometric planners as peer methods ``ompl:NAME``: a point in R² among the inflated
disks, with a spatially indexed validity checker and an exact motion validator.

The `ompl` package (``pip install 'diffbot-testbed[ompl]'``) is imported only when one of
these methods plans. A solution is OMPL's polyline, so each method declares
``corners="stop-and-turn"``; the ``fillet`` option rounds its corners off instead.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from planner._checks import count_at_least, finite
from planner.errors import PlannerError
from planner.geometry import CONTACT_TOL, segment_distances
from planner.problem import Problem
from planner.registry import Method, PluginError
from planner.trajectory import Line, Trajectory

__all__ = [
    "BITSTAR",
    "INFORMEDRRTSTAR",
    "PRMSTAR",
    "RRTCONNECT",
    "RRTSTAR",
    "DiskChecker",
    "Options",
    "bounds_of",
    "solve_with",
]

#: Margin [m] around the start, goal and disks that the sampled square extends by, as a
#: fraction of its larger side.
BOUNDS_MARGIN = 0.1


@dataclass(frozen=True, slots=True)
class Options:
    """Parameters of the ``ompl:*`` methods.

    Attributes
    ----------
    time_limit : float
        Planning time [s] OMPL is given. The anytime planners (RRT*, Informed RRT*, BIT*,
        PRM*) use all of it and return their best path; RRT-Connect stops at its first.
    seed : int
        Seed of OMPL's random number generator (>= 1; OMPL refuses 0). With one seed, a
        planner that stops at its first solution gives the same path every time; the
        anytime planners give the same samples, but how many they draw depends on the
        machine's speed within `time_limit`.
    simplify : bool
        Run OMPL's path simplifier (shortcutting and smoothing) on the solution.
    """

    time_limit: float = 1.0
    seed: int = 1
    simplify: bool = False

    def __post_init__(self) -> None:
        limit = finite(self.time_limit, "time_limit")
        if limit <= 0:
            raise PlannerError(f"must be finite and > 0, got {self.time_limit!r}", "time_limit")
        object.__setattr__(self, "time_limit", limit)
        count_at_least(self.seed, 1, "seed")
        if not isinstance(self.simplify, bool):
            raise PlannerError(f"expected true or false, got {self.simplify!r}", "simplify")


def bounds_of(problem: Problem) -> tuple[float, float, float, float]:
    """The square ``(xmin, ymin, xmax, ymax)`` [m] OMPL samples in: the start, the goal and
    every inflated disk, with a margin of `BOUNDS_MARGIN` of its side around them."""
    points = np.array([problem.start, problem.goal], dtype=float)
    low, high = points.min(axis=0), points.max(axis=0)
    for disk in problem.inflated_obstacles:
        low = np.minimum(low, np.asarray(disk.center) - disk.radius)
        high = np.maximum(high, np.asarray(disk.center) + disk.radius)
    margin = BOUNDS_MARGIN * float(max(high - low))
    return (low[0] - margin, low[1] - margin, high[0] + margin, high[1] + margin)


class DiskChecker:
    """Validity of points and straight motions among disks, through a k-d tree of their
    centres: only the disks within reach of the largest radius are measured.

    A motion is checked exactly (the segment's distance to each nearby centre), so no
    resolution is involved and no motion slips through a thin disk.

    Examples
    --------
    >>> from planner.geometry import Disk
    >>> checker = DiskChecker((Disk((1, 0), 0.5),))
    >>> checker.point_is_free(0, 0), checker.point_is_free(1, 0.2)
    (True, False)
    >>> checker.motion_is_free((0, -1), (2, -1)), checker.motion_is_free((0, 0), (2, 0))
    (True, False)
    """

    __slots__ = ("_centers", "_radii", "_reach", "_tree")

    def __init__(self, disks) -> None:
        self._centers = np.array([d.center for d in disks], dtype=float).reshape(-1, 2)
        # Touching a disk is allowed, as for the other methods.
        self._radii = np.maximum(np.array([d.radius for d in disks], dtype=float) - CONTACT_TOL, 0)
        self._reach = float(self._radii.max()) if len(self._radii) else 0.0
        self._tree = cKDTree(self._centers) if len(self._centers) else None

    def point_is_free(self, x: float, y: float) -> bool:
        if self._tree is None:
            return True
        near = self._tree.query_ball_point((x, y), self._reach)
        if not near:
            return True
        rel = self._centers[near] - (x, y)
        return bool((np.hypot(rel[:, 0], rel[:, 1]) >= self._radii[near]).all())

    def motion_is_free(self, p, q) -> bool:
        if self._tree is None:
            return True
        midpoint = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]))
        half = 0.5 * math.dist(p, q)
        near = self._tree.query_ball_point(midpoint, half + self._reach)
        if not near:
            return True
        return bool((segment_distances(p, q, self._centers[near]) >= self._radii[near]).all())


def _import_ompl():
    try:
        from ompl import base, geometric, util
    except ImportError as err:
        raise PluginError(
            "the ompl:* methods need the ompl package: pip install 'diffbot-testbed[ompl]'"
        ) from err
    return base, geometric, util


def solve_with(planner_name: str, problem: Problem, options: Options) -> Trajectory | None:
    """Plan `problem` with OMPL's geometric planner `planner_name` (such as ``"RRTstar"``)
    for a path-length objective; None unless OMPL reports an exact solution."""
    ob, og, ou = _import_ompl()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(options.seed)
    checker = DiskChecker(problem.inflated_obstacles)
    space = ob.RealVectorStateSpace(2)
    xmin, ymin, xmax, ymax = bounds_of(problem)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, xmin)
    bounds.setLow(1, ymin)
    bounds.setHigh(0, xmax)
    bounds.setHigh(1, ymax)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    info = setup.getSpaceInformation()
    setup.setStateValidityChecker(lambda state: checker.point_is_free(state[0], state[1]))
    info.setMotionValidator(_motion_validator(ob, info, checker))
    start, goal = space.allocState(), space.allocState()
    start[0], start[1] = problem.start
    goal[0], goal[1] = problem.goal
    setup.setStartAndGoalStates(start, goal)
    setup.setOptimizationObjective(ob.PathLengthOptimizationObjective(info))
    setup.setPlanner(getattr(og, planner_name)(info))
    setup.solve(options.time_limit)
    if not setup.haveExactSolutionPath():
        return None
    if options.simplify:
        setup.simplifySolution(options.time_limit)
    path = setup.getSolutionPath()
    points = [(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())]
    lines = [Line(a, b) for a, b in itertools.pairwise(points)]
    return Trajectory.from_segments(lines) if lines else None


def _motion_validator(ob, info, checker: DiskChecker):
    class _Exact(ob.MotionValidator):
        def checkMotion(self, s1, s2, *last_valid) -> bool:
            return checker.motion_is_free((s1[0], s1[1]), (s2[0], s2[1]))

    return _Exact(info)


def _method(planner_name: str, title: str) -> Method:
    def solve(problem: Problem, options: Options) -> Trajectory | None:
        return solve_with(planner_name, problem, options)

    return Method(
        solve, Options, corners="stop-and-turn", description=f"OMPL's {title} (geometric, R²)"
    )


RRTSTAR = _method("RRTstar", "RRT*")
INFORMEDRRTSTAR = _method("InformedRRTstar", "Informed RRT*")
BITSTAR = _method("BITstar", "BIT* (batch informed trees)")
PRMSTAR = _method("PRMstar", "PRM*")
RRTCONNECT = _method("RRTConnect", "RRT-Connect")
