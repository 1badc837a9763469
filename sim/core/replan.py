"""``replan:<method>``: the paper's planner used online, in the spirit of TangentBug.

The navigator sees only its observations. From every lidar scan it takes (at `ReplanOptions.
scan_period`) it detects disks (`sim.core.perception.detect_disks`) and merges them into its
map (`DiskMap`). It plans with the method from where the robot is to the goal on the disks
seen so far, unseen space taken as free, inflated as the scenario inflates (the robot's
footprint plus ``planner.clearance``), and drives the path through the same DDA reference and
tracking law as the oracle (`sim.core.navigation.PathFollower`). When a disk seen later
enters the rest of the path (`planner.check.trajectory_depths`), it plans again from the
robot's pose.

A new path starts at the robot, which may be moving and facing elsewhere:

- within `ReplanOptions.join_angle` of the path's first heading, the robot joins the new
  path on the move: its reference starts at the robot's speed;
- otherwise, if it is moving, it brakes to rest along its heading (a straight line of
  braking distance at `ReplanOptions.brake`), turns in place, and drives the path planned
  from where it stops;
- at rest, it turns in place and goes, as the oracle starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

import planner
from planner.check import trajectory_depths
from planner.dda import dda
from planner.geometry import wrap_angle
from planner.trajectory import Arc, Line, Trajectory
from sim.core.controller import (
    Reference,
    SpeedProfile,
    StopAndTurnReference,
    reference_for,
    speed_profile,
)
from sim.core.loop import Observation, RobotState, WheelCommand
from sim.core.navigation import PathFollower
from sim.core.odometry import POSE_SOURCES, PoseSource
from sim.core.perception import DetectorSpec, DiskMap, detect_disks
from sim.core.sensors import LIDAR

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["PlanEvent", "ReplanNavigator", "ReplanOptions", "trajectory_tail"]

# Speed [m/s] below which the robot counts as at rest when a path starts.
_AT_REST = 0.05


@dataclass(frozen=True, slots=True)
class ReplanOptions:
    """How ``replan:<method>`` senses and replans.

    Attributes
    ----------
    pose : str
        ``physics`` (the simulation's pose) or ``odometry`` (wheel odometry from the start
        pose, with its drift); see `sim.core.odometry`.
    scan_period : float
        Time [s] between two scans that are read into the map (the lidar gives more).
    join_angle : float
        Heading error [rad] up to which a moving robot joins a new path on the move.
    brake : float or None
        Deceleration [m/s²] of a stop before an in-place turn; default half of what the
        motors and traction allow (`sim.core.robot.RobotGeometry.max_accel`).
    block_tolerance : float or None
        Depth [m] into an inflated disk beyond which the rest of the path counts as blocked;
        default half of ``planner.clearance`` (at least 1 mm), so that a refined estimate of
        a disk the path was planned around does not trigger a replan.
    detector : DetectorSpec
        How disks are found in a scan.
    """

    pose: str = "physics"
    scan_period: float = 0.1
    join_angle: float = 0.35
    brake: float | None = None
    block_tolerance: float | None = None
    detector: DetectorSpec = field(default_factory=DetectorSpec)

    def __post_init__(self) -> None:
        if self.pose not in POSE_SOURCES:
            raise ValueError(f"pose: must be one of {', '.join(POSE_SOURCES)}, got {self.pose!r}")
        for name in ("scan_period", "join_angle"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {value!r}")
        for name in ("brake", "block_tolerance"):
            value = getattr(self, name)
            if value is not None and not (
                isinstance(value, int | float) and math.isfinite(value) and value > 0
            ):
                raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")

    @classmethod
    def from_options(cls, **options: Any) -> ReplanOptions:
        """The options from flat keywords: this class's fields and `DetectorSpec`'s.

        Raises
        ------
        ValueError
            On an unknown option, naming the known ones, or a refused value.
        """
        own = {f for f in cls.__dataclass_fields__ if f != "detector"}
        detector_keys = set(DetectorSpec.__dataclass_fields__)
        unknown = sorted(set(options) - own - detector_keys)
        if unknown:
            known = ", ".join(sorted(own | detector_keys))
            raise ValueError(f"unknown option {unknown[0]!r}; known: {known}")
        detector = DetectorSpec(**{k: v for k, v in options.items() if k in detector_keys})
        return cls(**{k: v for k, v in options.items() if k in own}, detector=detector)


@dataclass(frozen=True, slots=True)
class PlanEvent:
    """One planning of the navigator: when [s], from where (x, y) [m], the disks it planned
    on (n, 3: x, y, radius [m]), the path found (None if none), why it planned (``start``,
    ``blocked`` or ``retry``) and the points (k, 2) [m] of the scan that made it plan."""

    time: float
    start: tuple[float, float]
    disks: np.ndarray
    trajectory: Trajectory | None
    reason: str
    scan: np.ndarray


def trajectory_tail(trajectory: Trajectory, s: float) -> Trajectory | None:
    """The part of `trajectory` beyond arc length `s` [m], or None if nothing is left.

    Examples
    --------
    >>> tail = trajectory_tail(Trajectory([Line((0, 0), (2, 0)), Line((2, 0), (2, 1))]), 1.5)
    >>> [segment.start for segment in tail.segments]
    [(1.5, 0.0), (2.0, 0.0)]
    """
    kept: list[Line | Arc] = []
    for start, segment in zip(trajectory.breakpoints, trajectory.segments, strict=False):
        end = start + segment.length
        if end <= s:
            continue
        cut = s - start
        if cut > 0:
            if isinstance(segment, Line):
                x, y, _ = segment.poses(np.array([cut]))[0]
                segment = Line((float(x), float(y)), segment.end)
            else:
                turned = segment.direction * cut / segment.radius
                segment = Arc(
                    segment.center, segment.radius, segment.start_angle + turned,
                    segment.sweep - turned,
                )  # fmt: skip
        kept.append(segment)
    return Trajectory(tuple(kept)) if kept else None


def _moving_profile(
    trajectory: Trajectory, path, geometry, speed: float, accel: float, v0: float
) -> SpeedProfile:
    """`sim.core.controller.speed_profile` with the robot already moving at `v0` [m/s] at
    the start: the same speed limits at every point (the robot's own, from the profile
    from rest), passed forward from `v0` and backward to rest at `accel` [m/s²]."""
    rest = speed_profile(trajectory, path, geometry, speed, accel)
    v = rest.speed_limit.astype(float)
    steps = path.step_lengths
    if len(v) > 1:
        v[0] = min(v0, float(v[1]) if len(v) > 2 else v0)
    v[-1] = 0.0
    gain = 2.0 * accel * steps
    values = v.tolist()
    for i in range(len(steps)):
        values[i + 1] = min(values[i + 1], math.sqrt(values[i] ** 2 + gain[i]))
    for i in range(len(steps) - 1, -1, -1):
        values[i] = min(values[i], math.sqrt(values[i + 1] ** 2 + gain[i]))
    v = np.asarray(values)
    pair = v[:-1] + v[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(steps > 0, 2.0 * steps / np.where(pair > 0, pair, 1.0), 0.0)
    return SpeedProfile(
        arc_length=path.arc_length, speed=v, time=np.concatenate([[0.0], np.cumsum(dt)]),
        speed_limit=rest.speed_limit, turn=None, requested_speed=rest.requested_speed,
        cruise_speed=rest.cruise_speed, joins=rest.joins,
    )  # fmt: skip


class ReplanNavigator:
    """Plans on the disks its lidar has seen and replans when a new one blocks its path.

    Parameters
    ----------
    scenario : sim.core.scenario.Scenario
        The scenario; it must declare a lidar (``[sensor.lidar]``). The navigator reads the
        start, the goal, the robot, the planner table and the lidar's mount from it, never
        its obstacles.
    method : str
        The planning method.
    options : ReplanOptions, optional
        Sensing and replanning; default `ReplanOptions()`.

    Raises
    ------
    ValueError
        If the scenario has no lidar.
    planner.PlannerError
        If the method is unknown.
    """

    def __init__(
        self, scenario: Scenario, method: str, options: ReplanOptions | None = None
    ) -> None:
        if scenario.lidar is None:
            raise ValueError("replan navigators need a lidar: the scenario has no [sensor.lidar]")
        planner.method_options(method)  # an unknown method fails here, before the run
        self.options = options or ReplanOptions()
        self.method = method
        self._scenario = scenario
        self._geometry = scenario.robot.geometry
        self._lidar = scenario.lidar
        goal = scenario.goal.position
        self._goal = (float(goal[0]), float(goal[1]))
        self._bounds = scenario.field.bounds
        self._inflation = scenario.robot_radius() + scenario.planner.clearance
        self._footprint = scenario.robot_radius()
        self._planner_options = scenario.planner.options_for(method)
        self._period = float(scenario.sim.timestep)
        self._tolerance = self.options.block_tolerance or max(
            0.5 * scenario.planner.clearance, 1e-3
        )
        self._brake = self.options.brake or 0.5 * self._geometry.max_accel
        start = (*scenario.robot.start, scenario.robot.heading)
        self._pose = PoseSource(self.options.pose, self._geometry, start)
        self.map = DiskMap(self.options.detector.min_points)
        self.events: list[PlanEvent] = []
        self._scan_points = np.zeros((0, 2))
        self._follower: PathFollower | None = None
        self._trajectory: Trajectory | None = None
        self._started = 0.0
        self._last_scan = -math.inf
        self._plan_time = 0.0
        self._believed: tuple[float, float, float] | None = None

    @property
    def period(self) -> float:
        return self._period

    @property
    def replans(self) -> int:
        """Plans made after the first."""
        return max(len(self.events) - 1, 0)

    @property
    def plan_time(self) -> float:
        """Time [s] spent planning, over every plan."""
        return self._plan_time

    @property
    def mapped_disks(self) -> np.ndarray:
        """The disks seen so far (n, 3): x [m], y [m], radius [m]."""
        return self.map.disks

    @property
    def trajectory(self) -> Trajectory | None:
        """The path being driven, None while there is none."""
        return self._trajectory

    @property
    def pose(self) -> tuple[float, float, float] | None:
        """Where the navigator last believed the robot was: x [m], y [m], heading [rad]."""
        return self._believed

    def command(self, observation: Observation) -> WheelCommand:
        x, y, heading = self._believed = self._pose.pose(observation)
        reading = observation.readings.get(LIDAR)
        t = observation.time
        period = self.options.scan_period - 1e-9
        if reading is not None and reading.time - self._last_scan >= period:
            self._last_scan = reading.time
            self._sense(reading.value, (x, y, heading), t)
            self._decide(observation, (x, y, heading), t)
        if self._follower is None:
            return WheelCommand(0.0, 0.0)
        state = observation.state
        seen = Observation(
            t - self._started, observation.step,
            RobotState(x, y, heading, state.vx, state.vy, state.yaw_rate, state.wheel_angles,
                       state.wheel_speeds),
        )  # fmt: skip
        return self._follower.command(seen)

    # --- sensing -------------------------------------------------------------------------

    def _sense(self, scan, pose: tuple[float, float, float], t: float) -> None:
        if self._pose.kind == "physics":
            origin = scan.origin
        else:
            mx, my = self._lidar.mount
            x, y, heading = pose
            cos_h, sin_h = math.cos(heading), math.sin(heading)
            origin = (x + cos_h * mx - sin_h * my, y + sin_h * mx + cos_h * my,
                      heading + self._lidar.mount_yaw)  # fmt: skip
        found = detect_disks(scan.ranges, scan.angles, origin, self.options.detector)
        self.map.add(found, t)
        self._scan_points = _points(scan.ranges, scan.angles, origin)

    # --- planning ------------------------------------------------------------------------

    def _decide(self, observation: Observation, pose, t: float) -> None:
        if self._trajectory is None:
            self._replan(observation, pose, t, "start" if not self.events else "retry")
            return
        sample = self._follower.reference.sample(t - self._started) if self._follower else None
        if sample is not None and sample.finished:
            return
        along = sample.arc_length if sample is not None else 0.0
        tail = trajectory_tail(self._trajectory, max(along - 0.05, 0.0))
        if tail is not None and self._blocks(tail, pose[:2]):
            self._replan(observation, pose, t, "blocked")

    def _effective_disks(self, at: tuple[float, float], inflation: float) -> np.ndarray:
        """The mapped disks, each shrunk so that it does not hold `at` nor the goal once
        inflated (a robot already inside an inflated disk may still leave it)."""
        disks = self.map.disks
        if not len(disks):
            return disks
        radius = disks[:, 2].copy()
        for point in (at, self._goal):
            distance = np.hypot(disks[:, 0] - point[0], disks[:, 1] - point[1])
            radius = np.minimum(radius, distance - inflation - 1e-4)
        disks[:, 2] = radius
        return disks[radius > 1e-3]

    def _blocks(self, tail: Trajectory, at: tuple[float, float]) -> bool:
        disks = self._effective_disks(at, self._inflation)
        if not len(disks):
            return False
        depth = trajectory_depths(tail, disks[:, :2], disks[:, 2] + self._inflation)
        return bool((depth > self._tolerance).any())

    def _plan(self, start: tuple[float, float]) -> tuple[Trajectory | None, np.ndarray]:
        # With the full inflation first, then without the clearance: a map that closes a
        # gap by a few millimetres should not strand the robot.
        for inflation in dict.fromkeys((self._inflation, self._footprint)):
            disks = self._effective_disks(start, inflation)
            try:
                problem = planner.Problem(
                    start=start, goal=self._goal,
                    obstacles=tuple(planner.Disk((d[0], d[1]), d[2]) for d in disks),
                    inflation=inflation, bounds=self._bounds,
                )  # fmt: skip
            except planner.InvalidProblemError:
                continue
            result = planner.plan(problem, self.method, **self._planner_options)
            self._plan_time += result.plan_time
            if result.found:
                return result.trajectory, disks
        return None, self._effective_disks(start, self._inflation)

    def _replan(self, observation: Observation, pose, t: float, reason: str) -> None:
        x, y, heading = pose
        speeds = observation.state.wheel_speeds
        v0 = 0.5 * (speeds[0] + speeds[1]) * self._geometry.wheel_radius
        trajectory, disks = self._plan((x, y))
        reference: Reference | StopAndTurnReference | None = None
        driven = trajectory
        if trajectory is not None:
            turn = abs(float(wrap_angle(trajectory.segments[0].start_heading - heading)))
            if v0 <= _AT_REST:
                reference = self._reference(trajectory, heading)
            elif turn <= self.options.join_angle:
                reference = self._reference(trajectory, None, v0)
            else:
                stop = self._stopping(x, y, heading, v0)
                from_stop, stop_disks = self._plan(stop.end)
                if from_stop is not None:
                    disks = stop_disks
                    driven = Trajectory((stop, *from_stop.segments))
                    braking = self._reference(Trajectory((stop,)), None, v0, self._brake)
                    rest = self._reference(from_stop, heading)
                    reference = _chain(braking, rest)
                else:
                    reference = self._reference(trajectory, heading)
        self.events.append(PlanEvent(t, (x, y), disks, driven, reason, self._scan_points))
        if reference is None:
            self._trajectory = None
            self._follower = None
            return
        self._trajectory = driven
        self._started = t
        self._follower = PathFollower(reference, self._geometry, self._period)

    def _stopping(self, x: float, y: float, heading: float, v0: float) -> Line:
        """The straight line along which the robot brakes from `v0` [m/s] to rest."""
        distance = max(v0 * v0 / (2.0 * self._brake), 1e-3)
        end = (x + distance * math.cos(heading), y + distance * math.sin(heading))
        return Line((x, y), end)

    def _reference(
        self,
        trajectory: Trajectory,
        start_heading: float | None,
        v0: float = 0.0,
        accel: float | None = None,
    ) -> Reference | StopAndTurnReference:
        robot = self._scenario.robot
        resolution = self._scenario.planner.resolution
        accel = robot.accel if accel is None else accel
        if v0 <= _AT_REST:
            return reference_for(
                trajectory, self._geometry, robot.speed, accel, resolution, start_heading,
                stop_and_turn=not trajectory.is_g1(),
            )  # fmt: skip
        path = dda(trajectory, resolution)
        return Reference(path, _moving_profile(trajectory, path, self._geometry, robot.speed,
                                               accel, v0))  # fmt: skip


def _chain(
    first: Reference | StopAndTurnReference, second: Reference | StopAndTurnReference
) -> StopAndTurnReference:
    """Two references driven one after the other."""
    pieces: list[Reference] = []
    for reference in (first, second):
        if isinstance(reference, StopAndTurnReference):
            pieces.extend(reference.pieces)
        else:
            pieces.append(reference)
    return StopAndTurnReference(pieces)


def _points(ranges: np.ndarray, angles: np.ndarray, origin) -> np.ndarray:
    hit = np.isfinite(ranges)
    directions = origin[2] + angles[hit]
    r = ranges[hit]
    return np.column_stack([origin[0] + r * np.cos(directions), origin[1] + r * np.sin(directions)])
