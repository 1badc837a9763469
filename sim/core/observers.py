"""What watches a run: contact episodes, the goal settle and the trace, as observers of the
run loop (`sim.core.loop.RunObserver`).

What they record comes from the physics: arrival from the robot's own state, contacts from
every robot-obstacle point that carries force or nearly touches.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.core.loop import Ending, Observation, RunObserver, StopReason, WheelCommand

if TYPE_CHECKING:
    from sim.core.world import ObstacleContact, World

__all__ = [
    "CONTACT_CLEAR_HOLD",
    "Contact",
    "ContactEpisodes",
    "ContactWatch",
    "GoalSettle",
    "GoalWatch",
    "Trace",
    "TraceRecorder",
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


class ContactWatch(RunObserver):
    """Gathers the robot's contacts after every physics step into `ContactEpisodes`, and ends
    the run at the first one if `stop_on_contact`.

    Parameters
    ----------
    timestep : float
        Physics time step [s].
    stop_on_contact : bool
        End the run when an episode starts.
    """

    def __init__(self, timestep: float, stop_on_contact: bool = True) -> None:
        self.episodes = ContactEpisodes(timestep)
        self._stop = stop_on_contact
        self._near: tuple[float, float] | None = None

    def before_step(self, world: World, observation: Observation, command: WheelCommand) -> None:
        state = observation.state
        self._near = (state.x, state.y)

    def observe(self, world: World, observation: Observation) -> Ending | None:
        if observation.step == 0:
            return None  # no step has been taken, so no contact computed
        # The pose before the step picks the nearby obstacles; the step moved it by far less.
        found = world.obstacle_contacts(self._near)
        if self.episodes.observe(observation.time, found) and self._stop:
            return Ending(StopReason.CONTACT, observation.time)
        return None


class GoalWatch(RunObserver):
    """Ends the run once the robot has settled at the goal (see `GoalSettle`)."""

    def __init__(self, settle: GoalSettle) -> None:
        self.settle = settle
        self.arrival_time: float | None = None

    def observe(self, world: World, observation: Observation) -> Ending | None:
        state = observation.state
        arrival = self.settle.update(
            observation.time, state.x, state.y, state.speed, state.yaw_rate
        )
        if arrival is None:
            return None
        self.arrival_time = arrival
        return Ending(StopReason.ARRIVED, arrival)


@dataclass(frozen=True, slots=True)
class Trace:
    """What a run drove: one row per observation, and one reference row per command.

    Attributes
    ----------
    poses : ndarray, shape (n + 1, 3)
        x [m], y [m], heading [rad] of every observation.
    wheel_angles : ndarray, shape (n + 1, 2)
        Left and right wheel angles [rad] of every observation.
    references : ndarray, shape (m, 4)
        x [m], y [m], heading [rad] and arc length [m] of the reference each command
        steered to, for the commands that had one (all n for a path follower).
    times : ndarray, shape (n + 1,)
        Simulated time [s] of every observation.
    velocities : ndarray, shape (n + 1, 2)
        Forward speed v [m/s] (along the heading, negative when backing) and yaw rate
        ω [rad/s] of every observation.
    wheel_speeds : ndarray, shape (n + 1, 2)
        Left and right wheel speeds [rad/s] of every observation.
    step_references : ndarray, shape (n + 1, 4)
        The reference row of the command applied after each observation, NaN where there
        was none (the last observation, which no step follows, and navigators without a
        reference).
    """

    poses: np.ndarray
    wheel_angles: np.ndarray
    references: np.ndarray
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    velocities: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    wheel_speeds: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    step_references: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))


_NO_REFERENCE = (math.nan, math.nan, math.nan, math.nan)


class TraceRecorder(RunObserver):
    """Records the time, pose, velocity and wheel state of every observation and the
    reference of every command: the run's metrics and its trace file
    (`sim.core.trace_file`) come from it.

    The rows are packed float64, `sim.core.resources.TRACE_BYTES_PER_STEP` bytes a step,
    not Python tuples, which take six times as much.
    """

    def __init__(self) -> None:
        self._times = array("d")
        self._poses = array("d")
        self._velocities = array("d")
        self._angles = array("d")
        self._wheel_speeds = array("d")
        self._references = array("d")
        self._step_references = array("d")

    def observe(self, world: World, observation: Observation) -> Ending | None:
        state = observation.state
        self._times.append(observation.time)
        self._poses.extend((state.x, state.y, state.heading))
        forward = state.vx * math.cos(state.heading) + state.vy * math.sin(state.heading)
        self._velocities.extend((forward, state.yaw_rate))
        self._angles.extend(state.wheel_angles)
        self._wheel_speeds.extend(state.wheel_speeds)
        return None

    def before_step(self, world: World, observation: Observation, command: WheelCommand) -> None:
        sample = command.reference
        if sample is not None:
            row = (sample.x, sample.y, sample.heading, sample.arc_length)
            self._references.extend(row)
        else:
            row = _NO_REFERENCE
        # One per observation that a step follows: the last observation has none.
        self._step_references.extend(row)

    def trace(self) -> Trace:
        """The rows recorded so far, as arrays (copies: the recorder may go on)."""
        observations = len(self._times)
        steps = np.array(self._step_references, dtype=float).reshape(-1, 4)
        missing = max(observations - len(steps), 0)
        return Trace(
            poses=np.array(self._poses, dtype=float).reshape(-1, 3),
            wheel_angles=np.array(self._angles, dtype=float).reshape(-1, 2),
            references=np.array(self._references, dtype=float).reshape(-1, 4),
            times=np.array(self._times, dtype=float),
            velocities=np.array(self._velocities, dtype=float).reshape(-1, 2),
            wheel_speeds=np.array(self._wheel_speeds, dtype=float).reshape(-1, 2),
            step_references=np.vstack([steps, np.full((missing, 4), np.nan)]),
        )


@dataclass(frozen=True, slots=True)
class BarnOutcome:
    """How a run ended under the BARN challenge's ``run.py``.

    Attributes
    ----------
    status : str
        ``succeeded``, ``collided`` or ``timeout``.
    clock_start : float or None
        Simulated time [s] at which the clock started (the poll that saw the robot 0.1 m
        from its start); None if it never moved that far.
    time : float or None
        Time [s] on that clock at the last poll: ``curr_time - start_time``.
    """

    status: str
    clock_start: float | None
    time: float | None


class BarnWatch(RunObserver):
    """The BARN challenge's ``run.py`` as an observer: its clock, its polls and its verdict.

    ``run.py`` reads the robot's position every 0.01 s until the robot is `start_distance`
    [m] from its start, and starts the clock there. From then it polls every `poll` [s] of
    simulated time, with the position and whether the robot touched anything since the last
    poll, and stops at the first poll that finds the robot within `radius` [m] of the goal,
    a collision, or the clock at `time_limit` [s]. A poll here is the first physics step at
    or after the time the script would read the state, so the times are those of a script
    that reads the simulation without delay.

    Parameters
    ----------
    start, goal : tuple of float
        Start and goal positions [m].
    contacts : ContactEpisodes
        The run's contact episodes, as `ContactWatch` gathers them (with the run going on
        after a contact, as the script's robot does until its next poll).
    radius : float
        Distance [m] to the goal that succeeds: 1 in ``run.py``.
    time_limit : float
        Clock time [s] at which the run times out: 100 in ``run.py``.
    """

    #: Distance [m] from the start at which the clock starts, and the polling periods [s]
    #: before and after: ``run.py``'s.
    START_DISTANCE = 0.1
    START_POLL = 0.01
    POLL = 0.1

    def __init__(
        self,
        start: tuple[float, float],
        goal: tuple[float, float],
        contacts: ContactEpisodes,
        *,
        radius: float = 1.0,
        time_limit: float = 100.0,
    ) -> None:
        self._start = (float(start[0]), float(start[1]))
        self._goal = (float(goal[0]), float(goal[1]))
        self._contacts = contacts
        self._radius = float(radius)
        self._time_limit = float(time_limit)
        self._next_poll = 0.0
        self._clock_start: float | None = None
        self._seen_contacts = 0
        self.outcome: BarnOutcome | None = None

    def observe(self, world: World, observation: Observation) -> Ending | None:
        t = observation.time
        # A poll is due once the time has reached it; the slack keeps round-off out.
        if t < self._next_poll - 1e-9:
            return None
        state = observation.state
        if self._clock_start is None:
            self._next_poll = t + self.START_POLL
            moved = math.dist(state.position, self._start)
            if moved < self.START_DISTANCE:
                return None
            self._clock_start = t
        self._next_poll = t + self.POLL
        elapsed = t - self._clock_start
        episodes = len(self._contacts.episodes())
        collided = episodes > self._seen_contacts
        self._seen_contacts = episodes
        if collided:
            status = "collided"
        elif elapsed >= self._time_limit:
            status = "timeout"
        elif math.dist(state.position, self._goal) <= self._radius:
            status = "succeeded"
        else:
            return None
        self.outcome = BarnOutcome(status, self._clock_start, elapsed)
        reason = StopReason.ARRIVED if status == "succeeded" else StopReason.CONTACT
        if status == "timeout":
            reason = StopReason.TIME_LIMIT
        return Ending(reason, t)

    def unfinished(self, time: float) -> BarnOutcome:
        """The outcome of a run that the loop's own step limit ended at `time` [s]: a
        timeout, on the clock if it had started."""
        start = self._clock_start
        return BarnOutcome("timeout", start, None if start is None else time - start)
