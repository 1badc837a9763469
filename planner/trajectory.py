"""Line and arc segments and the G1 `Trajectory` that flows from planning to control and video."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.checks import finite, point
from planner.errors import InvalidTrajectoryError
from planner.geometry import wrap_angle

__all__ = ["Arc", "Line", "Segment", "Trajectory", "segment_from_json"]

#: Position gap [m] and heading gap [rad] tolerated between consecutive segments.
G1_POSITION_TOL = 1e-6
G1_HEADING_TOL = 1e-6


def _point(value: Any, field: str) -> tuple[float, float]:
    return point(value, field, InvalidTrajectoryError)


def _finite(value: Any, field: str) -> float:
    return finite(value, field, InvalidTrajectoryError)


@dataclass(frozen=True, slots=True)
class Line:
    """Straight segment from `start` to `end` [m].

    Examples
    --------
    >>> Line((0, 0), (3, 4)).length
    5.0
    """

    start: tuple[float, float]
    end: tuple[float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "start"))
        object.__setattr__(self, "end", _point(self.end, "end"))

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    @property
    def curvature(self) -> float:
        """Signed curvature [1/m]; zero on a line."""
        return 0.0

    @property
    def heading(self) -> float:
        """Direction of travel [rad]."""
        return math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])

    @property
    def start_heading(self) -> float:
        return self.heading

    @property
    def end_heading(self) -> float:
        return self.heading

    def poses(self, s: np.ndarray) -> np.ndarray:
        """Poses ``(x, y, heading)`` at arc lengths `s` [m] from the segment start, shape (n, 3)."""
        s = np.asarray(s, dtype=float)
        length = self.length
        fraction = s / length if length > 0 else np.zeros_like(s)
        x = self.start[0] + fraction * (self.end[0] - self.start[0])
        y = self.start[1] + fraction * (self.end[1] - self.start[1])
        return np.stack([x, y, np.full_like(x, self.heading)], axis=-1)

    def to_json(self) -> dict[str, Any]:
        return {"type": "line", "start": list(self.start), "end": list(self.end)}


@dataclass(frozen=True, slots=True)
class Arc:
    """Circular arc [m, rad]: `sweep` is signed, positive counter-clockwise.

    Examples
    --------
    >>> arc = Arc((0, 0), 2.0, 0.0, math.pi / 2)
    >>> round(arc.length, 6), [round(v, 6) for v in arc.end]
    (3.141593, [0.0, 2.0])
    """

    center: tuple[float, float]
    radius: float
    start_angle: float
    sweep: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _point(self.center, "center"))
        object.__setattr__(self, "radius", _finite(self.radius, "radius"))
        object.__setattr__(self, "start_angle", _finite(self.start_angle, "start_angle"))
        object.__setattr__(self, "sweep", _finite(self.sweep, "sweep"))
        if self.radius <= 0:
            raise InvalidTrajectoryError(f"radius: must be > 0, got {self.radius}")

    @property
    def length(self) -> float:
        return self.radius * abs(self.sweep)

    @property
    def direction(self) -> int:
        """+1 for counter-clockwise travel, -1 for clockwise."""
        return 1 if self.sweep >= 0 else -1

    @property
    def curvature(self) -> float:
        """Signed curvature [1/m]: positive when turning left."""
        return self.direction / self.radius

    @property
    def end_angle(self) -> float:
        return self.start_angle + self.sweep

    def point_at_angle(self, angle: float) -> tuple[float, float]:
        return (
            self.center[0] + self.radius * math.cos(angle),
            self.center[1] + self.radius * math.sin(angle),
        )

    @property
    def start(self) -> tuple[float, float]:
        return self.point_at_angle(self.start_angle)

    @property
    def end(self) -> tuple[float, float]:
        return self.point_at_angle(self.end_angle)

    @property
    def start_heading(self) -> float:
        return float(wrap_angle(self.start_angle + self.direction * math.pi / 2))

    @property
    def end_heading(self) -> float:
        return float(wrap_angle(self.end_angle + self.direction * math.pi / 2))

    def poses(self, s: np.ndarray) -> np.ndarray:
        """Poses ``(x, y, heading)`` at arc lengths `s` [m] from the segment start, shape (n, 3)."""
        s = np.asarray(s, dtype=float)
        angle = self.start_angle + self.direction * s / self.radius
        x = self.center[0] + self.radius * np.cos(angle)
        y = self.center[1] + self.radius * np.sin(angle)
        heading = wrap_angle(angle + self.direction * math.pi / 2)
        return np.stack([x, y, heading], axis=-1)

    def to_json(self) -> dict[str, Any]:
        return {
            "type": "arc",
            "center": list(self.center),
            "radius": self.radius,
            "start_angle": self.start_angle,
            "sweep": self.sweep,
        }


Segment = Line | Arc


def segment_from_json(data: dict[str, Any]) -> Segment:
    """Build a segment from its JSON form, as `Line.to_json` and `Arc.to_json` write it."""
    if not isinstance(data, dict):
        raise InvalidTrajectoryError(f"segment: expected an object, got {data!r}")
    kind = data.get("type")
    try:
        if kind == "line":
            return Line(data["start"], data["end"])
        if kind == "arc":
            return Arc(data["center"], data["radius"], data["start_angle"], data["sweep"])
    except KeyError as err:
        raise InvalidTrajectoryError(f"segment: {kind} is missing {err.args[0]!r}") from err
    raise InvalidTrajectoryError(f"segment.type: must be 'line' or 'arc', got {kind!r}")


def _heading_gap(a: float, b: float) -> float:
    return float(abs(wrap_angle(a - b)))


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A G1-continuous path made of lines and arcs, parametrised by arc length [m].

    Examples
    --------
    >>> t = Trajectory([Line((0, 0), (1, 0)), Arc((1, 1), 1.0, -math.pi / 2, math.pi / 2)])
    >>> round(t.length, 6), t.is_g1()
    (2.570796, True)
    >>> [round(v, 6) for v in t.pose_at(1.0)]
    [1.0, 0.0, 0.0]
    """

    segments: tuple[Segment, ...]

    def __post_init__(self) -> None:
        segments = tuple(self.segments)
        for index, segment in enumerate(segments):
            if not isinstance(segment, Line | Arc):
                raise InvalidTrajectoryError(
                    f"segments[{index}]: expected Line or Arc, got {type(segment).__name__}"
                )
        object.__setattr__(self, "segments", segments)

    @classmethod
    def from_segments(cls, segments: Iterable[Segment], min_length: float = 1e-12) -> Trajectory:
        """Build a trajectory, dropping segments shorter than `min_length` [m]."""
        return cls(tuple(seg for seg in segments if seg.length > min_length))

    @property
    def length(self) -> float:
        return float(sum(seg.length for seg in self.segments))

    @property
    def start(self) -> tuple[float, float]:
        return self.segments[0].start

    @property
    def end(self) -> tuple[float, float]:
        return self.segments[-1].end

    @property
    def breakpoints(self) -> np.ndarray:
        """Arc length [m] at the start of each segment, plus the total length."""
        return np.concatenate([[0.0], np.cumsum([seg.length for seg in self.segments])])

    def g1_gaps(self) -> list[tuple[float, float]]:
        """Position gap [m] and heading gap [rad] at each joint between segments."""
        return [
            (math.dist(a.end, b.start), _heading_gap(a.end_heading, b.start_heading))
            for a, b in zip(self.segments, self.segments[1:], strict=False)
        ]

    def is_g1(
        self, position_tol: float = G1_POSITION_TOL, heading_tol: float = G1_HEADING_TOL
    ) -> bool:
        """True if consecutive segments meet in position and heading within the tolerances."""
        return all(dp <= position_tol and dh <= heading_tol for dp, dh in self.g1_gaps())

    def poses(self, s: Sequence[float] | np.ndarray) -> np.ndarray:
        """Poses ``(x, y, heading)`` at arc lengths `s` [m], clipped to the path, shape (n, 3)."""
        if not self.segments:
            raise InvalidTrajectoryError("segments: the trajectory is empty")
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        bounds = self.breakpoints
        index = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, len(self.segments) - 1)
        out = np.empty((s.size, 3))
        for i in np.unique(index):
            mask = index == i
            out[mask] = self.segments[i].poses(s[mask] - bounds[i])
        return out

    def pose_at(self, s: float) -> tuple[float, float, float]:
        """Pose ``(x, y, heading)`` at arc length `s` [m] from the start."""
        x, y, heading = self.poses(np.array([s]))[0]
        return (float(x), float(y), float(heading))

    def curvatures(self, s: Sequence[float] | np.ndarray) -> np.ndarray:
        """Signed curvature [1/m] at arc lengths `s` [m]."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        index = np.clip(
            np.searchsorted(self.breakpoints, s, side="right") - 1, 0, len(self.segments) - 1
        )
        kappa = np.array([seg.curvature for seg in self.segments])
        return kappa[index]

    def sample(self, ds: float) -> np.ndarray:
        """Poses every `ds` [m] along the path, both ends included, shape (n, 3)."""
        if not ds > 0:
            raise InvalidTrajectoryError(f"ds: must be > 0, got {ds}")
        count = max(math.ceil(self.length / ds), 1)
        return self.poses(np.linspace(0.0, self.length, count + 1))

    def to_json(self) -> list[dict[str, Any]]:
        return [seg.to_json() for seg in self.segments]

    @classmethod
    def from_json(cls, data: Iterable[dict[str, Any]]) -> Trajectory:
        return cls(tuple(segment_from_json(item) for item in data))
