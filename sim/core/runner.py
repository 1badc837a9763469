"""One scenario run: plan, build the world, drive the robot along the path, report a `RunResult`.

Everything in the result but `wall_time` and `realtime_factor` depends only on the inputs,
so two runs of one scenario give the same JSON. What the result says comes from the physics:
arrival from the robot's own state, contacts from every robot-obstacle point that carries
force or nearly touches.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

import planner
from planner.geometry import arc_min_distances, segment_distances
from planner.trajectory import Arc, Trajectory
from sim.core.controller import Gains, PathProgress, Reference, StopAndTurnReference
from sim.core.limits import CrossTrack, drive_warnings, scenario_reference
from sim.core.loop import LoopOutcome, Navigator, RunObserver, Sensor, StopReason, run_loop
from sim.core.metrics import (
    NEAR_OBSTACLE,
    CycleTimer,
    LidarCoverage,
    MapError,
    cycle_stats,
    map_error,
    near_obstacle_share,
    speed_smoothness,
)
from sim.core.navigation import PathFollower, navigator_name
from sim.core.observers import (
    CONTACT_CLEAR_HOLD,
    BarnOutcome,
    BarnWatch,
    Contact,
    ContactEpisodes,
    ContactWatch,
    GoalSettle,
    GoalWatch,
    Trace,
    TraceRecorder,
)
from sim.core.plan_check import CornerDriving, checked_corners
from sim.core.robot import RobotGeometry
from sim.core.sensors import lidar_for
from sim.core.status import STATUSES, RunStatus
from sim.core.world import World
from sim.errors import LimitError
from sim.versions import versions

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

#: Simulated time [s] a run under BARN's rule may take to move off its start, on top of
#: ``sim.max_time`` on its clock: ``run.py`` waits for that without a limit.
BARN_START_ALLOWANCE = 10.0

__all__ = [
    "BARN_START_ALLOWANCE",
    "CONTACT_CLEAR_HOLD",
    "STATUSES",
    "Contact",
    "ContactEpisodes",
    "Drive",
    "GoalSettle",
    "RunResult",
    "RunStatus",
    "cross_track_errors",
    "drive",
    "navigate",
    "run",
]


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
    clock_start : float or None
        Under ``goal.rule = "barn"``, the simulated time [s] at which the clock started (the
        robot 0.1 m from its start); `arrival_time` then counts from it, as BARN's does.
        None under the settle rule, whose times count from the start of the run.
    robot : str
        The robot: its ``robot.model``, or its URDF's file name if it is not a bundled one.
    speed : float or None
        The cruise speed [m/s] asked for (``robot.speed``).
    navigator : str
        What drove the robot: ``oracle:<method>`` for a plan made once on the known map.
    overrides : tuple of (str, object)
        The scenario's values given with ``--set`` in place of its file's.
    metric_version : int or None
        The version of the BARN metric that `nav_metric` follows (``metric.version``);
        None without a ``[metric]`` table.
    cycle_time_mean, cycle_time_p99, cycle_time_max : float or None
        Wall-clock time [s] of the navigator's commands: mean, 99th percentile and
        largest. They measure the machine, as `wall_time` does.
    near_obstacle_share : float or None
        Share of the observations at which the robot's footprint circle was within
        `near_obstacle_distance` of an obstacle's surface (the physics' clearance); None
        without obstacles.
    near_obstacle_distance : float
        The distance [m] of `near_obstacle_share`: `sim.core.metrics.NEAR_OBSTACLE`.
    speed_smoothness : float or None
        Mean |Δv| / Δt [m/s²] of the robot's forward speed, step to step.
    replans : int or None
        Plans the navigator made after its first (0 for an oracle); None for a navigator
        that does not say.
    map_error : MapError or None
        A mapping navigator's map against the world's disks; None for others.
    navigator_options : tuple of (str, object)
        The options the navigator was made with.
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
    corners: CornerDriving = CornerDriving.NONE
    plan_checked: bool = True
    clock_start: float | None = None
    robot: str = ""
    speed: float | None = None
    navigator: str = ""
    overrides: tuple[tuple[str, Any], ...] = ()
    metric_version: int | None = None
    max_lag_time: float | None = None
    cycle_time_mean: float | None = None
    cycle_time_p99: float | None = None
    cycle_time_max: float | None = None
    near_obstacle_share: float | None = None
    near_obstacle_distance: float = NEAR_OBSTACLE
    speed_smoothness: float | None = None
    replans: int | None = None
    map_error: MapError | None = None
    navigator_options: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status: must be one of {', '.join(STATUSES)}, got {self.status!r}")
        object.__setattr__(self, "status", RunStatus(self.status))
        object.__setattr__(self, "corners", CornerDriving(self.corners))

    @property
    def arrived(self) -> bool:
        return self.status is RunStatus.ARRIVED

    def to_json(self) -> dict[str, Any]:
        """The result as JSON-ready values (no NaN or infinity), with the `versions` that
        made it."""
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
            "corners": self.corners.value,
            "plan_checked": self.plan_checked,
            "clock_start": self.clock_start,
            "robot": self.robot,
            "speed": self.speed,
            "navigator": self.navigator,
            "overrides": dict(self.overrides),
            "metric_version": self.metric_version,
            "cycle_time_mean": self.cycle_time_mean,
            "cycle_time_p99": self.cycle_time_p99,
            "cycle_time_max": self.cycle_time_max,
            "near_obstacle_share": self.near_obstacle_share,
            "near_obstacle_distance": self.near_obstacle_distance,
            "speed_smoothness": self.speed_smoothness,
            "replans": self.replans,
            "map_error": None if self.map_error is None else self.map_error.to_json(),
            "navigator_options": dict(self.navigator_options),
            "versions": versions(),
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
    scenario: Scenario,
    method: str | None = None,
    *,
    navigator: str | None = None,
    navigator_options: Mapping[str, Any] | None = None,
    plan: planner.Plan | Trajectory | None = None,
    corners: str | None = None,
    check: bool = True,
    max_time: float | None = None,
    observers: Sequence[RunObserver] = (),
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
    navigator : str, optional
        A navigator's name (`sim.core.navigators`): ``oracle:M`` is this function with
        method M; any other is run by `navigate`, without `method`, `plan`, `corners`,
        `check` or `gains`.
    navigator_options : mapping, optional
        Options of the navigator (none for an oracle).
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
    observers : sequence of sim.core.loop.RunObserver
        Watchers of the run loop, such as a video recorder, called after the run's own.
        Each one's `finish` is called with the result, or its `abort` if the run raises.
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
        If the start or goal lies in an obstacle.
    planner.PlannerError
        If the method or a planner option is invalid.
    sim.errors.PlanRefusedError
        If the plan misses the start or the goal, enters an inflated obstacle, or has an
        undeclared corner.
    """
    if navigator is not None:
        from sim.core.navigators import NavigatorError, navigator_info

        info = navigator_info(navigator)
        if not info.oracle:
            given = {"method": method, "plan": plan, "corners": corners, "gains": gains}
            extra = [name for name, value in given.items() if value is not None]
            if extra or not check:
                raise ValueError(
                    f"navigator {navigator!r} plans for itself: it takes no "
                    f"{', '.join(extra) or 'check'}"
                )
            return navigate(
                scenario, navigator, options=navigator_options, max_time=max_time,
                observers=observers, stop_on_contact=stop_on_contact,
            )  # fmt: skip
        if navigator_options:
            raise NavigatorError(f"navigator {navigator!r}: takes no options")
        if method is not None and method != info.method:
            raise ValueError(f"method {method!r} and navigator {navigator!r} disagree")
        method = info.method
    try:
        result = _run(scenario, method, plan, corners, check, max_time, observers, gains,
                      stop_on_contact)  # fmt: skip
        for observer in observers:
            observer.finish(result)
    except BaseException:
        for observer in observers:
            observer.abort()
        raise
    return result


