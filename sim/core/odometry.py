"""Where a navigator believes the robot is: the physics' pose, or wheel odometry with its drift.

Wheel odometry integrates the wheel joint angles of `sim.core.loop.RobotState.wheel_angles`
with the URDF's wheel radius and the track the rims turn the robot about
(`RobotGeometry.turning_track`), as a robot's own encoders would: each call moves the
pose by the distance the two wheel rims rolled since the last call, along the arc they
describe. Wheel slip, which the physics produces, is what makes it drift.
"""

from __future__ import annotations

import math

from sim.core.loop import Observation
from sim.core.robot import RobotGeometry

__all__ = ["POSE_SOURCES", "PoseSource", "WheelOdometry"]

#: Where a navigator's pose comes from: the physics (ground truth) or wheel odometry.
POSE_SOURCES: tuple[str, ...] = ("physics", "odometry")


class WheelOdometry:
    """Dead reckoning from the wheel angles, started at a known pose.

    Parameters
    ----------
    geometry : RobotGeometry
        Wheel radius and turning track.
    start : tuple of float
        The start pose: x [m], y [m], heading [rad].

    Examples
    --------
    >>> from sim.core.robot import load_robot_geometry
    >>> g = load_robot_geometry()
    >>> odometry = WheelOdometry(g, (0.0, 0.0, 0.0))
    >>> turn = 1.0 / g.wheel_radius  # both rims roll 1 m
    >>> [round(v, 9) for v in odometry.update((0.0, 0.0))]
    [0.0, 0.0, 0.0]
    >>> [round(v, 9) for v in odometry.update((turn, turn))]
    [1.0, 0.0, 0.0]
    """

    __slots__ = ("_half_track", "_last", "_pose", "_radius")

    def __init__(self, geometry: RobotGeometry, start: tuple[float, float, float]) -> None:
        self._radius = float(geometry.wheel_radius)
        self._half_track = 0.5 * float(geometry.turning_track)
        self._pose = (float(start[0]), float(start[1]), float(start[2]))
        self._last: tuple[float, float] | None = None

    @property
    def pose(self) -> tuple[float, float, float]:
        """The pose so far: x [m], y [m], heading [rad] (not wrapped)."""
        return self._pose

    def update(self, wheel_angles: tuple[float, float]) -> tuple[float, float, float]:
        """Move by what the wheels turned since the last call (nothing on the first) and
        return the new pose."""
        left, right = float(wheel_angles[0]), float(wheel_angles[1])
        if self._last is not None:
            rolled_left = (left - self._last[0]) * self._radius
            rolled_right = (right - self._last[1]) * self._radius
            ds = 0.5 * (rolled_left + rolled_right)
            dtheta = (rolled_right - rolled_left) / (2.0 * self._half_track)
            x, y, heading = self._pose
            # Along the chord of the arc the axle's midpoint drove.
            turning = abs(dtheta) > 1e-12
            chord = 2.0 * ds / dtheta * math.sin(0.5 * dtheta) if turning else ds
            middle = heading + 0.5 * dtheta
            self._pose = (x + chord * math.cos(middle), y + chord * math.sin(middle),
                          heading + dtheta)  # fmt: skip
        self._last = (left, right)
        return self._pose


class PoseSource:
    """A navigator's pose: the observation's (the physics) or wheel odometry's.

    Parameters
    ----------
    kind : str
        One of `POSE_SOURCES`.
    geometry : RobotGeometry
        For odometry: the wheel radius and track.
    start : tuple of float
        For odometry: the start pose x [m], y [m], heading [rad].

    Raises
    ------
    ValueError
        If `kind` is not one of `POSE_SOURCES`.
    """

    __slots__ = ("_odometry", "kind")

    def __init__(
        self, kind: str, geometry: RobotGeometry, start: tuple[float, float, float]
    ) -> None:
        if kind not in POSE_SOURCES:
            raise ValueError(f"pose: must be one of {', '.join(POSE_SOURCES)}, got {kind!r}")
        self.kind = kind
        self._odometry = WheelOdometry(geometry, start) if kind == "odometry" else None

    def pose(self, observation: Observation) -> tuple[float, float, float]:
        """The pose x [m], y [m], heading [rad] the navigator acts on for `observation`."""
        if self._odometry is None:
            state = observation.state
            return (state.x, state.y, state.heading)
        return self._odometry.update(observation.state.wheel_angles)
