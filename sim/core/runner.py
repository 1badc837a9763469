"""One scenario run: plan, build the world, drive the robot along the path, report a `RunResult`.

Everything in the result but `wall_time` and `realtime_factor` depends only on the inputs,
so two runs of one scenario give the same JSON.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import planner
from planner.geometry import arc_min_distances, segment_distances
from planner.trajectory import Arc, Trajectory
from sim.core.controller import Gains, TrackingController, reference_for
from sim.core.plan_check import checked_corners
from sim.core.robot import RobotGeometry, load_robot_geometry
from sim.core.world import World

__all__ = ["STATUSES", "Contact", "RobotState", "RunResult", "cross_track_errors", "run"]

#: Every status a run can end with.
STATUSES: tuple[str, ...] = ("arrived", "collided", "timeout", "no_path")


@dataclass(frozen=True, slots=True)
class Contact:
    """The first contact with one obstacle in one episode of touching it.

    Attributes
    ----------
    time : float
        Simulated time [s] of the step after which the contact was seen.
    obstacle : int
        Index of the obstacle in the scenario's ``[[obstacles]]``.
    point : tuple of float
        Contact point on the obstacle's surface (x, y, z) [m].
    """

    time: float
    obstacle: int
    point: tuple[float, float, float]

    def to_json(self) -> dict[str, Any]:
        return {"time": self.time, "obstacle": self.obstacle, "point": list(self.point)}


@dataclass(frozen=True, slots=True)
class RobotState:
    """What an observer sees at one control step.

    Attributes
    ----------
    x, y : float
        Robot position [m] (the wheel axle's midpoint).
    heading : float
        Robot heading [rad].
    reference : tuple of float
        Reference pose (x [m], y [m], heading [rad]) the controller steers towards.
    wheel_speeds : tuple of float
        Commanded left and right wheel speeds [rad/s].
    """

    x: float
    y: float
    heading: float
    reference: tuple[float, float, float]
    wheel_speeds: tuple[float, float]


#: ``observer(world, t, state)``, called at every control step with simulated time [s].
Observer = Callable[[World, float, RobotState], None]


@dataclass(frozen=True, slots=True)
class RunResult:
    """The outcome of one run (DESIGN §5).

    Attributes
    ----------
    scenario : str
        Scenario name.
    method : str
        Planning method.
    status : str
        ``arrived``: the reference finished and the robot stopped within the goal tolerance,
        without touching anything. ``collided``: the robot touched an obstacle; by default
        the run stops at the first contact. ``timeout``: neither happened within the maximum
        simulated time. ``no_path``: the planner found no path, and nothing was simulated.
    arrival_time : float or None
        Simulated time [s] at which the robot reached the goal; None if it did not.
    ideal_time : float or None
        Arrival time [s] of a robot that follows the speed profile exactly, in-place turn
        included.
    planned_length : float or None
        Length [m] of the planned trajectory.
    driven_length : float
        Length [m] of the path the robot's base origin drove, sampled every step.
    contacts : tuple of Contact
        Robot-obstacle contacts: the first point of each episode of touching an obstacle.
    min_clearance : float or None
        Smallest distance [m] between the robot footprint and a real (un-inflated) obstacle
        surface over the run; None without obstacles.
    max_cross_track_error, rms_cross_track_error : float or None
        Largest and RMS distance [m] from the robot to the planned trajectory, over all steps.
    steps : int
        Physics steps simulated.
    wall_time : float
        Wall-clock time [s] of the simulation loop.
    realtime_factor : float or None
        Simulated time per wall-clock time.
    plan_time_s : float or None
        Planning time [s] when `run` planned; None when it was handed the plan.
    renderer : str or None
        The renderer of a video made of the run; None without one.
    corners : str
        How the path's joints were driven: ``none`` (a G1 path), ``stop-and-turn`` (stop,
        turn in place and go at each corner) or ``filleted`` (corners rounded off by the
        planner); see `sim.core.plan_check.CORNER_DRIVING`.
    plan_checked : bool
        False if the plan was driven without the check (``run(..., check=False)``).
    """

    scenario: str
    method: str
    status: str
    arrival_time: float | None
    ideal_time: float | None
    planned_length: float | None
    driven_length: float
    contacts: tuple[Contact, ...]
    min_clearance: float | None
    max_cross_track_error: float | None
    rms_cross_track_error: float | None
    steps: int
    wall_time: float
    realtime_factor: float | None
    plan_time_s: float | None = None
    renderer: str | None = None
    corners: str = "none"
    plan_checked: bool = True

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: must be one of {', '.join(STATUSES)}, got {self.status!r}")

    @property
    def arrived(self) -> bool:
        return self.status == "arrived"

    def to_json(self) -> dict[str, Any]:
        """The result as JSON-ready values (no NaN or infinity)."""
        return {
            "scenario": self.scenario,
            "method": self.method,
            "status": self.status,
            "arrival_time": self.arrival_time,
            "ideal_time": self.ideal_time,
            "planned_length": self.planned_length,
            "driven_length": self.driven_length,
            "contacts": [contact.to_json() for contact in self.contacts],
            "min_clearance": self.min_clearance,
            "max_cross_track_error": self.max_cross_track_error,
            "rms_cross_track_error": self.rms_cross_track_error,
            "steps": self.steps,
            "wall_time": self.wall_time,
            "realtime_factor": self.realtime_factor,
            "plan_time_s": self.plan_time_s,
            "renderer": self.renderer,
            "corners": self.corners,
            "plan_checked": self.plan_checked,
        }


def cross_track_errors(trajectory: Trajectory, positions) -> np.ndarray:
    """Distance [m] from each of `positions` (shape (n, 2)) to the nearest point of
    `trajectory`, exact on lines and arcs.

    Examples
    --------
    >>> from planner import Line
    >>> cross_track_errors(Trajectory([Line((0, 0), (2, 0))]), [[1, 0.1], [3, 0]]).round(6)
    array([0.1, 1. ])
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 2)
    best = np.full(len(positions), np.inf)
    for segment in trajectory.segments:
        if isinstance(segment, Arc):
            distance = arc_min_distances(
                segment.center, segment.radius, segment.start_angle, segment.sweep, positions
            )
        else:
            distance = segment_distances(segment.start, segment.end, positions)
        np.minimum(best, distance, out=best)
    return best


