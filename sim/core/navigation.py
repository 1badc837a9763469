"""Navigators: what turns observations into wheel commands (`sim.core.loop.Navigator`).

`PathFollower` is the paper's way: walk the DDA reference of a plan made once on the known
map, and track it. It is the navigator of ``oracle:<method>``.
"""

from __future__ import annotations

from sim.core.controller import (
    Gains,
    Reference,
    StopAndTurnReference,
    TrackingController,
)
from sim.core.loop import Observation, WheelCommand
from sim.core.robot import RobotGeometry

__all__ = ["ORACLE", "PathFollower", "navigator_name"]

#: The navigator kind that plans once on the known map and follows that plan.
ORACLE = "oracle"


def navigator_name(method: str) -> str:
    """The name of the navigator that plans once with `method` and follows the plan.

    Examples
    --------
    >>> navigator_name("exact")
    'oracle:exact'
    """
    return f"{ORACLE}:{method}"


class PathFollower:
    """Follows a DDA reference: the increments fed forward as wheel speeds, and the drift the
    physics adds corrected by the tracking law (`TrackingController`).

    Parameters
    ----------
    reference : Reference or StopAndTurnReference
        The reference along the plan.
    geometry : RobotGeometry
        The robot's wheels and limits.
    period : float
        Time [s] between two commands.
    gains : Gains, optional
        Tracking gains; default `Gains()`.
    """

    __slots__ = ("_controller", "_period")

    def __init__(
        self,
        reference: Reference | StopAndTurnReference,
        geometry: RobotGeometry,
        period: float,
        gains: Gains | None = None,
    ) -> None:
        self._controller = TrackingController(reference, geometry, period, gains)
        self._period = float(period)

    @property
    def period(self) -> float:
        return self._period

    @property
    def reference(self) -> Reference | StopAndTurnReference:
        return self._controller.reference

    def command(self, observation: Observation) -> WheelCommand:
        t = observation.time
        state = observation.state
        left, right = self._controller.wheel_speeds(t, state.x, state.y, state.heading)
        # The sample the speeds steered to: the reference waits for a robot that lags.
        return WheelCommand(left, right, self._controller.target(t))