def _run(
    scenario: Scenario,
    method: str | None,
    plan: planner.Plan | Trajectory | None,
    corners: str | None,
    check: bool,
    max_time: float | None,
    observers: Sequence[RunObserver],
    gains: Gains | None,
    stop_on_contact: bool,
) -> RunResult:
    geometry = scenario.robot.geometry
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
        scenario.check_reference_size(plan.trajectory)
        reference = scenario_reference(
            scenario,
            plan.trajectory,
            geometry,
            stop_and_turn=driving is CornerDriving.STOP_AND_TURN,
        )
        _check_ideal_steps(scenario, reference.duration, limit)
        navigator = PathFollower(reference, geometry, scenario.sim.timestep, gains)
        driven = drive(
            scenario, navigator, max_time=limit, observers=observers,
            stop_on_contact=stop_on_contact,
        )  # fmt: skip
        result = _result(scenario, plan, geometry, reference, driven, limit)
        result = dataclasses.replace(result, corners=driving, plan_checked=check)
    if planned_here:
        result = dataclasses.replace(result, plan_time_s=plan.plan_time)
    return dataclasses.replace(
        result,
        nav_metric=scenario.nav_metric(result.status, result.arrival_time),
        robot=scenario.robot.name,
        speed=scenario.robot.speed,
        navigator=navigator_name(plan.method),
        overrides=scenario.overrides,
        metric_version=scenario.metric.version if scenario.metric is not None else None,
    )


