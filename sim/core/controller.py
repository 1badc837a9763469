"""Speed profile, DDA reference and path-tracking law that turn a `Trajectory` into wheel speeds.

The reference walks the DDA points of the trajectory (paper §II) at the profile's speed; the
controller feeds its increments forward as wheel speeds and corrects what the physics adds
(slip, caster drag) with Kanayama's tracking law.
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass

import numpy as np

from planner.dda import DDAPath, dda
from planner.geometry import wrap_angle
from planner.trajectory import G1_HEADING_TOL, G1_POSITION_TOL, Trajectory
from sim.core.robot import RobotGeometry

__all__ = [
    "HEADING_TOLERANCE",
    "WHEEL_SPEED_HEADROOM",
    "Gains",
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

#: Fraction of the wheel speed limit the speed profile may use; the rest is left to the
#: feedback, which could not correct a robot already driving its wheels at their limit.
WHEEL_SPEED_HEADROOM = 0.9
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
    speed_limit : ndarray, shape (n,)
        The speed [m/s] each increment may not exceed: the cruise speed, or less on an arc
        where the outer wheel would pass its limit.
    turn : TurnProfile or None
        The in-place turn that comes first, when the start heading is not the path's.
    requested_speed : float
        The cruise speed [m/s] asked for.
    cruise_speed : float
        The cruise speed [m/s] driven on a line: the requested one, or less where the wheels
        (with their headroom) cannot turn fast enough.
    """

    arc_length: np.ndarray
    speed: np.ndarray
    time: np.ndarray
    speed_limit: np.ndarray
    turn: TurnProfile | None
    requested_speed: float = math.nan
    cruise_speed: float = math.nan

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
) -> SpeedProfile:
    """The fastest speed profile along `path` within the cruise speed, acceleration and wheel
    limits.

    On an increment of curvature κ the yaw rate is ω = v·κ and the outer wheel turns at
    ``(v + |ω|·track/2) / r_wheel``; that must stay within ``headroom`` times the wheel
    limit. A forward pass limits acceleration from rest, a backward pass braking, so the
    robot slows before a tight arc and stops at the goal.

    Parameters
    ----------
    trajectory : Trajectory
        The planned path; it gives each increment's curvature.
    path : DDAPath
        Its DDA points, as `planner.dda.dda` returns them.
    geometry : RobotGeometry
        Wheel radius, track and wheel speed limit.
    speed : float
        Cruise speed [m/s].
    accel : float
        Acceleration limit [m/s²], for speeding up and for braking.
    start_heading : float, optional
        The robot's heading [rad] at the start. If it differs from the path's, an in-place
        turn comes first: each wheel rim speeds up and slows down as the robot would on a
        line, at the same `speed` and `accel` limits.
    headroom : float
        Fraction of the wheel speed limit the profile may use.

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
    if not 0 < headroom <= 1:
        raise ValueError(f"headroom: must be in (0, 1], got {headroom}")
    rim_limit = headroom * geometry.max_wheel_rim_speed
    curvature = np.array([seg.curvature for seg in trajectory.segments])[path.segment_index]
    limit = np.minimum(speed, rim_limit / (1.0 + np.abs(curvature) * 0.5 * geometry.track_width))
    steps = path.step_lengths
    # A point may not exceed the limit of either increment it joins.
    point_limit = np.minimum(np.append(limit, limit[-1]), np.insert(limit, 0, limit[0]))
    point_limit[0] = point_limit[-1] = 0.0

    v_list = point_limit.tolist()
    gain = (2.0 * accel * steps).tolist()  # most v² can change over each increment
    count = len(gain)
    for i in range(count):
        v_list[i + 1] = min(v_list[i + 1], math.sqrt(v_list[i] ** 2 + gain[i]))
    for i in range(count - 1, -1, -1):
        v_list[i] = min(v_list[i], math.sqrt(v_list[i + 1] ** 2 + gain[i]))
    v = np.asarray(v_list)

    turn = None
    if start_heading is not None:
        first = path.headings[0] if count else 0.0
        angle = float(wrap_angle(float(first) - start_heading))
        if abs(angle) > HEADING_TOLERANCE:
            half_track = 0.5 * geometry.track_width
            rim_speed = min(speed, rim_limit)
            duration = _trapezoid_time(abs(angle) * half_track, rim_speed, accel)
            turn = TurnProfile(
                start_heading=float(start_heading),
                angle=angle,
                rate=rim_speed / half_track,
                accel=accel / half_track,
                duration=duration,
            )
    pair = v[:-1] + v[1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(steps > 0, 2.0 * steps / np.where(pair > 0, pair, 1.0), 0.0)
    start = turn.duration if turn is not None else 0.0
    time = start + np.concatenate([[0.0], np.cumsum(dt)])
    return SpeedProfile(
        arc_length=path.arc_length, speed=v, time=time, speed_limit=limit, turn=turn,
        requested_speed=float(speed), cruise_speed=float(min(speed, rim_limit)),
    )  # fmt: skip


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

    @property
    def duration(self) -> float:
        """Time [s] the reference takes to reach the goal (the ideal time)."""
        return self._time[-1]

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
    """

    along: float = 8.0
    lateral: float = 150.0
    heading: float = 25.0
    heading_rate: float = 8.0


