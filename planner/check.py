"""Checks of any line/arc trajectory against a problem before it is driven: endpoints,
clearance from the inflated obstacles, field bounds, and continuity (G1, or G0 with corners).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from planner.frame import CONTACT_TOL, Frame
from planner.geometry import TAU, arc_min_distances, segment_distances, wrap_angle
from planner.problem import Problem
from planner.trajectory import G1_HEADING_TOL, Arc, Line, Trajectory

__all__ = ["POSITION_TOL", "check_trajectory", "trajectory_depths"]

#: Gap between the start and the path, or between segments, tolerated as a fraction of the
#: world's half-extent: 5e-7 m in a 10 m world.
POSITION_TOL = 1e-7


def _fmt(point) -> str:
    return f"[{point[0]:.6g}, {point[1]:.6g}]"


def _segment_depths(segment: Line | Arc, centers: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """How deep [m] `segment` goes into each disk (positive inside), exactly."""
    if isinstance(segment, Line):
        distance = segment_distances(segment.start, segment.end, centers)
    else:
        distance = arc_min_distances(
            segment.center, segment.radius, segment.start_angle, segment.sweep, centers
        )
    return radii - distance


def trajectory_depths(trajectory: Trajectory, centers, radii) -> np.ndarray:
    """How deep [m] `trajectory` goes into each disk of `centers` (n, 2) [m] and `radii`
    (n,) [m] at its deepest: positive for a disk it enters, negative (its clearance) for
    one it passes. Exact on lines and arcs, as `check_trajectory` measures them.

    Examples
    --------
    >>> from planner import Line, Trajectory
    >>> line = Trajectory([Line((0, 0), (4, 0))])
    >>> trajectory_depths(line, [[2.0, 0.3], [2.0, 2.0]], [0.5, 0.5]).round(6).tolist()
    [0.2, -1.5]
    """
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    deepest = np.full(len(radii), -np.inf)
    if len(radii):
        for segment in trajectory.segments:
            np.maximum(deepest, _segment_depths(segment, centers, radii), out=deepest)
    return deepest


def _beyond_bounds(segment: Line | Arc, box: tuple[float, float, float, float]) -> float:
    """How far [m] `segment` goes beyond the rectangle `box` (negative: stays inside)."""
    xmin, ymin, xmax, ymax = box
    if isinstance(segment, Line):
        xs = np.array([segment.start[0], segment.end[0]])
        ys = np.array([segment.start[1], segment.end[1]])
    else:
        # The extremes of an arc are its ends and the axis directions it sweeps over.
        axes = np.array([0.0, 0.5, 1.0, 1.5]) * math.pi
        low = min(segment.start_angle, segment.start_angle + segment.sweep)
        swept = axes[(axes - low) % TAU <= abs(segment.sweep)]
        angles = np.concatenate([[segment.start_angle, segment.start_angle + segment.sweep], swept])
        xs = segment.center[0] + segment.radius * np.cos(angles)
        ys = segment.center[1] + segment.radius * np.sin(angles)
    return float(max(xmin - xs.min(), xs.max() - xmax, ymin - ys.min(), ys.max() - ymax))


def check_trajectory(
    problem: Problem, trajectory: Trajectory, goal_tolerance: float, *, allow_corners: bool = False
) -> list[str]:
    """What is wrong with driving `trajectory` for `problem`; an empty list when nothing is.

    It must start at the start, end within `goal_tolerance` [m] of the goal, keep out of
    every inflated obstacle and inside the field's bounds (shrunk by the inflation), and be
    continuous in position, and in heading too unless `allow_corners`. Clearances are exact
    distances, with the planner's own tolerance relative to the world's size.

    Examples
    --------
    >>> from planner import Disk, Line, Problem, Trajectory
    >>> problem = Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), inflation=0.1)
    >>> check_trajectory(problem, Trajectory([Line((0, 0), (4, 0))]), 0.05)
    ['segment 0 (line) enters obstacles[0] by 0.6 m']
    """
    segments = trajectory.segments
    if not segments:
        return ["has no segments"]
    centers = np.array([d.center for d in problem.obstacles], dtype=float).reshape(-1, 2)
    radii = np.array([d.radius for d in problem.obstacles], dtype=float) + problem.inflation
    scale = Frame.of_world(centers, radii, problem.start, problem.goal, problem.bounds).scale
    tol = CONTACT_TOL * scale
    position_tol = POSITION_TOL * scale
    problems: list[str] = []
    offset = math.dist(trajectory.start, problem.start)
    if offset > position_tol:
        problems.append(
            f"starts at {_fmt(trajectory.start)}, {offset:.3g} m from the start "
            f"{_fmt(problem.start)}"
        )
    miss = math.dist(trajectory.end, problem.goal)
    if miss > goal_tolerance:
        problems.append(
            f"ends {miss:.3g} m from the goal, beyond the tolerance {goal_tolerance:g} m"
        )
    for k, segment in enumerate(segments):
        kind = "line" if isinstance(segment, Line) else "arc"
        if len(radii):
            depths = _segment_depths(segment, centers, radii)
            for i in np.flatnonzero(depths > tol):
                problems.append(f"segment {k} ({kind}) enters obstacles[{i}] by {depths[i]:.3g} m")
        if problem.bounds is not None:
            xmin, ymin, xmax, ymax = problem.bounds
            inflation = problem.inflation
            box = (xmin + inflation, ymin + inflation, xmax - inflation, ymax - inflation)
            beyond = _beyond_bounds(segment, box)
            if beyond > tol:
                problems.append(f"segment {k} ({kind}) leaves the field bounds by {beyond:.3g} m")
    for k, (a, b) in enumerate(itertools.pairwise(segments)):
        gap = math.dist(a.end, b.start)
        if gap > position_tol:
            problems.append(f"gap of {gap:.3g} m between segments {k} and {k + 1}")
        turn = abs(float(wrap_angle(b.start_heading - a.end_heading)))
        if not allow_corners and turn > G1_HEADING_TOL:
            problems.append(f"corner of {turn:.3g} rad between segments {k} and {k + 1}")
    return problems
