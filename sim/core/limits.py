"""What a scenario asks of its robot and what the robot will be asked to follow: the reference
along a plan, and the warnings of limits that cut the request, known before a run starts."""

from __future__ import annotations

from typing import TYPE_CHECKING

from planner import Plan, Trajectory
from sim.core.controller import Reference, StopAndTurnReference, reference_for
from sim.core.robot import RobotGeometry
from sim.core.text import plural

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["drive_warnings", "planned_reference", "planned_warnings", "scenario_reference"]


def scenario_reference(
    scenario: Scenario,
    trajectory: Trajectory,
    geometry: RobotGeometry,
    *,
    stop_and_turn: bool = False,
) -> Reference | StopAndTurnReference:
    """The reference the robot of `scenario` follows along `trajectory`: its DDA points at
    the scenario's resolution, walked by the speed profile of its speed and acceleration;
    with `stop_and_turn`, stopping and turning in place at each corner."""
    return reference_for(
        trajectory,
        geometry,
        speed=scenario.robot.speed,
        accel=scenario.robot.accel,
        resolution=scenario.planner.resolution,
        start_heading=scenario.robot.heading,
        stop_and_turn=stop_and_turn,
    )


def drive_warnings(
    scenario: Scenario,
    geometry: RobotGeometry,
    reference: Reference | StopAndTurnReference,
    max_time: float,
) -> tuple[str, ...]:
    """The limits that cut what `scenario` asks of its robot, one sentence each.

    The cruise speed beyond what the wheels allow (with the feedback's headroom), an
    acceleration beyond what the motors and the wheels' grip allow, and an ideal time beyond
    `max_time` [s], after which the run times out whatever the robot does.
    """
    profile = reference.profile
    robot = scenario.robot
    warnings = []
    if profile.speed_capped:
        warnings.append(
            f"robot.speed {robot.speed:g} m/s is beyond what the wheels allow; the robot "
            f"drives at {profile.cruise_speed:.3g} m/s"
        )
    if robot.accel > geometry.max_accel:
        warnings.append(
            f"robot.accel {robot.accel:g} m/s² is beyond what the motors and traction allow "
            f"({geometry.max_accel:.3g} m/s²); the robot lags its reference when speeding up"
        )
    if isinstance(reference, StopAndTurnReference):
        warnings.append(
            f"the path has {plural(len(reference.pieces) - 1, 'corner')}: the robot stops "
            "and turns in place at each"
        )
    if reference.duration > max_time:
        warnings.append(
            f"the ideal time {reference.duration:.3f} s is beyond sim.max_time {max_time:g} s; "
            "the run times out before the reference reaches the goal"
        )
    return tuple(warnings)


def planned_reference(
    scenario: Scenario, plan: Plan, stop_and_turn: bool | None = None
) -> tuple[RobotGeometry, Reference | StopAndTurnReference] | None:
    """The robot of `scenario` and the reference it will follow along `plan`; None without a
    path. `stop_and_turn` defaults to whether the path has corners."""
    if plan.trajectory is None:
        return None
    if stop_and_turn is None:
        stop_and_turn = not plan.trajectory.is_g1()
    geometry = scenario.robot.geometry
    reference = scenario_reference(scenario, plan.trajectory, geometry, stop_and_turn=stop_and_turn)
    return geometry, reference


def planned_warnings(
    scenario: Scenario, plan: Plan, stop_and_turn: bool | None = None
) -> tuple[str, ...]:
    """The warnings a run of `scenario` along `plan` will give (see `drive_warnings`), known
    from the plan alone."""
    planned = planned_reference(scenario, plan, stop_and_turn)
    if planned is None:
        return ()
    geometry, reference = planned
    return drive_warnings(scenario, geometry, reference, scenario.sim.max_time)
