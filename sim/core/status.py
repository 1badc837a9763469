"""How a run ends: `RunStatus`, beside the planner's `PlanStatus`."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["STATUSES", "RunStatus"]


class RunStatus(StrEnum):
    """The outcome of one run; each value is the string the run's JSON holds.

    ``ARRIVED``: the robot settled within the goal tolerance without touching anything.
    ``COLLIDED``: it touched an obstacle. ``TIMEOUT``: neither within the maximum simulated
    time. ``NO_PATH``: the planner found no path, and nothing was simulated.
    """

    ARRIVED = "arrived"
    COLLIDED = "collided"
    TIMEOUT = "timeout"
    NO_PATH = "no_path"


#: Every status a run can end with, as strings.
STATUSES: tuple[str, ...] = tuple(status.value for status in RunStatus)