def navigate(
    scenario: Scenario,
    name: str,
    *,
    options: Mapping[str, Any] | None = None,
    navigator: Navigator | None = None,
    max_time: float | None = None,
    observers: Sequence[RunObserver] = (),
    stop_on_contact: bool = True,
) -> RunResult:
    """Drive `scenario` with the navigator called `name`, which plans for itself.

    A navigator that senses gets the scenario's ``[sensor.lidar]``, or the defaults' (the
    UST-10) if it declares none, which the result's warnings then say. The result has no
    planned path: `planned_length`, `ideal_time` and the cross-track errors are None.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario.
    name : str
        The navigator (`sim.core.navigators.navigator_names`).
    options : mapping, optional
        Its options.
    navigator : sim.core.loop.Navigator, optional
        The navigator itself, already made by `sim.core.navigators.make_navigator` for
        `sim.core.navigators.with_lidar` of `scenario` (as a video recorder that draws its
        map needs); `options` are then not used.
    max_time, observers, stop_on_contact
        As for `run`.

    Returns
    -------
    RunResult

    Raises
    ------
    sim.core.navigators.NavigatorError
        On an unknown navigator or refused options.
    """
    try:
        result = _navigate(scenario, name, dict(options or {}), navigator, max_time, observers,
                           stop_on_contact)  # fmt: skip
        for observer in observers:
            observer.finish(result)
    except BaseException:
        for observer in observers:
            observer.abort()
        raise
    return result


