"""The unit frame the planners work in: the world moved and scaled to fit in [-1, 1]².

Every tolerance is a length in this frame, so a world plans the same at any scale and any
offset, and squares of coordinates near 1e154 never overflow.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from planner.trajectory import Arc, Line, Segment, Trajectory

__all__ = ["CONTACT_TOL", "Frame"]

#: Distance under which a point touches a disk, in the unit frame: 1e-7 m in a 10 m world.
CONTACT_TOL = 2e-8


@dataclass(frozen=True, slots=True)
class Frame:
    """World point ``origin + scale * p`` for frame point ``p`` [m]."""

    origin: tuple[float, float]
    scale: float

    @classmethod
    def around(cls, points, radii=()) -> Frame:
        """The frame whose square [-1, 1]² holds `points` (k, 2) and disks of `radii` on
        the first len(radii) of them [m]."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        reach = np.zeros(len(points))
        reach[: len(radii)] = radii
        # Halved before subtracting, so that coordinates near the largest float do not overflow.
        lo = (points - reach[:, None]).min(axis=0) / 2
        hi = (points + reach[:, None]).max(axis=0) / 2
        origin = lo + hi
        scale = float(np.max(hi - lo))
        if not scale > 0:
            scale = max(float(np.abs(origin).max()), 1.0)
        return cls((float(origin[0]), float(origin[1])), scale)

    @classmethod
    def of_world(cls, centers, radii, start, goal, bounds=None) -> Frame:
        """The frame of a world: disks of `centers` (n, 2) and inflated `radii`, the start,
        the goal and the corners of `bounds` (xmin, ymin, xmax, ymax), if any [m]."""
        corners = [] if bounds is None else [bounds[:2], bounds[2:]]
        points = np.vstack([np.reshape(centers, (-1, 2)), [start, goal, *corners]])
        return cls.around(points, radii)

    def to_frame(self, points) -> np.ndarray:
        return (np.asarray(points, dtype=float) - self.origin) / self.scale

    def to_world(self, points) -> np.ndarray:
        return np.asarray(points, dtype=float) * self.scale + self.origin

    def point_to_world(self, p) -> tuple[float, float]:
        """One point in metres, in plain floats: the arithmetic of `to_world`, without
        numpy's cost per call."""
        return (
            float(p[0]) * self.scale + self.origin[0],
            float(p[1]) * self.scale + self.origin[1],
        )

    def segment_to_world(self, segment: Segment) -> Segment:
        if isinstance(segment, Line):
            return Line(self.point_to_world(segment.start), self.point_to_world(segment.end))
        return Arc(
            self.point_to_world(segment.center),
            segment.radius * self.scale,
            segment.start_angle,
            segment.sweep,
        )

    def trajectory_to_world(self, trajectory: Trajectory | None) -> Trajectory | None:
        if trajectory is None:
            return None
        return Trajectory(tuple(self.segment_to_world(s) for s in trajectory.segments))

    def graph_to_world(self, graph: nx.DiGraph) -> nx.DiGraph:
        """The search graph with node positions, edge segments and lengths in metres."""
        for _, data in graph.nodes(data=True):
            data["pos"] = self.point_to_world(data["pos"])
        for _, _, data in graph.edges(data=True):
            data["segments"] = tuple(self.segment_to_world(s) for s in data["segments"])
            data["length"] = data["length"] * self.scale
        return graph
