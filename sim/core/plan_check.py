"""The check every plan passes before it is driven, from a built-in, a plugin or a hand:
start, goal, clearance, and G1 or corners declared to be driven as stop-and-turn."""

from __future__ import annotations

from enum import StrEnum
from typing import TYPE_CHECKING

import planner
from planner.registry import Corners
from sim.errors import PlanRefusedError

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["CORNER_DRIVING", "CornerDriving", "checked_corners"]


class CornerDriving(StrEnum):
    """How a run drives the plan's joints, as its result's ``corners`` says."""

    #: A G1 path: no corners.
    NONE = "none"
    #: Stop, turn in place and go at each corner.
    STOP_AND_TURN = "stop-and-turn"
    #: A polyline whose corners the planner rounded off with arcs.
    FILLETED = "filleted"


#: The values of `CornerDriving`.
CORNER_DRIVING: tuple[str, ...] = tuple(CornerDriving)


def declared_corners(method: str) -> Corners:
    """The corners a method declares (`planner.registry.CORNER_MODES`); ``none`` for a name
    no method has, such as a hand-made plan's."""
    if method not in planner.methods():
        return Corners.NONE
    return Corners(planner.registry.method_info(method).corners)


def checked_corners(
    scenario: Scenario, plan: planner.Plan, corners: str | None = None, *, check: bool = True
) -> CornerDriving:
    """Check `plan` against `scenario` and say how its corners are driven.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The start, the goal and its tolerance, and the obstacles inflated as the scenario
        inflates them.
    plan : planner.Plan
        A found plan.
    corners : str, optional
        ``none`` or ``stop-and-turn``; default what the plan's method declares.
    check : bool
        False checks nothing, and a plan with corners is driven stop-and-turn.

    Returns
    -------
    CornerDriving

    Raises
    ------
    PlanRefusedError
        With the scenario, the method and the first problem, on a plan that does not start
        at the start, ends beyond the goal tolerance, enters an inflated obstacle, or has a
        corner (or a gap) while its corners are not declared ``stop-and-turn``.
    """
    declared = declared_corners(plan.method) if corners is None else corners
    if declared not in planner.registry.CORNER_MODES:
        modes = ", ".join(planner.registry.CORNER_MODES)
        raise PlanRefusedError(f"corners: must be one of {modes}, got {declared!r}")
    trajectory = plan.trajectory
    assert trajectory is not None
    problem = scenario.problem(scenario.robot_radius())
    allow = declared == Corners.STOP_AND_TURN
    problems = []
    if check:
        problems = planner.check_trajectory(
            problem, trajectory, scenario.goal.tolerance, allow_corners=allow
        )
    if problems:
        more = f" (and {len(problems) - 1} more)" if len(problems) > 1 else ""
        hint = ""
        if not allow and problems[0].startswith("corner"):
            hint = " (declare corners='stop-and-turn' to drive it as stop, turn in place, go)"
        raise PlanRefusedError(
            f"{scenario.path}: plan of method {plan.method!r} refused: {problems[0]}{more}{hint}"
        )
    if not trajectory.is_g1():
        return CornerDriving.STOP_AND_TURN
    return CornerDriving.FILLETED if plan.options.get("fillet") else CornerDriving.NONE