def _navigate(
    scenario: Scenario,
    name: str,
    options: dict[str, Any],
    navigator: Navigator | None,
    max_time: float | None,
    observers: Sequence[RunObserver],
    stop_on_contact: bool,
) -> RunResult:
    from sim.core.navigators import make_navigator, navigator_info, with_lidar

    info = navigator_info(name)
    sensing = with_lidar(scenario) if info.senses else scenario
    limit = float(scenario.sim.max_time if max_time is None else max_time)
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"max_time: must be finite and > 0, got {max_time}")
    if navigator is None:
        navigator = make_navigator(name, sensing, **options)
    truth = np.array([(*o.center, o.radius) for o in scenario.obstacles], dtype=float)
    mapping = hasattr(navigator, "mapped_disks") and sensing.lidar is not None
    coverage = LidarCoverage(truth.reshape(-1, 3)) if mapping else None
    watchers = (coverage, *observers) if coverage is not None else tuple(observers)
    driven = drive(sensing, navigator, max_time=limit, observers=watchers,
                   stop_on_contact=stop_on_contact)  # fmt: skip
    status, arrival_time = _status(driven)
    positions = driven.trace.poses[:, :2]
    moves = np.hypot(*np.diff(positions, axis=0).T)
    steps = driven.loop.steps
    wall_time = driven.loop.wall_time
    timestep = float(scenario.sim.timestep)
    warnings = []
    if sensing is not scenario:
        warnings.append(
            "the scenario declares no [sensor.lidar]; the navigator senses with the defaults "
            "(the UST-10's)"
        )
    errors = None
    if coverage is not None:
        mapped = navigator.mapped_disks  # type: ignore[attr-defined]
        errors = map_error(mapped, truth, coverage.seen)
    has_obstacles = bool(scenario.obstacles) or scenario.field.bounds is not None
    result = RunResult(
        scenario=scenario.name, method=info.method or name, status=status,
        arrival_time=arrival_time, ideal_time=None, planned_length=None,
        driven_length=float(moves.sum()) if len(moves) else 0.0, contacts=driven.contacts,
        min_clearance=float(driven.clearance.min()) if has_obstacles else None,
        max_cross_track_error=None, rms_cross_track_error=None, steps=steps,
        wall_time=wall_time,
        realtime_factor=steps * timestep / wall_time if wall_time > 0 else None,
        plan_time_s=getattr(navigator, "plan_time", None),
        wheel_slip=_wheel_slip(driven.trace, scenario.robot.geometry),
        warnings=tuple(warnings),
        clock_start=driven.barn.clock_start if driven.barn is not None else None,
        replans=getattr(navigator, "replans", None), map_error=errors,
        navigator_options=tuple(sorted(options.items())), **_motion_metrics(scenario, driven),
    )  # fmt: skip
    return dataclasses.replace(
        result,
        nav_metric=scenario.nav_metric(result.status, result.arrival_time),
        robot=scenario.robot.name,
        speed=getattr(navigator, "speed", scenario.robot.speed),
        navigator=name,
        overrides=scenario.overrides,
        metric_version=scenario.metric.version if scenario.metric is not None else None,
    )


def _time_steps(max_time: float, timestep: float) -> int:
    # The last step may start before max_time; a tiny slack keeps round-off from adding one.
    return math.ceil(max_time / timestep - 1e-9)


def _check_ideal_steps(scenario: Scenario, ideal_time: float, max_time: float) -> None:
    """Refuse, before the run, one that would end at `sim.max_steps` before its robot could
    arrive: the reference alone takes more steps than the limit, and so does `max_time`."""
    timestep = float(scenario.sim.timestep)
    needed = _time_steps(ideal_time, timestep)
    if min(needed, _time_steps(max_time, timestep)) > scenario.sim.max_steps:
        raise LimitError(
            str(scenario.path), "sim.max_steps",
            f"the ideal time {ideal_time:.6g} s takes {needed:.3g} steps of sim.timestep "
            f"{timestep:.3g} s, more than the limit of {scenario.sim.max_steps}; raise "
            "sim.max_steps or sim.timestep",
        )  # fmt: skip


@dataclass(frozen=True, slots=True)
class Drive:
    """What one drive of a scenario recorded, for its result.

    Attributes
    ----------
    loop : sim.core.loop.LoopOutcome
        How the loop ended, its steps and wall time.
    trace : sim.core.observers.Trace
        The poses, wheel angles and references.
    contacts : tuple of Contact
        The contact episodes, in the order they started.
    arrival_time : float or None
        When the robot settled at the goal [s]; None if it did not.
    clearance : ndarray, shape (n + 1,)
        Distance [m] from the robot's footprint to the nearest obstacle surface at each
        observation.
    barn : BarnOutcome or None
        The verdict of BARN's ``run.py``, under ``goal.rule = "barn"``.
    cycle_times : ndarray, shape (m,)
        Wall-clock time [s] of each of the navigator's commands.
    """

    loop: LoopOutcome
    trace: Trace
    contacts: tuple[Contact, ...]
    arrival_time: float | None
    clearance: np.ndarray
    barn: BarnOutcome | None = None
    cycle_times: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))