def run(
    scenario,
    method: str | None = None,
    *,
    plan: planner.Plan | Trajectory | None = None,
    corners: str | None = None,
    check: bool = True,
    max_time: float | None = None,
    observer: Observer | None = None,
    gains: Gains | None = None,
    stop_on_contact: bool = True,
) -> RunResult:
    """Plan `scenario` and drive the simulated robot along the path.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario.
    method : str, optional
        Planning method; default the scenario's ``planner.method``.
    plan : planner.Plan or planner.Trajectory, optional
        Drive this plan instead of planning (its method is reported; a bare trajectory is
        reported as `method`, default ``hand-made``). Every plan is checked first (see
        `sim.core.plan_check.checked_corners`).
    corners : str, optional
        ``none`` or ``stop-and-turn``: whether the plan's corners are to be driven as stop,
        turn in place, go; default what its method declares (``none`` for a hand-made
        plan).
    check : bool
        Check the plan before driving it (the default). False drives it unchecked, as the
        tests of the contact physics do with a path through an obstacle; the result then
        says ``plan_checked: false``.
    max_time : float, optional
        Simulated time [s] after which the run times out; default the scenario's
        ``sim.max_time``.
    observer : callable, optional
        ``observer(world, t, state)``, called at every control step before the wheel speeds
        are applied, with the simulated time `t` [s] and a `RobotState`.
    gains : Gains, optional
        Tracking gains; default `Gains()`.
    stop_on_contact : bool
        End the run at the first contact (the default), or drive on and record the first
        contact of every touching episode; the status is ``collided`` either way.

    Returns
    -------
    RunResult

    Raises
    ------
    sim.core.scenario.ScenarioError
        If the robot's URDF cannot be read or the start or goal lies in an obstacle.
    planner.PlannerError
        If the method or a planner option is invalid.
    sim.errors.PlanRefusedError
        If the plan misses the start or the goal, enters an inflated obstacle, or has an
        undeclared corner.
    """
    geometry = load_robot_geometry(scenario.robot.urdf)
    planned_here = plan is None
    if plan is None:
        plan = scenario.plan(method)
    elif isinstance(plan, Trajectory):
        problem = scenario.problem(scenario.robot_radius())
        plan = planner.plan_from_trajectory(problem, plan, method or "hand-made")
    limit = float(scenario.sim.max_time if max_time is None else max_time)
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"max_time: must be finite and > 0, got {max_time}")
    if not plan.found or plan.trajectory is None:
        result = RunResult(
            scenario=scenario.name, method=plan.method, status="no_path", arrival_time=None,
            ideal_time=None, planned_length=None, driven_length=0.0, contacts=(),
            min_clearance=None, max_cross_track_error=None, rms_cross_track_error=None,
            steps=0, wall_time=0.0, realtime_factor=None,
        )  # fmt: skip
    else:
        driving = checked_corners(scenario, plan, corners, check=check)
        result = _simulate(scenario, plan, geometry, limit, observer, gains, stop_on_contact,
                           stop_and_turn=driving == "stop-and-turn")  # fmt: skip
        result = dataclasses.replace(result, corners=driving, plan_checked=check)
    return dataclasses.replace(result, plan_time_s=plan.plan_time) if planned_here else result


