"""The check of a trajectory against its problem: it starts at the start, ends near the goal,
keeps out of the inflated obstacles and is G1 (or only has corners where they are allowed)."""

from __future__ import annotations

import math

import numpy as np

from planner.geometry import arc_min_distances, segment_distances
from planner.problem import Problem
from planner.trajectory import G1_HEADING_TOL, G1_POSITION_TOL, Arc, Line, Trajectory

__all__ = ["PENETRATION_TOL", "check_trajectory"]

#: Depth [m] by which a segment may reach into an inflated obstacle: round-off of a path
#: that is tangent to it.
PENETRATION_TOL = 1e-6


def _point(p) -> str:
    return f"[{p[0]:.6g}, {p[1]:.6g}]"


def check_trajectory(
    problem: Problem, trajectory: Trajectory, goal_tolerance: float, *, allow_corners: bool = False
) -> list[str]:
    """Every problem that keeps `trajectory` from being a drivable path for `problem`.

    Parameters
    ----------
    problem : Problem
        Start, goal and the obstacles inflated by `problem.inflation`.
    trajectory : Trajectory
        The path to check.
    goal_tolerance : float
        Distance [m] from the goal within which the path must end.
    allow_corners : bool
        Accept joints where the heading jumps (driven as stop, turn in place, go).

    Returns
    -------
    list of str
        Human-readable problems, in the order: start, goal, each segment's collisions, gaps
        and corners; empty when the trajectory is fine.

    Examples
    --------
    >>> from planner.geometry import Disk
    >>> p = Problem((0, 0), (4, 0), (Disk((2, 0), 0.5),), inflation=0.1)
    >>> check_trajectory(p, Trajectory([Line((0, 0), (4, 0))]), 0.05)
    ['segment 0 (line) enters obstacles[0] by 0.6 m']
    >>> corner = Trajectory([Line((0, 0), (2, 1)), Line((2, 1), (4, 0))])
    >>> check_trajectory(p, corner, 0.05)
    ['corner of 0.927 rad between segments 0 and 1']
    >>> check_trajectory(p, corner, 0.05, allow_corners=True)
    []
    """
    segments = trajectory.segments
    if not segments:
        return ["has no segments"]
    problems: list[str] = []
    start_gap = math.dist(trajectory.start, problem.start)
    if start_gap > G1_POSITION_TOL:
        problems.append(
            f"starts at {_point(trajectory.start)}, {start_gap:.3g} m from the start "
            f"{_point(problem.start)}"
        )
    goal_gap = math.dist(trajectory.end, problem.goal)
    if goal_gap > goal_tolerance:
        problems.append(
            f"ends {goal_gap:.3g} m from the goal, beyond the tolerance {goal_tolerance:g} m"
        )
    problems.extend(_collisions(problem, segments))
    for k, (gap, turn) in enumerate(trajectory.g1_gaps()):
        if gap > G1_POSITION_TOL:
            problems.append(f"gap of {gap:.3g} m between segments {k} and {k + 1}")
        if turn > G1_HEADING_TOL and not allow_corners:
            problems.append(f"corner of {turn:.3g} rad between segments {k} and {k + 1}")
    return problems


def _collisions(problem: Problem, segments) -> list[str]:
    """Every segment and inflated obstacle it enters, with how deep [m]."""
    if not problem.obstacles:
        return []
    centers = np.array([d.center for d in problem.obstacles], dtype=float)
    radii = np.array([d.radius for d in problem.obstacles], dtype=float) + problem.inflation
    depth = np.empty((len(segments), len(radii)))
    lines = [k for k, s in enumerate(segments) if isinstance(s, Line)]
    if lines:
        starts = np.array([segments[k].start for k in lines])[:, None, :]
        ends = np.array([segments[k].end for k in lines])[:, None, :]
        depth[lines] = radii - segment_distances(starts, ends, centers[None, :, :])
    for k, segment in enumerate(segments):
        if isinstance(segment, Arc):
            distance = arc_min_distances(
                segment.center, segment.radius, segment.start_angle, segment.sweep, centers
            )
            depth[k] = radii - distance
    return [
        f"segment {k} ({'arc' if isinstance(segments[k], Arc) else 'line'}) enters "
        f"obstacles[{i}] by {depth[k, i]:.3g} m"
        for k, i in zip(*np.nonzero(depth > PENETRATION_TOL), strict=True)
    ]