class TrackingController:
    """From the reference and the robot's pose to wheel speeds.

    Feed-forward: the reference's speed ``v`` over the next control step (its advance along
    the DDA increments) and its yaw rate ``ω`` (the change of increment heading over that
    step). Feedback, with the pose error ``(e_x, e_y, e_θ)`` in the robot frame::

        v_cmd = v cos e_θ + k_along e_x
        ω_cmd = ω + v (k_lateral e_y + k_heading sin e_θ) + k_heading_rate sin e_θ

    and each wheel is asked for ``(v_cmd ∓ ω_cmd·track/2) / r_wheel``, both scaled down
    together when one would pass the wheel limit, which keeps the commanded curvature. These
    are what the motors are asked for; what they deliver is up to their torque-speed lines
    and the physics.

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
    """

    __slots__ = (
        "_cache",
        "_gains",
        "_half_track",
        "_limit",
        "_radius",
        "control_period",
        "reference",
    )

    def __init__(
        self,
        reference: Reference | StopAndTurnReference,
        geometry: RobotGeometry,
        control_period: float,
        gains: Gains | None = None,
    ) -> None:
        if not (math.isfinite(control_period) and control_period > 0):
            raise ValueError(f"control_period: must be finite and > 0, got {control_period}")
        self.reference = reference
        self.control_period = float(control_period)
        gains = gains or Gains()
        self._gains = (gains.along, gains.lateral, gains.heading, gains.heading_rate)
        self._half_track = 0.5 * geometry.track_width
        self._radius = geometry.wheel_radius
        self._limit = geometry.max_wheel_speed
        self._cache: tuple[float, ReferenceSample] | None = None

    def target(self, t: float) -> ReferenceSample:
        """The reference sample the controller steers towards at `t` [s]."""
        cache = self._cache
        # The sample one period ahead of the previous call is this call's: reuse it.
        if cache is not None and abs(cache[0] - t) < 1e-9:
            return cache[1]
        return self.reference.sample(t)

    def wheel_speeds(self, t: float, x: float, y: float, heading: float) -> tuple[float, float]:
        """Left and right wheel speeds [rad/s] for the robot at (x, y) [m], `heading` [rad],
        at time `t` [s]."""
        now = self.target(t)
        later_t = t + self.control_period
        later = self.reference.sample(later_t)
        self._cache = (later_t, later)
        period = self.control_period
        v_ref = (later.arc_length - now.arc_length) / period
        w_ref = (later.heading - now.heading) / period

        k_along, k_lateral, k_heading, k_rate = self._gains
        cos_h = math.cos(heading)
        sin_h = math.sin(heading)
        dx = now.x - x
        dy = now.y - y
        e_x = cos_h * dx + sin_h * dy
        e_y = -sin_h * dx + cos_h * dy
        e_h = wrap_angle(now.heading - heading)
        sin_e = math.sin(e_h)
        v = v_ref * math.cos(e_h) + k_along * e_x
        w = w_ref + v_ref * (k_lateral * e_y + k_heading * sin_e) + k_rate * sin_e

        half = w * self._half_track
        left = (v - half) / self._radius
        right = (v + half) / self._radius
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
) -> Reference | StopAndTurnReference:
    """The DDA reference of `trajectory` at `resolution` [m] with its speed profile.

    See `speed_profile` for `speed` [m/s], `accel` [m/s²] and `start_heading` [rad]. With
    `stop_and_turn`, a trajectory with corners is split at them into G1 pieces, each driven
    from rest to rest, with an in-place turn at every corner (`StopAndTurnReference`).
    """
    pieces = g1_pieces(trajectory) if stop_and_turn else [trajectory]
    references: list[Reference] = []
    for piece in pieces:
        path = dda(piece, resolution)
        profile = speed_profile(piece, path, geometry, speed, accel, start_heading=start_heading)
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
