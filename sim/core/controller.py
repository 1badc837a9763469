"""Speed profile, DDA reference and path-tracking law that turn a `Trajectory` into wheel speeds.

The speed profile is the fastest the robot can drive (`sim.core.drive` states its limits).
The reference walks the DDA points of the trajectory (paper §II) at the profile's speed, and
waits for a robot that falls behind; the controller feeds its increments forward as wheel
speeds and corrects what the physics adds (slip, caster drag) with Kanayama's tracking law.
docs/driving.md explains the whole.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.dda import DDAPath, dda
from planner.geometry import wrap_angle
from planner.trajectory import G1_HEADING_TOL, G1_POSITION_TOL, Trajectory
from sim.core.drive import JOIN_DEVIATION, LIMIT_NAMES, WHEEL_SPEED_HEADROOM, DriveModel
from sim.core.robot import RobotGeometry
from sim.core.skid import SkidTurn

__all__ = [
    "HEADING_TOLERANCE",
    "JOIN_DEVIATION",
    "LOOKAHEAD",
    "WHEEL_SPEED_HEADROOM",
    "CurvatureStep",
    "Gains",
    "LimitCut",
    "PathProgress",
    "Reference",
    "ReferenceSample",
    "SpeedProfile",
    "StopAndTurnReference",
    "TrackingController",
    "TurnProfile",
    "g1_pieces",
    "reference_for",
    "speed_profile",
]

#: Start heading error [rad] below which no in-place turn is planned.
HEADING_TOLERANCE = 1e-6


def _trapezoid_time(distance: float, speed: float, accel: float) -> float:
    """Time [s] to cover `distance` [m] from rest to rest at `accel` [m/s²], capped at `speed`."""
    if distance <= speed * speed / accel:
        return 2.0 * math.sqrt(distance / accel)
    return distance / speed + speed / accel


@dataclass(frozen=True, slots=True)
class TurnProfile:
    """An in-place turn from rest to rest, with each wheel rim on a trapezoidal speed profile.

    Attributes
    ----------
    start_heading : float
        Heading [rad] at the start of the turn.
    angle : float
        Signed turn [rad], positive counter-clockwise, at most pi in magnitude.
    rate : float
        Peak yaw rate [rad/s].
    accel : float
        Yaw acceleration [rad/s²].
    duration : float
        Time [s] the turn takes.
    """

    start_heading: float
    angle: float
    rate: float
    accel: float
    duration: float

    def heading_at(self, t: float) -> float:
        """Heading [rad] at `t` [s] from the start of the turn (not wrapped)."""
        t = min(max(t, 0.0), self.duration)
        total = abs(self.angle)
        ramp = self.rate / self.accel
        if 2.0 * ramp >= self.duration:
            half = 0.5 * self.duration
            if t <= half:
                turned = 0.5 * self.accel * t * t
            else:
                turned = total - 0.5 * self.accel * (self.duration - t) ** 2
        elif t <= ramp:
            turned = 0.5 * self.accel * t * t
        elif t >= self.duration - ramp:
            turned = total - 0.5 * self.accel * (self.duration - t) ** 2
        else:
            turned = 0.5 * self.rate * ramp + self.rate * (t - ramp)
        return self.start_heading + math.copysign(turned, self.angle)


@dataclass(frozen=True, slots=True)
class LimitCut:
    """Where one limit of the robot cut what the scenario asked for most.

    Attributes
    ----------
    limit : str
        Which: ``rim``, ``scrub``, ``lateral``, ``yaw`` or ``drift`` hold the speed below
        the requested one; ``torque`` or ``traction`` the acceleration below the requested
        one (see `sim.core.drive`); ``regulate`` is the scenario's own slowing near obstacles.
    arc_length : float
        Distance [m] along the DDA points where it cut most.
    position : tuple of float
        That point (x, y) [m].
    allowed : float
        What the limit allows there: a speed [m/s], or for ``torque`` and ``traction`` an
        acceleration [m/s²].
    requested : float
        What was asked for: ``robot.speed`` [m/s], or ``robot.accel`` [m/s²].
    length : float
        Length [m] of the path over which this limit sets the profile.
    braking : bool
        For ``torque`` and ``traction``: whether it cut the braking rather than speeding up.
    """

    limit: str
    arc_length: float
    position: tuple[float, float]
    allowed: float
    requested: float
    length: float
    braking: bool = False


@dataclass(frozen=True, slots=True)
class CurvatureStep:
    """A point where the path's curvature jumps, and the ramp the robot turns it over.

    Attributes
    ----------
    arc_length : float
        Distance [m] along the DDA points of the middle of the step: midway between the
        midpoints of the increments either side, between which the reference interpolates
        its heading.
    step : float
        The jump in curvature [1/m], signed: the curvature after less the curvature before.
    ramp : float
        Length [m] ``ℓ`` of the ramp, centred on the step (`DriveModel.join_ramp`).
    width : float
        Half the distance [m] between those two increment midpoints.
    """

    arc_length: float
    step: float
    ramp: float
    width: float = 0.0

    def heading_offset(self, arc_length: float) -> float:
        """What the ramp adds to the reference's heading [rad] at `arc_length` [m]: the
        curvature turning linearly from before to after over the ramp (a clothoid), less
        its turning over the DDA's own `width`. Zero outside the ramp, and when the ramp is
        no longer than the DDA's turn.

        The DDA's first increment on an arc points a whole increment's turn ahead, not
        half of it (eq. (9) takes the x just updated): the reference keeps that one
        increment's extra turn.

        Examples
        --------
        >>> bend = CurvatureStep(arc_length=1.0, step=2.0, ramp=0.4)
        >>> [round(bend.heading_offset(s), 12) for s in (0.8, 0.9, 1.0, 1.1, 1.2)]
        [0.0, 0.025, 0.1, 0.025, 0.0]
        """
        half = 0.5 * self.ramp
        u = arc_length - self.arc_length
        if not -half < u < half or half <= self.width:
            return 0.0
        ramp = 0.5 * (u + half) ** 2 / self.ramp
        w = self.width
        if u <= -w:
            dda = 0.0
        elif u < w:
            dda = 0.25 * (u + w) ** 2 / w
        else:
            dda = u
        return self.step * (ramp - dda)


@dataclass(frozen=True, slots=True)
class SpeedProfile:
    """Speed [m/s] and time [s] at every DDA point, from rest at the start to rest at the goal.

    Attributes
    ----------
    arc_length : ndarray, shape (n + 1,)
        Distance [m] along the DDA points.
    speed : ndarray, shape (n + 1,)
        Profile speed [m/s] at each point.
    time : ndarray, shape (n + 1,)
        Time [s] the reference passes each point, counted from the start of the run (so it
        includes the in-place turn).
    speed_limit : ndarray, shape (n + 1,)
        The speed [m/s] each point may not exceed: the cruise speed, or less where the
        rims, the lateral acceleration or a curvature step hold it lower (or the
        scenario's regulation near obstacles).
    turn : TurnProfile or None
        The in-place turn that comes first, when the start heading is not the path's.
    requested_speed : float
        The cruise speed [m/s] asked for.
    cruise_speed : float
        The cruise speed [m/s] driven on a line: the requested one, or less where the wheels
        (with their headroom) cannot turn fast enough.
    cuts : tuple of LimitCut
        Each limit that cut the requested speed or acceleration, where it cut most; in the
        order of `sim.core.drive.LIMIT_NAMES`.
    joins : tuple of CurvatureStep
        The curvature steps of the path, each with the ramp over which the robot turns
        into its new curvature.
    """

    arc_length: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    speed_limit: np.ndarray
    turn: TurnProfile | None
    requested_speed: float = math.nan
    cruise_speed: float = math.nan
    cuts: tuple[LimitCut, ...] = ()
    joins: tuple[CurvatureStep, ...] = ()

    @property
    def speed_capped(self) -> bool:
        """True when the wheels cannot give the requested cruise speed."""
        return self.cruise_speed < self.requested_speed

    @property
    def ideal_time(self) -> float:
        """Arrival time [s] of a robot that follows the profile exactly."""
        return float(self.time[-1])

    @property
    def turn_time(self) -> float:
        """Duration [s] of the in-place turn, zero if there is none."""
        return self.turn.duration if self.turn is not None else 0.0


def speed_profile(
    trajectory: Trajectory,
    path: DDAPath,
    geometry: RobotGeometry,
    speed: float,
    accel: float,
    *,
    start_heading: float | None = None,
    headroom: float = WHEEL_SPEED_HEADROOM,
    join_deviation: float = JOIN_DEVIATION,
    ceiling: np.ndarray | None = None,
) -> SpeedProfile:
    """The fastest speed profile along `path` that the robot can drive: within the cruise
    speed and acceleration asked for, and within its own limits (`sim.core.drive`).

    Each DDA point may not exceed the cruise speed, nor on either increment it joins (on a
    ramp, the steeper side) the speed at which the outer rim reaches its limit,
    ``v (1 + b |κ|) ≤ u_max``, nor the lateral acceleration's,
    ``v² |κ| ≤ min(μ g s, g s b / z)``, nor, for a skid-steer robot, the speed at which its
    outer side's torque-speed line still gives the scrub; within ``±ℓ / 2`` of a curvature
    step, the speed at which the motors can turn into the new curvature over
    ``ℓ = sqrt(24 e / |Δκ|)`` (`DriveModel.join_limit`). A skid-steer robot's body drifts
    out of its turns: at each point the drift of its steady turn is bounded
    (`sim.core.skid.SkidTurn.drift_limit`), and within ``±ℓ / 2`` of a step the speed is one
    at which its heading turns the step in the drift within a deviation budget
    (`sim.core.skid.SkidTurn.step_limit`). A forward pass then limits the
    speed-up from rest, increment by increment, to
    ``v_{i+1}² ≤ v_i² + 2 min(accel, a_torque, a_traction) Δs``, with the torque the motors'
    torque-speed lines leave at the new speed (it only falls as the wheels speed up) and
    the grip the load and the lateral force leave at the speed the increment starts from
    (at the lateral limit none is left); a backward pass limits braking the same way, so
    the robot slows before a tight arc or a curvature step and stops at the goal. Within an
    increment the speed changes at a constant rate.

    Parameters
    ----------
    trajectory : Trajectory
        The planned path; it gives each increment's curvature.
    path : DDAPath
        Its DDA points, as `planner.dda.dda` returns them.
    geometry : RobotGeometry
        The robot: wheels, motors, masses and friction.
    speed : float
        Cruise speed [m/s].
    accel : float
        Acceleration limit [m/s²], for speeding up and for braking.
    start_heading : float, optional
        The robot's heading [rad] at the start. If it differs from the path's, an in-place
        turn comes first: each wheel rim speeds up and slows down as the robot would on a
        line, at the same `speed` and `accel` limits and within the yaw acceleration the
        motors give at rest.
    headroom : float
        Fraction of each limit the profile may use (`sim.core.drive.DriveModel`).
    join_deviation : float
        Deviation budget [m] ``e`` of a curvature step.
    ceiling : ndarray, shape (n + 1,), optional
        A further speed limit [m/s] at each point (the scenario's slowing near obstacles).

    Returns
    -------
    SpeedProfile

    Examples
    --------
    >>> from planner import Line
    >>> from sim.core.robot import load_robot_geometry
    >>> line = Trajectory([Line((0, 0), (2, 0))])
    >>> profile = speed_profile(line, dda(line), load_robot_geometry(), speed=0.5, accel=1.0)
    >>> round(profile.ideal_time, 3)  # 2 m at 0.5 m/s, plus 0.5 s lost speeding up and braking
    4.5
    """
    if not (math.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: must be finite and > 0, got {speed}")
    if not (math.isfinite(accel) and accel > 0):
        raise ValueError(f"accel: must be finite and > 0, got {accel}")
    model = DriveModel.of(geometry, headroom)  # checks the headroom
    if not (math.isfinite(join_deviation) and join_deviation >= 0):
        raise ValueError(f"join_deviation: must be finite and >= 0, got {join_deviation}")
    steps = path.step_lengths
    count = len(steps)
    curvature = np.array([seg.curvature for seg in trajectory.segments])[path.segment_index]
    arc = path.arc_length

    joins, spans = _curvature_steps(model, curvature, path, join_deviation)
    # Over a ramp the curvature runs from one side's to the other's: the larger holds.
    steepest = np.abs(curvature)
    steepest = np.maximum(np.append(steepest, steepest[-1]), np.insert(steepest, 0, steepest[0]))
    yaw = np.full(count + 1, np.inf)
    drift = np.full(count + 1, np.inf)
    skid = SkidTurn.of(geometry) if geometry.wheels_per_side > 1 else None
    step_limits: dict[tuple[float, float], float] = {}  # a path repeats its steps
    for join, (k, lo, hi) in zip(joins, spans, strict=True):
        before, after = float(curvature[k - 1]), float(curvature[k])
        steepest[lo:hi] = np.maximum(steepest[lo:hi], max(abs(before), abs(after)))
        np.minimum(yaw[lo:hi], model.join_limit(before, after, join.ramp), out=yaw[lo:hi])
        if skid is not None:
            if (before, after) not in step_limits:
                step_limits[before, after] = skid.step_limit(
                    before, after, model.yaw_acceleration, model.rim_speed
                )
            np.minimum(drift[lo:hi], step_limits[before, after], out=drift[lo:hi])
    if skid is not None:
        for kappa in np.unique(steepest[steepest > 0]):
            turning = steepest == kappa
            limit = skid.drift_limit(float(kappa), model.rim_speed)
            drift[turning] = np.minimum(drift[turning], limit)
    bounds = {
        "rim": model.rim_limit(steepest),
        "lateral": model.lateral_limit(steepest),
        "yaw": yaw,
        "drift": drift,
        "scrub": model.scrub_limit(steepest),
    }
    if ceiling is not None:
        bounds["regulate"] = np.asarray(ceiling, dtype=float)
    point_limit = np.minimum.reduce([np.full(count + 1, float(speed)), *bounds.values()])
    point_limit[0] = point_limit[-1] = 0.0

    v_list = point_limit.tolist()
    kappa = curvature.tolist()
    step_list = steps.tolist()
    cut_accel: list[tuple[int, str, float, bool]] = []  # (point, limit, allowed, braking)
    for braking in (False, True):
        _accelerate(v_list, step_list, kappa, accel, model, braking, cut_accel)
    v = np.asarray(v_list)

    turn = None
    if start_heading is not None:
        first = path.headings[0] if count else 0.0
        angle = float(wrap_angle(float(first) - start_heading))
        if abs(angle) > HEADING_TOLERANCE:
            half_track = model.turn_half_track
            rim_speed = min(speed, model.rim_speed, model.scrub_rim_speed)
            rim_accel = min(accel, model.yaw_acceleration() * half_track)
            duration = _trapezoid_time(abs(angle) * half_track, rim_speed, rim_accel)
            turn = TurnProfile(
                start_heading=float(start_heading),
                angle=angle,
                rate=rim_speed / half_track,
                accel=rim_accel / half_track,
                duration=duration,
            )
    pair = v[:-1] + v[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(steps > 0, 2.0 * steps / np.where(pair > 0, pair, 1.0), 0.0)
    start = turn.duration if turn is not None else 0.0
    time = start + np.concatenate([[0.0], np.cumsum(dt)])
    cuts = _speed_cuts(bounds, v, float(speed), path) + _accel_cuts(
        cut_accel, v, float(accel), path
    )
    order = {name: k for k, name in enumerate((*LIMIT_NAMES, "regulate"))}
    return SpeedProfile(
        arc_length=arc, speed=v, time=time, speed_limit=point_limit, turn=turn,
        requested_speed=float(speed), cruise_speed=float(min(speed, model.rim_speed)),
        cuts=tuple(sorted(cuts, key=lambda cut: order[cut.limit])), joins=tuple(joins),
    )  # fmt: skip


def _accelerate(
    v: list[float],
    steps: list[float],
    kappa: list[float],
    accel: float,
    model: DriveModel,
    braking: bool,
    found: list[tuple[int, str, float, bool]],
) -> None:
    """One pass over the speed limits `v` [m/s] of the points, in place: forward, speeding
    up from each point to the next within `accel` [m/s²] and what the motors and the grip
    give at the new speed; or, `braking`, the same backward. Appends each point the robot's
    own limits held back to `found`."""
    indices = range(len(steps) - 1, -1, -1) if braking else range(len(steps))
    for i in indices:
        here, there = (i + 1, i) if braking else (i, i + 1)
        start, ceiling = v[here], v[there]
        if ceiling <= start:
            continue
        reach = math.sqrt(start * start + 2.0 * accel * steps[i])
        end = min(reach, ceiling)
        # The torque at the new speed, as the motors' only falls as the wheels speed up; the
        # grip at the speed the increment starts from, as at the lateral acceleration's
        # limit the friction circle leaves none.
        torque = model.torque_acceleration(end, kappa[i], braking=braking)
        traction = model.traction_acceleration(start, kappa[i], braking=braking, cap=accel)
        allowed = min(torque, traction)
        if allowed < accel:
            limited = math.sqrt(start * start + 2.0 * allowed * steps[i])
            if limited < ceiling:
                found.append(
                    (there, "torque" if torque <= traction else "traction", allowed, braking)
                )
            end = min(limited, ceiling)
        v[there] = end


def _curvature_steps(
    model: DriveModel, curvature: np.ndarray, path: DDAPath, deviation: float
) -> tuple[list[CurvatureStep], list[tuple[int, int, int]]]:
    """Every curvature step between two increments, with the DDA point ``k`` it joins
    increments ``k - 1`` and ``k`` at and the slice ``lo:hi`` of points its ramp covers (at
    least ``k`` itself)."""
    arc = path.arc_length
    joins, spans = [], []
    for k in np.nonzero(np.diff(curvature))[0] + 1:  # point k joins increments k-1 and k
        before, after = float(curvature[k - 1]), float(curvature[k])
        # The DDA headings turn between the midpoints of the increments either side.
        half_before, half_after = 0.5 * (arc[k] - arc[k - 1]), 0.5 * (arc[k + 1] - arc[k])
        middle = float(arc[k] + 0.5 * (half_after - half_before))
        width = float(0.5 * (half_before + half_after))
        # A ramp ends within the path, where the robot stands on the path's own heading.
        room = 2.0 * min(middle - arc[0], arc[-1] - middle)
        ramp = min(model.join_ramp(before, after, deviation), float(room))
        lo, hi = np.searchsorted(arc, [middle - 0.5 * ramp, middle + 0.5 * ramp], side="left")
        joins.append(CurvatureStep(middle, after - before, ramp, width))
        spans.append((int(k), int(min(lo, k)), int(max(hi, k + 1))))
    return joins, spans


def _binding_length(mask: np.ndarray, path: DDAPath) -> float:
    """Length [m] of the increments that end at a point of `mask`."""
    return float(path.step_lengths[mask[1:]].sum())


def _speed_cuts(
    bounds: dict[str, np.ndarray], v: np.ndarray, requested: float, path: DDAPath
) -> list[LimitCut]:
    """The speed limits that set the profile somewhere below the requested speed."""
    cuts = []
    for name, bound in bounds.items():
        # Reached to 1e-6: a speed-up whose grip shrinks as it nears the bound only tends to it.
        binding = (bound < requested) & (v >= bound * (1.0 - 1e-6))
        binding[0] = binding[-1] = False
        if not binding.any():
            continue
        worst = int(np.flatnonzero(binding)[np.argmin(bound[binding])])
        x, y = path.points[worst]
        cuts.append(
            LimitCut(name, float(path.arc_length[worst]), (float(x), float(y)),
                     float(bound[worst]), requested, _binding_length(binding, path))
        )  # fmt: skip
    return cuts


def _accel_cuts(
    found: list[tuple[int, str, float, bool]], v: np.ndarray, requested: float, path: DDAPath
) -> list[LimitCut]:
    """The acceleration limits that set the profile somewhere below the requested
    acceleration, where they allow the least (a cut the other pass undid does not count)."""
    worst: dict[str, tuple[int, float, bool]] = {}
    marks: dict[str, np.ndarray] = {}
    speeds = v.tolist()
    reached: dict[tuple[int, bool], tuple[str, float]] = {}
    for point, name, allowed, braking in found:
        reached.setdefault((point, braking), (name, allowed))
    for (point, braking), (name, allowed) in reached.items():
        # The pass's speed is the final one only where the other pass left it.
        neighbour = point - 1 if not braking else point + 1
        step = float(path.step_lengths[min(point, neighbour)])
        expected = math.sqrt(speeds[neighbour] ** 2 + 2.0 * allowed * step)
        if abs(speeds[point] - expected) > 1e-9 * max(1.0, expected):
            continue
        marks.setdefault(name, np.zeros(len(v), dtype=bool))[point] = True
        if name not in worst or allowed < worst[name][1]:
            worst[name] = (point, allowed, braking)
    cuts = []
    for name, (point, allowed, braking) in worst.items():
        x, y = path.points[point]
        cuts.append(
            LimitCut(name, float(path.arc_length[point]), (float(x), float(y)), allowed,
                     requested, _binding_length(marks[name], path), braking)
        )  # fmt: skip
    return cuts


@dataclass(frozen=True, slots=True)
class ReferenceSample:
    """Where the reference is at one instant.

    Attributes
    ----------
    x, y : float
        Reference position [m].
    heading : float
        Reference heading [rad], not wrapped.
    arc_length : float
        Distance [m] along the DDA points.
    finished : bool
        True once the reference has reached the last DDA point.
    """

    x: float
    y: float
    heading: float
    arc_length: float
    finished: bool


class Reference:
    """The DDA points of a trajectory walked in time by a speed profile.

    Within an increment the speed changes at a constant rate, as the profile assumes; the
    heading is the increments' direction, interpolated in distance between their midpoints
    so that it turns smoothly along a DDA arc.

    Parameters
    ----------
    path : DDAPath
        DDA points of the trajectory.
    profile : SpeedProfile
        Its speed profile.
    """

    __slots__ = (
        "_accel",
        "_cursor",
        "_half",
        "_headings",
        "_increments",
        "_join_starts",
        "_joins",
        "_longest_ramp",
        "_points",
        "_s",
        "_speed",
        "_steps",
        "_time",
        "_turn",
        "path",
        "profile",
    )

    def __init__(self, path: DDAPath, profile: SpeedProfile) -> None:
        self.path = path
        self.profile = profile
        steps = path.step_lengths
        speed = profile.speed
        with np.errstate(divide="ignore", invalid="ignore"):
            accel = np.where(steps > 0, (speed[1:] ** 2 - speed[:-1] ** 2) / (2.0 * steps), 0.0)
        # Scalar lists: indexing them is much cheaper than indexing numpy arrays.
        self._points = path.points.tolist()
        self._increments = path.increments.tolist()
        self._steps = steps.tolist()
        self._half = (0.5 * steps).tolist()
        self._headings = np.unwrap(path.headings).tolist()
        self._s = path.arc_length.tolist()
        self._speed = speed.tolist()
        self._accel = accel.tolist()
        self._time = profile.time.tolist()
        self._turn = profile.turn
        self._cursor = 0
        joins = profile.joins
        self._joins = joins
        self._join_starts = [join.arc_length - 0.5 * join.ramp for join in joins]
        self._longest_ramp = max((join.ramp for join in joins), default=0.0)

    @property
    def duration(self) -> float:
        """Time [s] the reference takes to reach the goal (the ideal time)."""
        return self._time[-1]

    @property
    def polyline(self) -> tuple[np.ndarray, np.ndarray]:
        """The DDA points (shape (n + 1, 2)) [m] and the arc length [m] at each, as the
        samples count it."""
        return self.path.points, self.path.arc_length

    def time_at(self, arc_length: float) -> float:
        """The last time [s] at which the reference has gone no further than `arc_length`
        [m] along the DDA points; infinite at and beyond the goal.

        It is the profile's time inverted: the reference reaches `arc_length` then and
        passes it right after, unless it rests there (at the start, during the turn).
        """
        s = self._s
        last = len(s) - 1
        if arc_length >= s[last]:
            return math.inf
        if arc_length <= 0.0:
            i, along = 0, 0.0
        else:
            i = bisect.bisect_right(s, arc_length) - 1
            along = arc_length - s[i]
        v = self._speed[i]
        root = math.sqrt(max(0.0, v * v + 2.0 * self._accel[i] * along))
        if v + root <= 0.0:  # an increment between two points at rest: it waits to the end
            return self._time[i + 1] if along > 0.0 else self._time[i]
        return self._time[i] + 2.0 * along / (v + root)

    def sample(self, t: float) -> ReferenceSample:
        """The reference at time `t` [s] from the start of the run.

        Successive calls are cheapest with non-decreasing `t`, as in a simulation.
        """
        turn = self._turn
        if turn is not None and t < turn.duration:
            x, y = self._points[0]
            return ReferenceSample(x, y, turn.heading_at(t), 0.0, False)
        times = self._time
        last = len(times) - 1
        if t >= times[last] or last == 0:
            x, y = self._points[last]
            return ReferenceSample(x, y, self._headings[-1], self._s[last], True)
        i = self._cursor
        if times[i] > t:
            i = bisect.bisect_right(times, t) - 1
        while times[i + 1] <= t:
            i += 1
        self._cursor = i
        u = t - times[i]
        along = min(self._speed[i] * u + 0.5 * self._accel[i] * u * u, self._steps[i])
        fraction = along / self._steps[i] if self._steps[i] > 0 else 0.0
        px, py = self._points[i]
        dx, dy = self._increments[i]
        return ReferenceSample(
            px + fraction * dx, py + fraction * dy, self._heading(i, along), self._s[i] + along,
            False,
        )  # fmt: skip

    def _heading(self, i: int, along: float) -> float:
        return self._dda_heading(i, along) + self._ramps(self._s[i] + along)

    def _dda_heading(self, i: int, along: float) -> float:
        headings = self._headings
        half = self._half
        if along >= half[i]:
            if i + 1 >= len(headings):
                return headings[i]
            span = half[i] + half[i + 1]
            return headings[i] + (along - half[i]) / span * (headings[i + 1] - headings[i])
        if i == 0:
            return headings[0]
        span = half[i - 1] + half[i]
        return headings[i] - (half[i] - along) / span * (headings[i] - headings[i - 1])

    def _ramps(self, s: float) -> float:
        """What the curvature steps' ramps near `s` [m] add to the heading [rad]."""
        starts = self._join_starts
        if not starts:
            return 0.0
        k = bisect.bisect_right(starts, s)
        offset = 0.0
        while k > 0 and starts[k - 1] > s - self._longest_ramp:
            k -= 1
            offset += self._joins[k].heading_offset(s)
        return offset


@dataclass(frozen=True, slots=True)
class Gains:
    """Gains of the tracking law (Kanayama et al., 1990), plus a heading term for turning on
    the spot.

    Attributes
    ----------
    along : float
        Speed per metre of along-track error [1/s].
    lateral : float
        Yaw rate per metre of cross-track error, per m/s of reference speed [1/m²].
    heading : float
        Yaw rate per radian of heading error, per m/s of reference speed [1/m].
    heading_rate : float
        Yaw rate per radian of heading error that does not scale with speed [1/s]; it is
        what holds the heading while the reference turns in place.
    heading_span : float
        Heading error [rad] the feedback may ask the motors' whole yaw acceleration to
        correct. It caps the lateral loop's natural frequency ``v sqrt(k_lateral)`` [rad/s]
        at ``sqrt(α / heading_span)``, with ``α`` the yaw acceleration the motors give at
        the reference's speed (`sim.core.drive.DriveModel.yaw_acceleration`): a faster
        loop would ask for more than they give and swing about the path.
    """

    along: float = 8.0
    lateral: float = 150.0
    heading: float = 25.0
    heading_rate: float = 8.0
    heading_span: float = 0.5


class PathProgress:
    """How far along a polyline a moving point has come: the arc length of its nearest
    point, found by walking from where the last call left off.

    The walk steps to the next increment (or the one before) while that one is nearer the
    point, never both ways in one call, and over repeated points (where two pieces of a
    path meet); so a point that moves a little at a time is followed along the polyline,
    round its corners, even where the polyline passes near itself.

    Parameters
    ----------
    points : array_like, shape (n + 1, 2)
        The polyline [m].
    arc_length : array_like, shape (n + 1,)
        Arc length [m] at each point; it may stand still across an increment (a gap).

    Examples
    --------
    >>> progress = PathProgress([[0, 0], [1, 0], [1, 1]], [0, 1, 2])
    >>> progress.locate(0.4, 0.1), progress.locate(1.2, 0.5), progress.locate(3.0, 3.0)
    (0.4, 1.5, 2.0)
    """

    __slots__ = ("_cursor", "_dx", "_dy", "_length2", "_s", "_x", "_y")

    def __init__(self, points, arc_length) -> None:
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        arc = np.asarray(arc_length, dtype=float)
        if len(arc) != len(points) or len(points) < 2:
            raise ValueError(
                f"points, arc_length: need as many arc lengths as points, and 2 points or "
                f"more, got {len(points)} and {len(arc)}"
            )
        increments = np.diff(points, axis=0)
        self._x = points[:, 0].tolist()
        self._y = points[:, 1].tolist()
        self._dx = increments[:, 0].tolist()
        self._dy = increments[:, 1].tolist()
        self._length2 = (increments**2).sum(axis=1).tolist()
        self._s = arc.tolist()
        self._cursor = self._step(-1, 1)
        if self._cursor < 0:
            self._cursor = 0  # every point the same

    def _step(self, i: int, direction: int) -> int:
        """The next increment from `i` in `direction` that is not a repeated point; -1 if
        there is none."""
        i += direction
        length2 = self._length2
        while 0 <= i < len(length2) and length2[i] == 0.0:
            i += direction
        return i if 0 <= i < len(length2) else -1

    def _nearest(self, i: int, x: float, y: float) -> tuple[float, float]:
        """Squared distance [m²] from (x, y) to increment `i`, and where along it [0, 1]."""
        length2 = self._length2[i]
        px, py, dx, dy = self._x[i], self._y[i], self._dx[i], self._dy[i]
        u = ((x - px) * dx + (y - py) * dy) / length2 if length2 > 0.0 else 0.0
        u = min(max(u, 0.0), 1.0)
        ex, ey = px + u * dx - x, py + u * dy - y
        return ex * ex + ey * ey, u

    def locate(self, x: float, y: float) -> float:
        """The arc length [m] of the point of the polyline nearest (x, y) [m], near the
        last one found."""
        i = self._cursor
        d, u = self._nearest(i, x, y)
        for direction in (1, -1):
            moved = False
            while (j := self._step(i, direction)) >= 0:
                dj, uj = self._nearest(j, x, y)
                if dj >= d:
                    break
                i, d, u, moved = j, dj, uj, True
            if moved:
                break
        self._cursor = i
        return self._s[i] + u * (self._s[i + 1] - self._s[i])


#: Distance [m] the reference may run ahead of the robot's progress along the path.
LOOKAHEAD = 0.05


class TrackingController:
    """From the reference and the robot's pose to wheel speeds.

    The reference advances with the robot's progress, not with the clock alone. It keeps
    its own clock ``τ``, the time of the speed profile: each call advances it by the time
    since the last call, but never so far that the reference's arc length passes the
    robot's progress along the path (the arc length of its nearest DDA point) by more
    than `lookahead`. A robot that falls behind finds the reference waiting for it, a
    little ahead, at the profile's speed for that point of the path: it is not pulled
    toward a point further along, and cuts no corner. ``t - τ`` is how long the reference
    has waited (`delay`).

    Feed-forward: the reference's speed ``v`` over the next control step (its advance along
    the DDA increments from ``τ`` to ``τ`` plus the control period) and its yaw rate ``ω``
    (the change of increment heading over that step). Feedback, with the pose error
    ``(e_x, e_y, e_θ)`` in the robot frame::

        v_cmd = v cos e_θ + k_along e_x
        ω_cmd = ω + v (k_lateral e_y + k_heading sin e_θ) + k_heading_rate sin e_θ

    and each wheel is asked for ``(v_cmd ∓ ω_cmd·track/2) / r_wheel``, both scaled down
    together when one would pass the wheel limit, which keeps the commanded curvature. These
    are what the motors are asked for; what they deliver is up to their torque-speed lines
    and the physics. Where ``v sqrt(k_lateral)`` would pass the cap of
    `Gains.heading_span`, ``k_lateral`` and ``k_heading`` are scaled down by ``f²`` and
    ``f`` that bring it there, which keeps the loop's damping.

    Parameters
    ----------
    reference : Reference or StopAndTurnReference
        The reference to follow.
    geometry : RobotGeometry
        Wheel radius, track and wheel speed limit.
    control_period : float
        Time [s] between two calls of `wheel_speeds`.
    gains : Gains
        Feedback gains.
    lookahead : float
        Distance [m] the reference may run ahead of the robot's progress.
    """

    __slots__ = (
        "_cache",
        "_clock",
        "_gains",
        "_half_track",
        "_last",
        "_limit",
        "_lookahead",
        "_progress",
        "_radius",
        "_skid",
        "_span",
        "_yaw_acceleration",
        "control_period",
        "reference",
    )

    def __init__(
        self,
        reference: Reference | StopAndTurnReference,
        geometry: RobotGeometry,
        control_period: float,
        gains: Gains | None = None,
        *,
        lookahead: float = LOOKAHEAD,
    ) -> None:
        if not (math.isfinite(control_period) and control_period > 0):
            raise ValueError(f"control_period: must be finite and > 0, got {control_period}")
        if not (math.isfinite(lookahead) and lookahead > 0):
            raise ValueError(f"lookahead: must be finite and > 0, got {lookahead}")
        self.reference = reference
        self.control_period = float(control_period)
        gains = gains or Gains()
        self._gains = (gains.along, gains.lateral, gains.heading, gains.heading_rate)
        if not (math.isfinite(gains.heading_span) and gains.heading_span > 0):
            raise ValueError(f"heading_span: must be finite and > 0, got {gains.heading_span}")
        self._span = gains.heading_span * gains.lateral
        model = DriveModel.of(geometry)
        self._yaw_acceleration = model.yaw_acceleration
        self._half_track = model.turn_half_track
        self._skid = SkidTurn.of(geometry) if geometry.wheels_per_side > 1 else None
        self._radius = geometry.wheel_radius
        self._limit = geometry.max_wheel_speed
        self._lookahead = float(lookahead)
        self._progress = PathProgress(*reference.polyline)
        self._clock: float | None = None  # τ of the last call
        self._last: tuple[float, ReferenceSample] | None = None  # (t, sample) of the last call
        self._cache: tuple[float, ReferenceSample] | None = None  # the sample at τ + period

    @property
    def delay(self) -> float:
        """How long [s] the reference has waited for the robot so far: ``t - τ`` at the
        last call of `wheel_speeds`, zero before it."""
        if self._last is None or self._clock is None:
            return 0.0
        return self._last[0] - self._clock

    def target(self, t: float) -> ReferenceSample:
        """The reference sample the controller steers towards at `t` [s]: the one the
        latest `wheel_speeds` call at `t` used; otherwise the reference at `t` less the
        `delay` so far."""
        last = self._last
        if last is not None and abs(last[0] - t) < 1e-9:
            return last[1]
        return self.reference.sample(t - self.delay)

    def wheel_speeds(self, t: float, x: float, y: float, heading: float) -> tuple[float, float]:
        """Left and right wheel speeds [rad/s] for the robot at (x, y) [m], `heading` [rad],
        at time `t` [s]."""
        last = self._last
        clock = t if last is None or self._clock is None else self._clock + (t - last[0])
        progress = self._progress.locate(x, y)
        clock = min(clock, self.reference.time_at(progress + self._lookahead))
        if self._clock is not None:
            clock = max(clock, self._clock)  # the reference waits, it never goes back
        period = self.control_period
        cache = self._cache
        # The sample one period ahead of the previous call's is this call's: reuse it.
        if cache is not None and abs(cache[0] - clock) < 1e-9:
            now = cache[1]
        else:
            now = self.reference.sample(clock)
        later = self.reference.sample(clock + period)
        self._cache = (clock + period, later)
        self._clock = clock
        self._last = (t, now)
        v_ref = (later.arc_length - now.arc_length) / period
        w_ref = (later.heading - now.heading) / period

        k_along, k_lateral, k_heading, k_rate = self._gains
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        dx = now.x - x
        dy = now.y - y
        e_x = cos_h * dx + sin_h * dy
        e_y = -sin_h * dx + cos_h * dy
        half_track, speed_factor, drift = self._half_track, 1.0, 0.0
        if self._skid is not None and v_ref > 0.0:
            # A skid-steer turn: the rims of its steady turn, and the heading that keeps the
            # body's velocity, not its nose, on the path.
            track, speed_factor, drift = self._skid.at(w_ref / v_ref, v_ref)
            half_track = track * self._skid.half_track
        e_h = wrap_angle(now.heading + drift - heading)
        sin_e = math.sin(e_h)
        if v_ref > 0.0:
            # (v f)² k_lateral = α / span: the lateral loop within the yaw acceleration.
            squared = self._yaw_acceleration(v_ref) / (self._span * v_ref * v_ref)
            if squared < 1.0:
                k_lateral *= squared
                k_heading *= math.sqrt(squared)
        v = v_ref * math.cos(e_h) + k_along * e_x
        w = w_ref + v_ref * (k_lateral * e_y + k_heading * sin_e) + k_rate * sin_e

        half = w * half_track
        left = (speed_factor * v - half) / self._radius
        right = (speed_factor * v + half) / self._radius
        peak = max(abs(left), abs(right))
        if peak > self._limit:
            scale = self._limit / peak
            left *= scale
            right *= scale
        return left, right


def reference_for(
    trajectory: Trajectory,
    geometry: RobotGeometry,
    speed: float,
    accel: float,
    resolution: float,
    start_heading: float | None = None,
    *,
    stop_and_turn: bool = False,
    ceiling: Callable[[np.ndarray], np.ndarray] | None = None,
) -> Reference | StopAndTurnReference:
    """The DDA reference of `trajectory` at `resolution` [m] with its speed profile.

    See `speed_profile` for `speed` [m/s], `accel` [m/s²] and `start_heading` [rad]. With
    `stop_and_turn`, a trajectory with corners is split at them into G1 pieces, each driven
    from rest to rest, with an in-place turn at every corner (`StopAndTurnReference`).
    `ceiling`, given the DDA points (shape (n + 1, 2)) [m] of a piece, returns a further
    speed limit [m/s] at each.
    """
    pieces = g1_pieces(trajectory) if stop_and_turn else [trajectory]
    references: list[Reference] = []
    for piece in pieces:
        path = dda(piece, resolution)
        limit = ceiling(path.points) if ceiling is not None else None
        profile = speed_profile(
            piece, path, geometry, speed, accel, start_heading=start_heading, ceiling=limit
        )
        references.append(Reference(path, profile))
        start_heading = float(path.headings[-1])
    return references[0] if len(references) == 1 else StopAndTurnReference(references)


def g1_pieces(trajectory: Trajectory) -> list[Trajectory]:
    """`trajectory` split at each joint where position or heading jumps (its corners)."""
    pieces: list[list] = [[trajectory.segments[0]]]
    for segment, (gap, turn) in zip(trajectory.segments[1:], trajectory.g1_gaps(), strict=True):
        if gap > G1_POSITION_TOL or turn > G1_HEADING_TOL:
            pieces.append([])
        pieces[-1].append(segment)
    return [Trajectory(tuple(piece)) for piece in pieces]


class StopAndTurnReference:
    """G1 references driven one after the other, each from rest to rest and each but the
    first starting with an in-place turn from the heading the previous one ended with.

    Its samples carry one continuous (unwrapped) heading and one arc length across the
    pieces, so the tracking law sees the turns as it sees the start's.

    Parameters
    ----------
    pieces : list of Reference
        The pieces in order; piece k + 1 must start where piece k ends.
    """

    __slots__ = ("_arc_offsets", "_line_shifts", "_pieces", "_starts", "_turn_shifts")

    def __init__(self, pieces: list[Reference]) -> None:
        self._pieces = pieces
        durations = [piece.duration for piece in pieces]
        self._starts = [0.0, *itertools.accumulate(durations)][:-1]
        lengths = [float(piece.path.arc_length[-1]) for piece in pieces]
        self._arc_offsets = [0.0, *itertools.accumulate(lengths)][:-1]
        # Piece headings are unwrapped from their own first increment, and a turn from the
        # wrapped heading it starts at; shift each by whole turns to continue the last one.
        self._turn_shifts: list[float] = []
        self._line_shifts: list[float] = []
        heading = None
        for piece in pieces:
            turn = piece.profile.turn
            first = piece.sample(turn.duration if turn is not None else 0.0).heading
            if heading is None:
                turn_shift = 0.0
                line_shift = (
                    0.0 if turn is None else _whole_turns(turn.start_heading + turn.angle - first)
                )
            else:
                start = turn.start_heading if turn is not None else first
                turn_shift = _whole_turns(heading - start)
                end = start + (turn.angle if turn is not None else 0.0)
                line_shift = turn_shift + _whole_turns(end - first)
            self._turn_shifts.append(turn_shift)
            self._line_shifts.append(line_shift)
            heading = piece.sample(piece.duration).heading + line_shift

    @property
    def duration(self) -> float:
        """Time [s] to drive every piece, the turns at the corners included."""
        return self._starts[-1] + self._pieces[-1].duration

    @property
    def pieces(self) -> tuple[Reference, ...]:
        return tuple(self._pieces)

    @property
    def profile(self) -> SpeedProfile:
        """The first piece's speed profile; every piece has the same cruise speed."""
        return self._pieces[0].profile

    @property
    def polyline(self) -> tuple[np.ndarray, np.ndarray]:
        """Every piece's DDA points (shape (n + 1, 2)) [m] in order and the arc length [m]
        at each, as the samples count it (a gap between two pieces adds none)."""
        points = np.concatenate([piece.path.points for piece in self._pieces])
        arc = np.concatenate(
            [piece.path.arc_length + offset for piece, offset in
             zip(self._pieces, self._arc_offsets, strict=True)]
        )  # fmt: skip
        return points, arc

    def time_at(self, arc_length: float) -> float:
        """The last time [s] at which the reference has gone no further than `arc_length`
        [m]; infinite at and beyond the goal. At a corner, that is after its turn."""
        k = max(bisect.bisect_right(self._arc_offsets, arc_length) - 1, 0)
        local = self._pieces[k].time_at(arc_length - self._arc_offsets[k])
        if math.isinf(local) and k + 1 < len(self._pieces):
            return self._starts[k + 1] + self._pieces[k + 1].time_at(0.0)
        return self._starts[k] + local

    def sample(self, t: float) -> ReferenceSample:
        """The reference at time `t` [s] from the start of the run."""
        k = max(bisect.bisect_right(self._starts, t) - 1, 0)
        piece = self._pieces[k]
        local = t - self._starts[k]
        sample = piece.sample(local)
        turn = piece.profile.turn
        shift = self._turn_shifts[k] if turn is not None and local < turn.duration else (
            self._line_shifts[k]
        )  # fmt: skip
        return ReferenceSample(
            sample.x,
            sample.y,
            sample.heading + shift,
            sample.arc_length + self._arc_offsets[k],
            sample.finished and k == len(self._pieces) - 1,
        )


def _whole_turns(angle: float) -> float:
    """`angle` [rad] rounded to the nearest multiple of 2*pi."""
    return 2.0 * math.pi * round(angle / (2.0 * math.pi))
