"""What a scenario asks of its robot and what the robot will be asked to follow: the reference
along a plan, and the warnings of limits that cut the request, known before a run starts."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner import Plan, Trajectory
from sim.core.controller import LimitCut, Reference, StopAndTurnReference, reference_for
from sim.core.drive import LIMIT_NAMES, DriveModel
from sim.core.robot import RobotGeometry
from sim.core.text import plural
from sim.core.world import surface_clearances

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = [
    "REGULATE_MIN_SPEED",
    "CrossTrack",
    "drive_warnings",
    "limit_warning",
    "planned_reference",
    "planned_warnings",
    "regulated_speeds",
    "scenario_reference",
]


#: The slowest speed [m/s] `regulated_speeds` asks for, unless the cruise speed is slower:
#: the default ``regulated_linear_scaling_min_speed`` of nav2's Regulated Pure Pursuit.
REGULATE_MIN_SPEED = 0.25


def regulated_speeds(scenario, geometry: RobotGeometry, points) -> np.ndarray:
    """The speed [m/s] ``robot.regulate`` allows at each of `points` (shape (n, 2)) [m]: the
    cruise speed, scaled down within that clearance of the obstacles and walls.

    As the cost-regulated velocity scaling of nav2's Regulated Pure Pursuit, with its
    ``cost_scaling_gain`` of 1: where the robot's footprint (its URDF's) at a point keeps a
    clearance ``d`` below ``robot.regulate`` ``D`` from the nearest surface, the speed is
    ``robot.speed · d / D``, but never below `REGULATE_MIN_SPEED` (or the cruise speed, if
    that is slower). With ``robot.regulate`` 0, the cruise speed everywhere.
    """
    robot = scenario.robot
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    cruise = np.full(len(points), float(robot.speed))
    if not robot.regulate > 0:
        return cruise
    centers = [obstacle.center for obstacle in scenario.obstacles]
    radii = [obstacle.radius for obstacle in scenario.obstacles]
    clearance = surface_clearances(points, centers, radii, scenario.field.bounds)
    clearance -= geometry.footprint_radius
    scale = np.clip(clearance / robot.regulate, 0.0, 1.0)
    return np.maximum(cruise * scale, min(REGULATE_MIN_SPEED, float(robot.speed)))


def scenario_reference(
    scenario: Scenario,
    trajectory: Trajectory,
    geometry: RobotGeometry,
    *,
    stop_and_turn: bool = False,
) -> Reference | StopAndTurnReference:
    """The reference the robot of `scenario` follows along `trajectory`: its DDA points at
    the scenario's resolution, walked by the speed profile of its speed and acceleration
    (slowing near obstacles as `regulated_speeds` says, with ``robot.regulate``); with
    `stop_and_turn`, stopping and turning in place at each corner."""
    regulate = scenario.robot.regulate > 0
    return reference_for(
        trajectory,
        geometry,
        speed=scenario.robot.speed,
        accel=scenario.robot.accel,
        resolution=scenario.planner.resolution,
        start_heading=scenario.robot.heading,
        stop_and_turn=stop_and_turn,
        ceiling=(lambda points: regulated_speeds(scenario, geometry, points)) if regulate else None,
    )


#: What each limit of `sim.core.drive` is, in a warning.
_CAUSES = {
    "rim": "the wheels' top speed",
    "scrub": "the outer wheels' torque-speed lines, which must keep a skid-steer turn sliding,",
    "lateral": "the lateral acceleration the driven wheels' grip holds",
    "tip": "the lateral acceleration that keeps the inner wheel on the ground",
    "yaw": "the yaw acceleration the motors and the grip give at a curvature step",
    "drift": "the drift of a skid-steer body out of its turn, which its heading must lead "
    "the path by,",
    "torque": "the motors' torque-speed lines",
    "traction": "the driven wheels' grip",
}


def limit_warning(
    cut: LimitCut, *, tips_first: bool = False, cruise_speed: float | None = None
) -> str:
    """One sentence for `cut`: the limit by name, what it is, how much it cut and where;
    for the rims, with the `cruise_speed` [m/s] they allow on a line when it is below the
    requested speed.

    Examples
    --------
    >>> import textwrap
    >>> cut = LimitCut("rim", 3.2, (1.0, 2.5), 1.36, 2.0, 0.4)
    >>> print(textwrap.fill(limit_warning(cut), 90))
    rim: the wheels' top speed holds the robot to 1.36 m/s, 0.64 m/s below robot.speed 2 m/s,
    at s = 3.20 m (1.00, 2.50); it sets the speed over 0.40 m of the path
    """
    cause = _CAUSES["tip" if cut.limit == "lateral" and tips_first else cut.limit]
    where = f"at s = {cut.arc_length:.2f} m ({cut.position[0]:.2f}, {cut.position[1]:.2f})"
    short = cut.requested - cut.allowed
    if cut.limit in ("torque", "traction"):
        doing = "braking" if cut.braking else "speeding up"
        return (
            f"{cut.limit}: {cause} give at most {cut.allowed:.3g} m/s² {doing}, {short:.2g} m/s² "
            f"below robot.accel {cut.requested:g} m/s², {where}; they set the speed over "
            f"{cut.length:.2f} m of the path"
        )
    line = (
        f" (on a line, {cruise_speed:.3g} m/s)"
        if cruise_speed is not None and cruise_speed < cut.requested
        else ""
    )
    return (
        f"{cut.limit}: {cause} holds the robot to {cut.allowed:.3g} m/s{line}, {short:.2g} m/s "
        f"below robot.speed {cut.requested:g} m/s, {where}; it sets the speed over "
        f"{cut.length:.2f} m of the path"
    )


@dataclass(frozen=True, slots=True)
class CrossTrack:
    """The robot's largest distance from its path in a run, and where it was.

    Attributes
    ----------
    error : float
        Distance [m] from the planned trajectory.
    time : float
        Simulated time [s] it was reached.
    position : tuple of float
        The robot's position (x, y) [m] then.
    """

    error: float
    time: float
    position: tuple[float, float]


def drive_warnings(
    scenario: Scenario,
    geometry: RobotGeometry,
    reference: Reference | StopAndTurnReference,
    max_time: float,
    *,
    cross_track: CrossTrack | None = None,
) -> tuple[str, ...]:
    """The limits that cut what `scenario` asks of its robot, one sentence each.

    Each limit of the robot that holds the speed profile below ``robot.speed`` or its
    acceleration below ``robot.accel`` somewhere (``rim``, ``lateral``, ``yaw``, ``torque``,
    ``traction``; see `sim.core.drive`), named, with where it cut most and by how much
    (`limit_warning`); corners driven as stop-and-turn; an ideal time beyond `max_time`
    [s], after which the run times out whatever the robot does; and, after a run, a
    `cross_track` error beyond ``planner.clearance``, which the plan left as the margin to
    the obstacles. The scenario's own ``robot.regulate`` is not a warning.
    """
    pieces = reference.pieces if isinstance(reference, StopAndTurnReference) else (reference,)
    tips_first = DriveModel.of(geometry).tips_first
    worst: dict[str, LimitCut] = {}
    for piece in pieces:
        for cut in piece.profile.cuts:
            if cut.limit not in LIMIT_NAMES:
                continue
            known = worst.get(cut.limit)
            if known is None or cut.allowed < known.allowed:
                length = cut.length + (known.length if known is not None else 0.0)
                worst[cut.limit] = dataclasses.replace(cut, length=length)
            else:
                worst[cut.limit] = dataclasses.replace(known, length=known.length + cut.length)
    cruise = reference.profile.cruise_speed
    warnings = [
        limit_warning(worst[name], tips_first=tips_first, cruise_speed=cruise)
        for name in LIMIT_NAMES
        if name in worst
    ]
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
    clearance = scenario.planner.clearance
    if cross_track is not None and cross_track.error > clearance:
        x, y = cross_track.position
        warnings.append(
            f"cross-track: the robot left its path by {1000 * cross_track.error:.0f} mm at "
            f"t = {cross_track.time:.2f} s ({x:.2f}, {y:.2f}), beyond planner.clearance "
            f"{1000 * clearance:g} mm: it came closer to the obstacles than planned"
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