def _simulate(
    scenario,
    plan: planner.Plan,
    geometry: RobotGeometry,
    max_time: float,
    observer: Observer | None,
    gains: Gains | None,
    stop_on_contact: bool,
    stop_and_turn: bool = False,
) -> RunResult:
    trajectory = plan.trajectory
    assert trajectory is not None
    timestep = float(scenario.sim.timestep)
    reference = reference_for(
        trajectory,
        geometry,
        speed=scenario.robot.speed,
        accel=scenario.robot.accel,
        resolution=scenario.planner.resolution,
        start_heading=scenario.robot.heading,
        stop_and_turn=stop_and_turn,
    )
    controller = TrackingController(
        reference, geometry, timestep, scenario.goal.position, scenario.goal.tolerance, gains
    )
    # The last step may start before max_time; a tiny slack keeps round-off from adding one.
    max_steps = math.ceil(max_time / timestep - 1e-9)

    with World(timestep, scenario.obstacles) as world:
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        xs: list[float] = []
        ys: list[float] = []
        contacts: list[Contact] = []
        status = "timeout"
        arrival_time = None
        pose = world.robot_pose
        command = controller.wheel_speeds
        arrived = controller.arrived
        set_wheels = world.set_wheel_speeds
        step = world.step
        touching = world.obstacle_contacts
        touched_before: set[int] = set()
        started = time.perf_counter()
        steps = 0
        while True:
            t = steps * timestep
            x, y, heading = pose()
            xs.append(x)
            ys.append(y)
            if arrived(t, x, y):
                status = "arrived"
                arrival_time = t
                set_wheels(0.0, 0.0)
                break
            if steps >= max_steps:
                break
            left, right = command(t, x, y, heading)
            if observer is not None:
                target = controller.target(t)
                state = RobotState(
                    x, y, heading, (target.x, target.y, target.heading), (left, right)
                )
                observer(world, t, state)
            set_wheels(left, right)
            step()
            steps += 1
            found = touching((x, y))
            if found:
                now_touching = {contact.obstacle for contact in found}
                for contact in found:
                    # A new episode: not touched after the previous step.
                    if contact.obstacle not in touched_before:
                        touched_before.add(contact.obstacle)
                        contacts.append(Contact(steps * timestep, contact.obstacle, contact.point))
                touched_before = now_touching
                if stop_on_contact:
                    x, y, _ = pose()
                    xs.append(x)
                    ys.append(y)
                    break
            elif touched_before:
                touched_before = set()
        wall_time = time.perf_counter() - started
        if contacts:
            status = "collided"
        positions = np.column_stack([xs, ys])
        # The footprint of the body that makes the contacts, whatever radius was planned for.
        clearance = world.clearances(positions) - geometry.footprint_radius

    errors = cross_track_errors(trajectory, positions)
    driven = float(np.hypot(*np.diff(positions, axis=0).T).sum()) if len(positions) > 1 else 0.0
    simulated = steps * timestep
    return RunResult(
        scenario=scenario.name,
        method=plan.method,
        status=status,
        arrival_time=arrival_time,
        ideal_time=reference.duration,
        planned_length=trajectory.length,
        driven_length=driven,
        contacts=tuple(contacts),
        min_clearance=float(clearance.min()) if len(scenario.obstacles) else None,
        max_cross_track_error=float(errors.max()),
        rms_cross_track_error=float(np.sqrt(np.mean(errors * errors))),
        steps=steps,
        wall_time=wall_time,
        realtime_factor=simulated / wall_time if wall_time > 0 else None,
    )
