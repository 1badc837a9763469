"""Digital differential analyzer (paper §II): lines by eqs. (1)-(7), arcs by eqs. (8)-(9).

The increments it returns are the controller's reference. Coordinates are metres, not pixels,
so the paper's rounding to the pixel grid is left out: it would only add a staircase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.errors import InvalidTrajectoryError
from planner.trajectory import Arc, Line, Segment, Trajectory

__all__ = ["DEFAULT_RESOLUTION", "DDAPath", "dda", "dda_arc", "dda_line", "dda_point_count"]

#: Default DDA step [m].
DEFAULT_RESOLUTION = 0.005


def _check_resolution(resolution: float) -> None:
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidTrajectoryError(f"must be > 0, got {resolution}", field="resolution")


def _line_steps(line: Line, resolution: float) -> int:
    dx = line.end[0] - line.start[0]
    dy = line.end[1] - line.start[1]
    return max(math.ceil(max(abs(dx), abs(dy)) / resolution - 1e-9), 1)


def _arc_steps(arc: Arc, resolution: float) -> int:
    return max(math.ceil(arc.length / resolution - 1e-9), 1)


def _steps(segment: Segment, resolution: float) -> int:
    return _line_steps(segment, resolution) if isinstance(segment, Line) else (
        _arc_steps(segment, resolution)
    )  # fmt: skip


def dda_point_count(trajectory: Trajectory, resolution: float = DEFAULT_RESOLUTION) -> int:
    """How many points `dda` gives `trajectory` at `resolution` [m], found without making
    them: a caller can refuse a reference too large to hold before it is built.

    Examples
    --------
    >>> trajectory = Trajectory([Line((0, 0), (1, 0)), Line((1, 0), (1, 0.5))])
    >>> dda_point_count(trajectory, 0.25), len(dda(trajectory, 0.25).points)
    (7, 7)
    """
    _check_resolution(resolution)
    return 1 + sum(_steps(segment, resolution) for segment in trajectory.segments)


def dda_line(line: Line, resolution: float = DEFAULT_RESOLUTION) -> np.ndarray:
    """Points of the DDA line from `line.start` to `line.end`, shape (steps + 1, 2).

    ``steps = max(|dx|, |dy|) / resolution`` (eq. 3), each step adding ``(dx, dy) / steps``
    (eqs. 4-7).

    Examples
    --------
    >>> dda_line(Line((0, 0), (0.03, 0.01)), resolution=0.01).round(6).tolist()
    [[0.0, 0.0], [0.01, 0.003333], [0.02, 0.006667], [0.03, 0.01]]
    """
    _check_resolution(resolution)
    dx = line.end[0] - line.start[0]
    dy = line.end[1] - line.start[1]
    steps = _line_steps(line, resolution)
    i = np.arange(steps + 1)[:, None]
    return np.asarray(line.start) + i * np.array([dx / steps, dy / steps])


def dda_arc(arc: Arc, resolution: float = DEFAULT_RESOLUTION) -> np.ndarray:
    """Points of the DDA arc, shape (steps + 1, 2), by the incremental rotation of eqs. (8)-(9).

    The angle step ``dθ = sweep / steps`` makes each step about `resolution` metres long.
    Eq. (9) uses the x just updated by eq. (8), as the paper writes it; that makes the
    update area-preserving: the points stay on an ellipse, within
    ``r·(sqrt((1 + dθ/2) / (1 - dθ/2)) - 1)``, about half a step (2.5 mm at the default
    resolution), of the circle instead of spiralling outward. The last point is the exact
    arc end.
    """
    _check_resolution(resolution)
    steps = _arc_steps(arc, resolution)
    dtheta = arc.sweep / steps
    xc, yc = arc.center
    x, y = arc.start
    points = np.empty((steps + 1, 2))
    points[0] = (x, y)
    for i in range(1, steps + 1):
        x = x + (yc - y) * dtheta
        y = y + (x - xc) * dtheta
        points[i] = (x, y)
    points[-1] = arc.end
    return points


def _segment_points(segment: Segment, resolution: float) -> np.ndarray:
    if isinstance(segment, Line):
        return dda_line(segment, resolution)
    return dda_arc(segment, resolution)


@dataclass(frozen=True, slots=True)
class DDAPath:
    """DDA points of a whole trajectory and the increments between them.

    Attributes
    ----------
    points : ndarray, shape (n + 1, 2)
        Reference positions [m].
    segment_index : ndarray of int, shape (n,)
        The trajectory segment each increment belongs to.
    """

    points: np.ndarray
    segment_index: np.ndarray

    @property
    def increments(self) -> np.ndarray:
        """Position increments ``(Δx, Δy)`` [m], shape (n, 2)."""
        return np.diff(self.points, axis=0)

    @property
    def step_lengths(self) -> np.ndarray:
        """Length of each increment [m]."""
        return np.hypot(*self.increments.T)

    @property
    def headings(self) -> np.ndarray:
        """Direction of each increment [rad]."""
        inc = self.increments
        return np.arctan2(inc[:, 1], inc[:, 0])

    @property
    def arc_length(self) -> np.ndarray:
        """Cumulative length [m] at each point, shape (n + 1,)."""
        return np.concatenate([[0.0], np.cumsum(self.step_lengths)])


def dda(
    trajectory: Trajectory,
    resolution: float = DEFAULT_RESOLUTION,
    *,
    max_points: int | None = None,
) -> DDAPath:
    """Discretise every segment of `trajectory` with the DDA at `resolution` [m].

    Parameters
    ----------
    trajectory : Trajectory
        The lines and arcs.
    resolution : float
        DDA step [m].
    max_points : int, optional
        Most points to make; a longer trajectory is refused before any is made.

    Raises
    ------
    InvalidTrajectoryError
        If `resolution` is not > 0, the trajectory is empty, or it needs more than
        `max_points` points (``field="max_points"``).

    Examples
    --------
    >>> path = dda(Trajectory([Line((0, 0), (1, 0))]), resolution=0.25)
    >>> path.increments.tolist()
    [[0.25, 0.0], [0.25, 0.0], [0.25, 0.0], [0.25, 0.0]]
    """
    if max_points is not None:
        count = dda_point_count(trajectory, resolution)
        if count > max_points:
            raise InvalidTrajectoryError(
                f"the trajectory needs {count:.3g} DDA points at {resolution:g} m, "
                f"more than {max_points}",
                field="max_points",
            )
    pieces = [_segment_points(seg, resolution) for seg in trajectory.segments]
    if not pieces:
        raise InvalidTrajectoryError("the trajectory is empty", field="segments")
    points = np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]])
    segment_index = np.concatenate(
        [np.full(len(p) - 1, i, dtype=int) for i, p in enumerate(pieces)]
    )
    return DDAPath(points=points, segment_index=segment_index)
