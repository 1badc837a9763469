"""The check every plan passes before it is driven, from a built-in, a plugin or a hand:
start, goal, clearance, and G1 or corners declared to be driven as stop-and-turn."""

from __future__ import annotations

import planner
from sim.errors import PlanRefusedError

__all__ = ["CORNER_DRIVING", "checked_corners"]

#: How a run drives the plan's joints, as its result's ``corners`` says: ``none`` (a G1
#: path), ``stop-and-turn`` (stop, turn in place, go at each corner), or ``filleted`` (a
#: polyline whose corners the planner rounded off with arcs).
CORNER_DRIVING: tuple[str, ...] = ("none", "stop-and-turn", "filleted")


def declared_corners(method: str) -> str:
    """The corners a method declares (`planner.registry.CORNER_MODES`); ``none`` for a name
    no method has, such as a hand-made plan's."""
    if method not in planner.methods():
        return "none"
    return planner.registry.method_info(method).corners


def checked_corners(
    scenario, plan: planner.Plan, corners: str | None = None, *, check: bool = True
) -> str:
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
    str
        One of `CORNER_DRIVING`.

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
    allow = declared == "stop-and-turn"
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
        return "stop-and-turn"
    return "filleted" if plan.options.get("fillet") else "none"