def drive(
    scenario: Scenario,
    navigator: Navigator,
    *,
    max_time: float,
    observers: Sequence[RunObserver] = (),
    sensors: Sequence[Sensor] | None = None,
    stop_on_contact: bool = True,
) -> Drive:
    """Build the world of `scenario` and drive its robot with `navigator` until it has
    settled at the goal, touched an obstacle (if `stop_on_contact`) or run out of time.

    The run's own observers (the trace, the contacts, the goal settle) watch first, then
    `observers`. `sensors` default to those the scenario declares (its ``[sensor.lidar]``).

    Raises
    ------
    sim.errors.LimitError
        If the run reached ``sim.max_steps`` before `max_time` [s]: its trace, 144 bytes a
        step, is what bounds a run's memory.
    """
    if sensors is None:
        lidar = lidar_for(scenario)
        sensors = () if lidar is None else (lidar,)
    timestep = float(scenario.sim.timestep)
    goal = scenario.goal
    trace = TraceRecorder()
    barn = goal.rule == "barn"
    # Under BARN's rule the robot drives on after a touch, as there, until the next poll.
    contacts = ContactWatch(timestep, stop_on_contact and not barn)
    judge: GoalWatch | BarnWatch
    if barn:
        judge = BarnWatch(
            scenario.robot.start, goal.position, contacts.episodes,
            radius=goal.tolerance, time_limit=max_time,
        )  # fmt: skip
        max_time += BARN_START_ALLOWANCE
    else:
        judge = GoalWatch(GoalSettle(
            goal.position, goal.tolerance,
            speed=goal.settle_speed, yaw_rate=goal.settle_yaw_rate, hold=goal.settle_time,
        ))  # fmt: skip
    time_steps = _time_steps(max_time, timestep)
    max_steps = min(time_steps, scenario.sim.max_steps)
    geometry = scenario.robot.geometry
    timer = CycleTimer(navigator)
    with World(timestep, scenario.obstacles, bounds=scenario.field.bounds) as world:
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        outcome = run_loop(
            world, timer, max_steps=max_steps,
            observers=(trace, contacts, judge, *observers), sensors=sensors,
        )  # fmt: skip
        if outcome.ending.reason is StopReason.STEP_LIMIT and max_steps < time_steps:
            raise LimitError(
                str(scenario.path), "sim.max_steps",
                f"the run reached the limit of {max_steps} steps ({max_steps * timestep:.6g} s "
                f"of simulated time) before sim.max_time {max_time:g} s; raise sim.max_steps "
                "or lower sim.max_time",
            )  # fmt: skip
        recorded = trace.trace()
        # The footprint of the body that makes the contacts, whatever radius was planned for.
        clearance = world.clearances(recorded.poses[:, :2]) - geometry.footprint_radius
    barn_outcome = None
    if isinstance(judge, BarnWatch):
        barn_outcome = judge.outcome or judge.unfinished(outcome.last.time)
    return Drive(
        loop=outcome,
        trace=recorded,
        contacts=contacts.episodes.episodes(),
        arrival_time=judge.arrival_time if isinstance(judge, GoalWatch) else None,
        clearance=clearance,
        barn=barn_outcome,
        cycle_times=np.asarray(timer.times, dtype=float),
    )


def tracking_lag(
    references: np.ndarray, positions: np.ndarray, timestep: float
) -> tuple[float, float]:
    """How far [m] the reference was ahead of the robot at most, along the reference's
    heading, and by how much [m/s] at most the robot outran it: its speed over a step
    against the reference's advance over the same step. Command i steered to
    ``references[i]`` (x, y, heading, arc length) from ``positions[i]``; the last command's
    step has no next reference to measure the advance by, so it is left out. Both 0 without
    references."""
    count = len(references)
    if count == 0:
        return 0.0, 0.0
    offset = references[:, :2] - positions[:count]
    lag = offset[:, 0] * np.cos(references[:, 2]) + offset[:, 1] * np.sin(references[:, 2])
    advance = np.diff(references[:, 3]) / timestep
    moved = np.hypot(*np.diff(positions[:count], axis=0).T) / timestep
    overspeed = float(max(0.0, (moved - advance).max())) if count > 1 else 0.0
    return float(lag.max()), overspeed


