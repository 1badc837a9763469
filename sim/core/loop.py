"""The run loop and its seams: physics step, observation, navigator, wheel command.

A run is one loop. Each turn reads the robot's state from the physics and whatever sensors
are due into an `Observation`, lets the `Navigator` turn it into a `WheelCommand` (at the
navigator's own rate), applies the command and steps the physics. `RunObserver`\\ s watch
every turn (contacts, goal settle, the trace, a video) and any of them may end the run;
nothing runs a second simulation to watch it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from sim.core.controller import ReferenceSample
    from sim.core.world import World

__all__ = [
    "Ending",
    "LoopOutcome",
    "Navigator",
    "Observation",
    "RobotState",
    "RunObserver",
    "Sensor",
    "SensorReading",
    "StopReason",
    "WheelCommand",
    "read_state",
    "run_loop",
]


@dataclass(frozen=True, slots=True)
class RobotState:
    """The robot as the physics gives it at one instant.

    Attributes
    ----------
    x, y : float
        Position [m] of the base origin (the wheel axle's midpoint).
    heading : float
        Heading [rad], counter-clockwise from +x.
    vx, vy : float
        Velocity [m/s] of the base origin in the world frame.
    yaw_rate : float
        Yaw rate [rad/s].
    wheel_angles : tuple of float
        Left and right wheel joint angles [rad].
    wheel_speeds : tuple of float
        Left and right wheel joint speeds [rad/s].
    """

    x: float
    y: float
    heading: float
    vx: float
    vy: float
    yaw_rate: float
    wheel_angles: tuple[float, float]
    wheel_speeds: tuple[float, float]

    @property
    def position(self) -> tuple[float, float]:
        """(x, y) [m]."""
        return (self.x, self.y)

    @property
    def speed(self) -> float:
        """Ground speed [m/s] of the base origin."""
        return math.hypot(self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class SensorReading:
    """What one sensor gave at `time` [s]: its latest `value`, held until the next one."""

    time: float
    value: Any


@dataclass(frozen=True, slots=True)
class Observation:
    """What the loop knows after a physics step: the time, the robot's state and the
    latest reading of every sensor the run declares.

    Attributes
    ----------
    time : float
        Simulated time [s].
    step : int
        Physics steps taken so far.
    state : RobotState
        The robot's state from the physics (ground truth).
    readings : mapping of str to SensorReading
        The latest reading of each sensor, by the sensor's name; empty without sensors.
    """

    time: float
    step: int
    state: RobotState
    readings: Mapping[str, SensorReading] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class WheelCommand:
    """Wheel speeds [rad/s] the motors are asked for, left and right, and the reference the
    navigator steers towards, if it has one (for the trace and the video)."""

    left: float
    right: float
    reference: ReferenceSample | None = None


class StopReason(StrEnum):
    """Why a loop ended."""

    ARRIVED = "arrived"
    CONTACT = "contact"
    #: The goal rule's own time limit (BARN's clock).
    TIME_LIMIT = "time_limit"
    STEP_LIMIT = "step_limit"


@dataclass(frozen=True, slots=True)
class Ending:
    """An observer's request to end the run, with its `reason` and the `time` [s] it names
    (the arrival time for ``arrived``)."""

    reason: StopReason
    time: float


@runtime_checkable
class Navigator(Protocol):
    """Turns observations into wheel commands.

    The loop asks for a command every `period` [s] of simulated time (every physics step
    when `period` is not longer than the step) and holds the last command in between.
    A navigator sees only the `Observation`: the robot's state and its sensors' readings.
    """

    @property
    def period(self) -> float:
        """Time [s] between two commands."""
        ...

    def command(self, observation: Observation) -> WheelCommand:
        """The wheel command for `observation`."""
        ...


@runtime_checkable
class Sensor(Protocol):
    """A sensor the loop reads every `period` [s] into `Observation.readings[name]`."""

    @property
    def name(self) -> str: ...

    @property
    def period(self) -> float: ...

    def read(self, world: World, state: RobotState, time: float) -> Any:
        """A reading of `world` from the robot in `state` at `time` [s]."""
        ...


class RunObserver:
    """Watches a run; every hook is optional and does nothing here.

    The loop calls `start` once, `observe` with every observation (the first one, at time
    0, included) in the order the observers were given, and `before_step` with each
    observation and the command about to be applied. `observe` may return an `Ending` to
    stop the run. After the loop, the runner calls `finish` with the `RunResult`, or
    `abort` if the run raised.
    """

    def start(self, world: World, observation: Observation) -> None:
        """The run starts: the world is built and the robot stands at its start."""

    def observe(self, world: World, observation: Observation) -> Ending | None:
        """A new observation; return an `Ending` to stop the run here."""
        return None

    def before_step(self, world: World, observation: Observation, command: WheelCommand) -> None:
        """`command` is about to be applied to the robot in `observation`'s state."""

    def finish(self, result: Any) -> None:
        """The run is over; `result` is its `sim.core.runner.RunResult`."""

    def abort(self) -> None:
        """The run raised; leave no half-made output."""


def _overrides(observer: RunObserver, hook: str) -> bool:
    return getattr(type(observer), hook) is not getattr(RunObserver, hook)


def read_state(world: World) -> RobotState:
    """The robot's state in `world`, from the physics."""
    x, y, heading = world.robot_pose()
    vx, vy, yaw_rate = world.robot_velocity()
    angles, speeds = world.wheel_states()
    return RobotState(x, y, heading, vx, vy, yaw_rate, angles, speeds)


@dataclass(frozen=True, slots=True)
class LoopOutcome:
    """How a loop ended: the `Ending` (``step_limit`` if no observer stopped it), the physics
    steps taken, the wall time [s] the loop took and its last observation."""

    ending: Ending
    steps: int
    wall_time: float
    last: Observation


def run_loop(
    world: World,
    navigator: Navigator,
    *,
    max_steps: int,
    observers: Sequence[RunObserver] = (),
    sensors: Sequence[Sensor] = (),
) -> LoopOutcome:
    """Step `world` under `navigator` until an observer ends the run or `max_steps` pass.

    Parameters
    ----------
    world : World
        A world with its robot added.
    navigator : Navigator
        What commands the wheels.
    max_steps : int
        Physics steps after which the loop ends with ``step_limit``.
    observers : sequence of RunObserver
        Watchers of the run, called in this order.
    sensors : sequence of Sensor
        Sensors read at their own rates; their names must differ.

    Returns
    -------
    LoopOutcome
    """
    names = [sensor.name for sensor in sensors]
    if len(set(names)) < len(names):
        raise ValueError(f"sensors: two sensors share a name in {names}")
    timestep = world.timestep
    # A period is a number of steps: a rate the step does not divide is rounded to a step.
    command_every = max(1, round(navigator.period / timestep))
    sensor_every = [max(1, round(sensor.period / timestep)) for sensor in sensors]
    watchers = [o.observe for o in observers if _overrides(o, "observe")]
    stepping = [o.before_step for o in observers if _overrides(o, "before_step")]
    readings: dict[str, SensorReading] = {}

    def observe(steps: int) -> Observation:
        t = steps * timestep
        state = read_state(world)
        for sensor, every in zip(sensors, sensor_every, strict=True):
            if steps % every == 0:
                readings[sensor.name] = SensorReading(t, sensor.read(world, state, t))
        return Observation(t, steps, state, dict(readings) if sensors else readings)

    started = time.perf_counter()
    steps = 0
    observation = observe(0)
    for observer in observers:
        observer.start(world, observation)
    command: WheelCommand | None = None
    ending: Ending | None = None
    while True:
        for watch in watchers:
            asked = watch(world, observation)  # every watcher sees every observation
            ending = ending or asked
        if ending is not None:
            break
        if steps >= max_steps:
            ending = Ending(StopReason.STEP_LIMIT, observation.time)
            break
        if command is None or steps % command_every == 0:
            command = navigator.command(observation)
        for before in stepping:
            before(world, observation, command)
        world.set_wheel_speeds(command.left, command.right, observation.state.wheel_speeds)
        world.step()
        steps += 1
        observation = observe(steps)
    return LoopOutcome(ending, steps, time.perf_counter() - started, observation)
