"""Polylines made drivable: each corner between two lines rounded off by the arc of the largest
radius that keeps clear of the obstacles, so a sampling planner's path becomes G1."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from planner.geometry import Disk, arc_min_distances, wrap_angle
from planner.trajectory import G1_HEADING_TOL, Arc, Line, Segment, Trajectory

__all__ = ["fillet_corners", "largest_fillet_radius"]

#: Bisection steps for the radius: 2**-48 of the largest radius the lines leave room for.
_BISECTIONS = 48
#: Smallest useful fillet [m]; below it the corner is left for an in-place turn.
MIN_FILLET_RADIUS = 1e-6


def _corner_geometry(vertex, incoming, outgoing, turn: float, radius: float):
    """Tangent points, arc centre and kite corners of the fillet of `radius` [m] at `vertex`."""
    tangent = radius * math.tan(abs(turn) / 2.0)
    t1 = vertex - tangent * incoming
    t2 = vertex + tangent * outgoing
    side = 1.0 if turn > 0 else -1.0
    normal = side * np.array([-incoming[1], incoming[0]])
    return t1, t2, t1 + radius * normal


def _region_is_clear(vertex, incoming, outgoing, turn, radius, centers, radii) -> bool:
    """True if no disk meets the region the fillet cuts off: the arc and what lies between
    it and the corner (the kite centre-t1-vertex-t2 outside the arc's circle)."""
    if len(radii) == 0:
        return True
    t1, t2, center = _corner_geometry(vertex, incoming, outgoing, turn, radius)
    start = math.atan2(t1[1] - center[1], t1[0] - center[0])
    arc_distance = arc_min_distances(center, radius, start, turn, centers)
    if np.any(arc_distance < radii):
        return False
    kite = np.array([center, t1, vertex, t2])
    if turn < 0:
        kite = kite[::-1]
    edges = np.roll(kite, -1, axis=0) - kite
    rel = centers[:, None, :] - kite[None, :, :]
    inside_kite = (edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0] >= 0).all(1)
    outside_circle = np.hypot(*(centers - center).T) > radius
    return not np.any(inside_kite & outside_circle)


def largest_fillet_radius(
    vertex, incoming, outgoing, max_tangent: float, disks: Sequence[Disk]
) -> float:
    """The largest radius [m] of an arc tangent to both lines at a corner that keeps clear
    of `disks`, with tangent points at most `max_tangent` [m] from the corner.

    Parameters
    ----------
    vertex : array_like
        The corner (x, y) [m].
    incoming, outgoing : array_like
        Unit directions of travel into and out of the corner.
    max_tangent : float
        How far [m] along each line the arc may start or end.
    disks : sequence of Disk
        Obstacles the lines are already clear of.

    Returns
    -------
    float
        0 when the lines are parallel (no corner) or no positive radius fits.

    Examples
    --------
    A right-angle corner with 1 m of line on each side and nothing in the way:

    >>> round(largest_fillet_radius((1, 0), (1, 0), (0, 1), 1.0, []), 9)
    1.0
    """
    vertex = np.asarray(vertex, dtype=float)
    incoming = np.asarray(incoming, dtype=float)
    outgoing = np.asarray(outgoing, dtype=float)
    turn = float(wrap_angle(math.atan2(outgoing[1], outgoing[0]) - math.atan2(*incoming[::-1])))
    if abs(turn) <= G1_HEADING_TOL or abs(turn) >= math.pi - 1e-9 or max_tangent <= 0:
        return 0.0
    centers = np.array([d.center for d in disks], dtype=float).reshape(-1, 2)
    radii = np.array([d.radius for d in disks], dtype=float)
    # Only disks within reach of the largest fillet's region can matter.
    reach = max_tangent / math.cos(abs(turn) / 2.0)
    near = np.hypot(*(centers - vertex).T) < reach + radii
    centers, radii = centers[near], radii[near]
    high = max_tangent / math.tan(abs(turn) / 2.0)
    if _region_is_clear(vertex, incoming, outgoing, turn, high, centers, radii):
        return high
    low = 0.0
    for _ in range(_BISECTIONS):
        middle = 0.5 * (low + high)
        if _region_is_clear(vertex, incoming, outgoing, turn, middle, centers, radii):
            low = middle
        else:
            high = middle
    return low


def fillet_corners(disks: Sequence[Disk], trajectory: Trajectory) -> Trajectory:
    """`trajectory` with each corner between two lines replaced by the largest clear arc.

    Each arc may use up to half of an inner line (the other half is its other corner's) and
    all of the first or last line. Corners next to an arc, and corners where no arc of
    positive radius fits, are left as they are.

    Parameters
    ----------
    disks : sequence of Disk
        The inflated obstacles the path must keep clear of.
    trajectory : Trajectory
        A path of lines meeting at corners, such as a sampling planner's polyline.

    Returns
    -------
    Trajectory

    Examples
    --------
    >>> corner = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 1))])
    >>> rounded = fillet_corners([], corner)
    >>> rounded.is_g1(), [type(s).__name__ for s in rounded.segments]
    (True, ['Arc'])
    """
    segments = list(trajectory.segments)
    last = len(segments) - 1
    # Per corner after segment k: the arc and how much of each neighbouring line it takes.
    arcs: dict[int, tuple[Arc, float, float]] = {}
    for k in range(last):
        before, after = segments[k], segments[k + 1]
        if not (isinstance(before, Line) and isinstance(after, Line)):
            continue
        if math.dist(before.end, after.start) > 1e-9 or before.length == 0 or after.length == 0:
            continue
        vertex = np.asarray(before.end)
        incoming = (vertex - before.start) / before.length
        outgoing = (np.asarray(after.end) - vertex) / after.length
        share_in = 1.0 if k == 0 else 0.5
        share_out = 1.0 if k + 1 == last else 0.5
        room = min(share_in * before.length, share_out * after.length)
        radius = largest_fillet_radius(vertex, incoming, outgoing, room, disks)
        if radius < MIN_FILLET_RADIUS:
            continue
        turn = float(wrap_angle(after.heading - before.heading))
        t1, _, center = _corner_geometry(vertex, incoming, outgoing, turn, radius)
        start = math.atan2(t1[1] - center[1], t1[0] - center[0])
        tangent = radius * math.tan(abs(turn) / 2.0)
        arcs[k] = (Arc(tuple(center), radius, start, turn), tangent, tangent)
    out: list[Segment] = []
    for k, segment in enumerate(segments):
        if isinstance(segment, Line):
            trim_start = arcs[k - 1][2] if k - 1 in arcs else 0.0
            trim_end = arcs[k][1] if k in arcs else 0.0
            out.append(_trimmed(segment, trim_start, trim_end))
        else:
            out.append(segment)
        if k in arcs:
            out.append(arcs[k][0])
    return Trajectory.from_segments(out, min_length=1e-9)


def _trimmed(line: Line, from_start: float, from_end: float) -> Line:
    """`line` shortened by `from_start` and `from_end` [m] at its two ends."""
    length = line.length
    if length == 0 or (from_start == 0 and from_end == 0):
        return line
    start = np.asarray(line.start)
    direction = (np.asarray(line.end) - start) / length
    end_at = max(length - from_end, from_start)
    return Line(tuple(start + from_start * direction), tuple(start + end_at * direction))
