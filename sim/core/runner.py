"""One scenario run: plan, build the world, drive the robot along the path, report a `RunResult`.

Everything in the result but `wall_time` and `realtime_factor` depends only on the inputs,
so two runs of one scenario give the same JSON. What the result says comes from the physics:
arrival from the robot's own state, contacts from every robot-obstacle point that carries
force or nearly touches.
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
from sim.core.controller import (
    Gains,
    PathProgress,
    Reference,
    TrackingController,
)
from sim.core.limits import CrossTrack, drive_warnings, scenario_reference
from sim.core.plan_check import checked_corners
from sim.core.robot import RobotGeometry, load_robot_geometry
from sim.core.status import STATUSES, RunStatus
from sim.core.world import ObstacleContact, World

__all__ = [
    "CONTACT_CLEAR_HOLD",
    "STATUSES",
    "Contact",
    "ContactEpisodes",
    "GoalSettle",
    "RobotState",
    "RunResult",
    "RunStatus",
    "cross_track_errors",
    "run",
]

#: Time [s] the robot must stay clear of an obstacle before touching it again is a new
#: episode: a graze that Bullet resolves over a few steps is one touch, not many.
CONTACT_CLEAR_HOLD = 0.1


@dataclass(frozen=True, slots=True)
class Contact:
    """One episode of touching one obstacle.

    Attributes
    ----------
    time : float
        Simulated time [s] of the step after which the touch was first seen.
    obstacle : int
        Index of the obstacle in the scenario's ``[[obstacles]]``, or ``-1 - k`` for wall k
        of `sim.core.world.WALLS` (-1 the wall at ``field.bounds``' xmin, ..., -4 at ymax).
    point : tuple of float
        First contact point on the obstacle's surface (x, y, z) [m].
    peak_penetration : float
        Deepest overlap [m] of robot and obstacle in the episode; 0 if they only grazed.
    impulse : float
        Normal impulse [N s] the obstacle gave the robot over the episode.
    """

    time: float
    obstacle: int
    point: tuple[float, float, float]
    peak_penetration: float = 0.0
    impulse: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "time": self.time,
            "obstacle": self.obstacle,
            "point": list(self.point),
            "peak_penetration": self.peak_penetration,
            "impulse": self.impulse,
        }


class ContactEpisodes:
    """Robot-obstacle contact points, step by step, gathered into episodes per obstacle.

    An episode starts at the first contact with an obstacle and ends only once the robot has
    been clear of it for `clear_hold` [s]; touching it again before then continues it.

    Parameters
    ----------
    timestep : float
        Physics time step [s], to turn forces into impulses.
    clear_hold : float
        Time [s] clear of an obstacle that ends an episode.

    Examples
    --------
    >>> from sim.core.world import ObstacleContact
    >>> touch = (ObstacleContact(2, (1.0, 0.0, 0.1), -0.001, 5.0),)
    >>> episodes = ContactEpisodes(0.01)
    >>> for k, seen in enumerate([touch, (), touch, (), *[()] * 20, touch]):
    ...     _ = episodes.observe(k * 0.01, seen)
    >>> [(round(c.time, 2), c.obstacle, round(c.impulse, 3)) for c in episodes.episodes()]
    [(0.0, 2, 0.1), (0.24, 2, 0.05)]
    """

    __slots__ = ("_closed", "_hold", "_open", "_timestep")

    def __init__(self, timestep: float, clear_hold: float = CONTACT_CLEAR_HOLD) -> None:
        self._timestep = float(timestep)
        self._hold = float(clear_hold)
        # obstacle -> [start time, point, peak penetration, impulse, last time touched]
        self._open: dict[int, list] = {}
        self._closed: list[tuple[int, list]] = []

    def observe(self, t: float, contacts: tuple[ObstacleContact, ...]) -> bool:
        """Record the contact points seen after the step ending at `t` [s]; True if one of
        them starts a new episode."""
        started = False
        open_ = self._open
        for contact in contacts:
            episode = open_.get(contact.obstacle)
            if episode is None:
                episode = [t, contact.point, 0.0, 0.0, t]
                open_[contact.obstacle] = episode
                started = True
            episode[2] = max(episode[2], -contact.distance)
            episode[3] += contact.normal_force * self._timestep
            episode[4] = t
        if open_:
            for obstacle in [o for o, e in open_.items() if t - e[4] >= self._hold - 1e-12]:
                self._closed.append((obstacle, open_.pop(obstacle)))
        return started

    def episodes(self) -> tuple[Contact, ...]:
        """Every episode so far, ended or not, in the order they started."""
        every = self._closed + list(self._open.items())
        every.sort(key=lambda item: (item[1][0], item[0]))
        return tuple(
            Contact(start, obstacle, tuple(point), peak, impulse)
            for obstacle, (start, point, peak, impulse, _) in every
        )


class GoalSettle:
    """Arrival read from the robot's state: within `tolerance` [m] of `goal`, with its speed
    below `speed` [m/s] and its yaw rate below `yaw_rate` [rad/s], without a break for
    `hold` [s]. The arrival time is the start of that hold.

    Examples
    --------
    >>> settle = GoalSettle((1.0, 0.0), 0.05, speed=0.01, yaw_rate=0.05, hold=0.1)
    >>> [settle.update(t / 100, 1.0, 0.0, 0.0, 0.0) for t in range(12)][-3:]
    [None, 0.0, 0.0]
    """

    __slots__ = ("_goal", "_hold", "_since", "_speed", "_tolerance", "_yaw_rate")

    def __init__(
        self,
        goal: tuple[float, float],
        tolerance: float,
        *,
        speed: float,
        yaw_rate: float,
        hold: float,
    ) -> None:
        self._goal = (float(goal[0]), float(goal[1]))
        self._tolerance = float(tolerance)
        self._speed = float(speed)
        self._yaw_rate = float(yaw_rate)
        self._hold = float(hold)
        self._since: float | None = None

    def inside(self, x: float, y: float) -> bool:
        """True if (x, y) [m] lies within the goal tolerance."""
        return math.hypot(x - self._goal[0], y - self._goal[1]) <= self._tolerance

    def update(self, t: float, x: float, y: float, speed: float, yaw_rate: float) -> float | None:
        """Feed the state at `t` [s]; returns the arrival time [s] once the hold is complete."""
        still = self.inside(x, y) and speed <= self._speed and abs(yaw_rate) <= self._yaw_rate
        if not still:
            self._since = None
            return None
        if self._since is None:
            self._since = t
        return self._since if t - self._since >= self._hold - 1e-12 else None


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
        Wheel speeds [rad/s] the motors are asked for.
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
    """The outcome of one run; `to_json` is what `testbed run --out` writes.

    Attributes
    ----------
    scenario : str
        Scenario name.
    method : str
        Planning method.
    status : RunStatus
        How the run ended (a `str`, as the JSON has it): ``arrived``, ``collided``,
        ``timeout`` or ``no_path``. By default a run stops at its first contact.
    arrival_time : float or None
        Simulated time [s] at which the robot settled at the goal (the start of the settle
        hold); None if it did not. It may be earlier or later than `ideal_time`.
    ideal_time : float or None
        Time [s] the reference takes to the goal along the speed profile, in-place turn
        included.
    planned_length : float or None
        Length [m] of the planned trajectory.
    driven_length : float
        Length [m] of the path the robot's base origin drove, sampled every step.
    contacts : tuple of Contact
        Robot-obstacle contact episodes, in the order they started.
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
    max_lag : float or None
        Largest distance [m] the robot fell behind the reference sample it steered to,
        along the reference's heading; negative if it was always ahead. The reference
        waits for a robot that falls behind (`sim.core.controller.TrackingController`), so
        this stays within about its look-ahead; `max_lag_time` says how late the robot ran.
    max_lag_time : float or None
        Largest time [s] the robot ran behind the speed profile: the simulated time less
        the profile's time at the robot's progress along the path (the arc length of its
        nearest DDA point), over the steps on which it moved on along the path faster than
        ``goal.settle_speed``; zero if it never fell behind.
    max_overspeed : float or None
        Largest amount [m/s] by which the robot's speed exceeded the reference's.
    wheel_slip : float or None
        Slip [-] of the wheel that slipped most: how far its rim rolled against how far its
        hub moved over the ground, ``|rolled - moved| / moved``.
    cruise_speed : float or None
        The cruise speed [m/s] driven: ``robot.speed``, or less where the wheels cap it.
    warnings : tuple of str
        Limits that cut what the scenario asked for, and a cross-track error beyond the
        planner's clearance (see `drive_warnings`).
    nav_metric : float or None
        The BARN navigation metric (`sim.core.scenario.MetricSpec.score`) when the scenario
        has a ``[metric]`` table; None without one.
    corners : str
        How the path's joints were driven: ``none`` (a G1 path), ``stop-and-turn`` (stop,
        turn in place and go at each corner) or ``filleted`` (corners rounded off by the
        planner); see `sim.core.plan_check.CORNER_DRIVING`.
    plan_checked : bool
        False if the plan was driven without the check (``run(..., check=False)``).
    """

    scenario: str
    method: str
    status: RunStatus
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
    max_lag: float | None = None
    max_overspeed: float | None = None
    wheel_slip: float | None = None
    cruise_speed: float | None = None
    warnings: tuple[str, ...] = ()
    nav_metric: float | None = None
    corners: str = "none"
    plan_checked: bool = True
    max_lag_time: float | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: must be one of {', '.join(STATUSES)}, got {self.status!r}")
        object.__setattr__(self, "status", RunStatus(self.status))

    @property
    def arrived(self) -> bool:
        return self.status is RunStatus.ARRIVED

    def to_json(self) -> dict[str, Any]:
        """The result as JSON-ready values (no NaN or infinity)."""
        return {
            "scenario": self.scenario,
            "method": self.method,
            "status": self.status.value,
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
            "max_lag": self.max_lag,
            "max_lag_time": self.max_lag_time,
            "max_overspeed": self.max_overspeed,
            "wheel_slip": self.wheel_slip,
            "cruise_speed": self.cruise_speed,
            "warnings": list(self.warnings),
            "nav_metric": self.nav_metric,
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
        End the run at the first contact (the default), or drive on and record every
        contact episode; the status is ``collided`` either way.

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
            scenario=scenario.name, method=plan.method, status=RunStatus.NO_PATH,
            arrival_time=None, ideal_time=None, planned_length=None, driven_length=0.0,
            contacts=(), min_clearance=None, max_cross_track_error=None,
            rms_cross_track_error=None, steps=0, wall_time=0.0, realtime_factor=None,
        )  # fmt: skip
    else:
        driving = checked_corners(scenario, plan, corners, check=check)
        reference = scenario_reference(
            scenario, plan.trajectory, geometry, stop_and_turn=driving == "stop-and-turn"
        )
        trace = _drive(scenario, reference, geometry, limit, observer, gains, stop_on_contact)
        result = _result(scenario, plan, geometry, reference, trace, limit)
        result = dataclasses.replace(result, corners=driving, plan_checked=check)
    if planned_here:
        result = dataclasses.replace(result, plan_time_s=plan.plan_time)
    return dataclasses.replace(
        result, nav_metric=scenario.nav_metric(result.status, result.arrival_time)
    )


@dataclass(frozen=True, slots=True)
class _Trace:
    """What the stepping loop recorded, one row per control step (plus the final pose)."""

    poses: np.ndarray  # (n + 1, 3): x [m], y [m], heading [rad]
    references: np.ndarray  # (n, 4): x [m], y [m], heading [rad], arc length [m]
    wheel_angles: np.ndarray  # (n + 1, 2) [rad]
    contacts: tuple[Contact, ...]
    arrival_time: float | None
    steps: int
    wall_time: float
    clearance: np.ndarray  # (n + 1,) footprint to the nearest obstacle surface [m]


def _drive(
    scenario,
    reference: Reference,
    geometry: RobotGeometry,
    max_time: float,
    observer: Observer | None,
    gains: Gains | None,
    stop_on_contact: bool,
) -> _Trace:
    """The stepping loop: read the robot, command its wheels, step, look for contacts, until
    it has settled at the goal, touched an obstacle (if `stop_on_contact`) or run out of
    time."""
    timestep = float(scenario.sim.timestep)
    controller = TrackingController(reference, geometry, timestep, gains)
    goal = scenario.goal
    settle = GoalSettle(
        goal.position, goal.tolerance,
        speed=goal.settle_speed, yaw_rate=goal.settle_yaw_rate, hold=goal.settle_time,
    )  # fmt: skip
    episodes = ContactEpisodes(timestep)
    # The last step may start before max_time; a tiny slack keeps round-off from adding one.
    max_steps = math.ceil(max_time / timestep - 1e-9)

    with World(timestep, scenario.obstacles, bounds=scenario.field.bounds) as world:
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        poses: list[tuple[float, float, float]] = []
        references: list[tuple[float, float, float, float]] = []
        angles: list[tuple[float, float]] = []
        arrival_time = None
        pose = world.robot_pose
        velocity = world.robot_velocity
        wheels = world.wheel_states
        command = controller.wheel_speeds
        target = controller.target
        set_wheels = world.set_wheel_speeds
        step = world.step
        touching = world.obstacle_contacts
        inside = settle.inside
        started = time.perf_counter()
        steps = 0
        while True:
            t = steps * timestep
            x, y, heading = pose()
            wheel_angles, wheel_speeds = wheels()
            poses.append((x, y, heading))
            angles.append(wheel_angles)
            if inside(x, y):
                vx, vy, yaw_rate = velocity()
                arrival_time = settle.update(t, x, y, math.hypot(vx, vy), yaw_rate)
                if arrival_time is not None:
                    break
            if steps >= max_steps:
                break
            left, right = command(t, x, y, heading)
            sample = target(t)
            references.append((sample.x, sample.y, sample.heading, sample.arc_length))
            if observer is not None:
                state = RobotState(
                    x, y, heading, (sample.x, sample.y, sample.heading), (left, right)
                )
                observer(world, t, state)
            set_wheels(left, right, wheel_speeds)
            step()
            steps += 1
            found = touching((x, y))
            if episodes.observe(steps * timestep, found) and stop_on_contact:
                x, y, heading = pose()
                poses.append((x, y, heading))
                angles.append(wheels()[0])
                break
        wall_time = time.perf_counter() - started
        pose_array = np.array(poses)
        # The footprint of the body that makes the contacts, whatever radius was planned for.
        clearance = world.clearances(pose_array[:, :2]) - geometry.footprint_radius

    return _Trace(
        poses=pose_array,
        references=np.array(references).reshape(-1, 4),
        wheel_angles=np.array(angles),
        contacts=episodes.episodes(),
        arrival_time=arrival_time,
        steps=steps,
        wall_time=wall_time,
        clearance=clearance,
    )


def _wheel_slip(trace: _Trace, geometry: RobotGeometry) -> float:
    """Slip [-] of the wheel that slipped most: distance rolled at its rim against distance
    its hub moved over the ground."""
    x, y, heading = trace.poses.T
    half = 0.5 * geometry.track_width
    worst = 0.0
    for side, column in ((1.0, 0), (-1.0, 1)):
        hub_x = x - side * half * np.sin(heading)
        hub_y = y + side * half * np.cos(heading)
        moved = float(np.hypot(np.diff(hub_x), np.diff(hub_y)).sum())
        rolled = float(np.abs(np.diff(trace.wheel_angles[:, column])).sum()) * geometry.wheel_radius
        if moved > 1e-9:
            worst = max(worst, abs(rolled - moved) / moved)
    return worst


def _result(
    scenario,
    plan: planner.Plan,
    geometry: RobotGeometry,
    reference: Reference,
    trace: _Trace,
    max_time: float,
) -> RunResult:
    """The run's metrics from what the loop recorded."""
    trajectory = plan.trajectory
    assert trajectory is not None
    timestep = float(scenario.sim.timestep)
    positions = trace.poses[:, :2]
    errors = cross_track_errors(trajectory, positions)
    moves = np.hypot(*np.diff(positions, axis=0).T)
    driven = float(moves.sum()) if len(positions) > 1 else 0.0
    refs = trace.references
    count = len(refs)
    if count:
        # Along the reference's heading, how far the reference is ahead of the robot.
        offset = refs[:, :2] - positions[:count]
        lag = offset[:, 0] * np.cos(refs[:, 2]) + offset[:, 1] * np.sin(refs[:, 2])
        reference_speed = np.diff(np.append(refs[:, 3], refs[-1, 3])) / timestep
        robot_speed = moves[:count] / timestep
        max_lag = float(lag.max())
        max_overspeed = float(max(0.0, (robot_speed - reference_speed).max()))
        max_lag_time = _max_lag_time(
            reference, positions[:count], timestep, scenario.goal.settle_speed
        )
    else:
        max_lag = max_overspeed = max_lag_time = 0.0
    worst = int(np.argmax(errors))
    cross_track = CrossTrack(
        float(errors[worst]),
        worst * timestep,
        (float(positions[worst, 0]), float(positions[worst, 1])),
    )
    if trace.contacts:
        status = RunStatus.COLLIDED
    elif trace.arrival_time is not None:
        status = RunStatus.ARRIVED
    else:
        status = RunStatus.TIMEOUT
    simulated = trace.steps * timestep
    return RunResult(
        scenario=scenario.name,
        method=plan.method,
        status=status,
        arrival_time=trace.arrival_time if status is RunStatus.ARRIVED else None,
        ideal_time=reference.duration,
        planned_length=trajectory.length,
        driven_length=driven,
        contacts=trace.contacts,
        min_clearance=(
            float(trace.clearance.min())
            if scenario.obstacles or scenario.field.bounds is not None
            else None
        ),
        max_cross_track_error=float(errors.max()),
        rms_cross_track_error=float(np.sqrt(np.mean(errors * errors))),
        steps=trace.steps,
        wall_time=trace.wall_time,
        realtime_factor=simulated / trace.wall_time if trace.wall_time > 0 else None,
        max_lag=max_lag,
        max_overspeed=max_overspeed,
        wheel_slip=_wheel_slip(trace, geometry),
        cruise_speed=reference.profile.cruise_speed,
        warnings=drive_warnings(scenario, geometry, reference, max_time, cross_track=cross_track),
        max_lag_time=max_lag_time,
    )


def _max_lag_time(
    reference: Reference, positions: np.ndarray, timestep: float, settle_speed: float
) -> float:
    """Largest time [s] the robot at `positions` (one a control step) ran behind the
    profile: the step's time less the profile's time at the robot's progress, over the
    steps on which it made progress faster than `settle_speed` [m/s] (a robot standing at
    the goal, settling, is not late)."""
    progress = PathProgress(*reference.polyline)
    locate, time_at = progress.locate, reference.time_at
    duration = reference.duration
    moving = settle_speed * timestep
    worst = 0.0
    reached = 0.0
    for k, (x, y) in enumerate(positions.tolist()):
        along = locate(x, y)
        if along > reached + moving:
            worst = max(worst, k * timestep - min(time_at(along), duration))
        reached = max(reached, along)
    return worst
