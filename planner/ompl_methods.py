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

from planner.checks import count_at_least, finite
from planner.errors import PlannerError
from planner.geometry import CONTACT_TOL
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


def _disk_arrays(disks, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Centres (n, 2) and radii grown by `margin` (n,) [m] of `disks`."""
    centers = np.array([d.center for d in disks], dtype=float).reshape(-1, 2)
    radii = np.array([d.radius for d in disks], dtype=float) + margin
    return centers, radii


def bounds_of(problem: Problem) -> tuple[float, float, float, float]:
    """The box ``(xmin, ymin, xmax, ymax)`` [m] OMPL samples in: the start, the goal and
    every inflated disk, with a margin of `BOUNDS_MARGIN` of its larger side around them."""
    centers, radii = _disk_arrays(problem.obstacles, problem.inflation)
    ends = np.array([problem.start, problem.goal], dtype=float)
    low = np.vstack([ends, centers - radii[:, None]]).min(axis=0)
    high = np.vstack([ends, centers + radii[:, None]]).max(axis=0)
    margin = BOUNDS_MARGIN * float(max(high - low))
    return (low[0] - margin, low[1] - margin, high[0] + margin, high[1] + margin)


class DiskChecker:
    """Validity of points and straight motions among disks grown by `margin` [m], through a
    uniform grid: each cell lists the disks that reach into it, so a query measures only a
    few disks.

    OMPL calls these once per state and per motion, so they work on Python floats: for the
    handful of disks near a query, scalar arithmetic is several times faster than numpy.
    A motion is checked exactly (the segment's distance to each candidate centre), so no
    resolution is involved and no motion slips through a thin disk. Touching is allowed.

    Examples
    --------
    >>> from planner.geometry import Disk
    >>> checker = DiskChecker((Disk((1, 0), 0.5),))
    >>> checker.point_is_free(0, 0), checker.point_is_free(1, 0.2)
    (True, False)
    >>> checker.motion_is_free((0, -1), (2, -1)), checker.motion_is_free((0, 0), (2, 0))
    (True, False)
    """

    __slots__ = ("_cell", "_cells", "_origin")

    def __init__(self, disks, margin: float = 0.0) -> None:
        centers, radii = _disk_arrays(disks, margin)
        radii = np.maximum(radii - CONTACT_TOL, 0.0)
        self._cells: dict[tuple[int, int], tuple[tuple[float, float, float], ...]] = {}
        self._origin = (0.0, 0.0)
        self._cell = 1.0
        if not len(radii):
            return
        # Cells about as wide as the disks: a disk lists in at most four of them.
        self._cell = float(max(2.0 * radii.max(), 1e-6))
        self._origin = (float(centers[:, 0].min()), float(centers[:, 1].min()))
        low = np.floor((centers - radii[:, None] - self._origin) / self._cell).astype(int)
        high = np.floor((centers + radii[:, None] - self._origin) / self._cell).astype(int)
        members: dict[tuple[int, int], list[tuple[float, float, float]]] = {}
        for (cx, cy), r, (i0, j0), (i1, j1) in zip(
            centers.tolist(), radii.tolist(), low.tolist(), high.tolist(), strict=True
        ):
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    members.setdefault((i, j), []).append((cx, cy, r))
        self._cells = {key: tuple(value) for key, value in members.items()}

    def point_is_free(self, x: float, y: float) -> bool:
        cell = self._cell
        key = (
            math.floor((x - self._origin[0]) / cell),
            math.floor((y - self._origin[1]) / cell),
        )
        return all((x - cx) ** 2 + (y - cy) ** 2 >= r * r for cx, cy, r in self._cells.get(key, ()))

    def motion_is_free(self, p, q) -> bool:
        x0, y0 = p
        x1, y1 = q
        dx, dy = x1 - x0, y1 - y0
        dd = dx * dx + dy * dy
        cell, (ox, oy) = self._cell, self._origin
        seen: set[tuple[float, float, float]] = set()
        cells = self._cells
        for i in range(
            math.floor((min(x0, x1) - ox) / cell), math.floor((max(x0, x1) - ox) / cell) + 1
        ):
            for j in range(
                math.floor((min(y0, y1) - oy) / cell), math.floor((max(y0, y1) - oy) / cell) + 1
            ):
                for disk in cells.get((i, j), ()):
                    if disk in seen:
                        continue
                    seen.add(disk)
                    cx, cy, r = disk
                    wx, wy = cx - x0, cy - y0
                    t = min(max((wx * dx + wy * dy) / dd, 0.0), 1.0) if dd > 0 else 0.0
                    ex, ey = wx - t * dx, wy - t * dy
                    if ex * ex + ey * ey < r * r:
                        return False
        return True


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
    checker = DiskChecker(problem.obstacles, problem.inflation)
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