def _wheel_slip(trace: Trace, geometry: RobotGeometry) -> float:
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
    scenario: Scenario,
    plan: planner.Plan,
    geometry: RobotGeometry,
    reference: Reference | StopAndTurnReference,
    driven: Drive,
    max_time: float,
) -> RunResult:
    """The run's metrics from what the loop recorded."""
    trajectory = plan.trajectory
    assert trajectory is not None
    timestep = float(scenario.sim.timestep)
    trace = driven.trace
    positions = trace.poses[:, :2]
    errors = cross_track_errors(trajectory, positions)
    moves = np.hypot(*np.diff(positions, axis=0).T)
    driven_length = float(moves.sum()) if len(positions) > 1 else 0.0
    refs = trace.references
    max_lag, max_overspeed = tracking_lag(refs, positions, timestep)
    max_lag_time = (
        _max_lag_time(reference, positions[: len(refs)], timestep, scenario.goal.settle_speed)
        if len(refs)
        else 0.0
    )
    worst = int(np.argmax(errors))
    cross_track = CrossTrack(
        float(errors[worst]),
        worst * timestep,
        (float(positions[worst, 0]), float(positions[worst, 1])),
    )
    status, arrival_time = _status(driven)
    steps = driven.loop.steps
    wall_time = driven.loop.wall_time
    return RunResult(
        scenario=scenario.name,
        method=plan.method,
        status=status,
        arrival_time=arrival_time if status is RunStatus.ARRIVED else None,
        ideal_time=reference.duration,
        planned_length=trajectory.length,
        driven_length=driven_length,
        contacts=driven.contacts,
        min_clearance=(
            float(driven.clearance.min())
            if scenario.obstacles or scenario.field.bounds is not None
            else None
        ),
        max_cross_track_error=float(errors.max()),
        rms_cross_track_error=float(np.sqrt(np.mean(errors * errors))),
        steps=steps,
        wall_time=wall_time,
        realtime_factor=steps * timestep / wall_time if wall_time > 0 else None,
        max_lag=max_lag,
        max_overspeed=max_overspeed,
        wheel_slip=_wheel_slip(trace, geometry),
        cruise_speed=reference.profile.cruise_speed,
        warnings=drive_warnings(scenario, geometry, reference, max_time, cross_track=cross_track),
        max_lag_time=max_lag_time,
        clock_start=driven.barn.clock_start if driven.barn is not None else None,
        replans=0,
        **_motion_metrics(scenario, driven),
    )


def _motion_metrics(scenario: Scenario, driven: Drive) -> dict[str, Any]:
    """The cycle times, the share of time near an obstacle and the speed's smoothness."""
    stats = cycle_stats(driven.cycle_times)
    has_obstacles = bool(scenario.obstacles) or scenario.field.bounds is not None
    return {
        "cycle_time_mean": None if stats is None else stats[0],
        "cycle_time_p99": None if stats is None else stats[1],
        "cycle_time_max": None if stats is None else stats[2],
        "near_obstacle_share": near_obstacle_share(driven.clearance) if has_obstacles else None,
        "speed_smoothness": speed_smoothness(driven.trace.poses, float(scenario.sim.timestep)),
    }


def _status(driven: Drive) -> tuple[RunStatus, float | None]:
    """The run's status and arrival time from what the loop recorded."""
    arrival_time = driven.arrival_time
    if driven.barn is not None:
        status = _BARN_STATUS[driven.barn.status]
        arrival_time = driven.barn.time if status is RunStatus.ARRIVED else None
    elif driven.contacts:
        status = RunStatus.COLLIDED
    elif arrival_time is not None:
        status = RunStatus.ARRIVED
    else:
        status = RunStatus.TIMEOUT
    return status, arrival_time if status is RunStatus.ARRIVED else None


# BARN's verdicts as run statuses.
_BARN_STATUS = {
    "succeeded": RunStatus.ARRIVED,
    "collided": RunStatus.COLLIDED,
    "timeout": RunStatus.TIMEOUT,
}


def _max_lag_time(
    reference: Reference | StopAndTurnReference,
    positions: np.ndarray,
    timestep: float,
    settle_speed: float,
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
