"""One run of the run loop, advanced one command at a time by its caller.

`sim.core.loop.run_loop` asks its navigator for each command; an agent instead hands the
command in, through `Episode.advance`. Everything else is the run loop's own: the world and
its robot (`sim.core.world.World`), the state read from the physics (`read_state`), the
scenario's sensors at their rates, and the run's observers as `sim.core.runner.drive` sets
them up (`TraceRecorder`, `ContactWatch`, and `GoalWatch` or `BarnWatch`), each called
where the loop calls it. A run of an episode under a navigator's commands is the run
`drive` makes with that navigator, step for step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

from sim.core.loop import (
    Ending,
    LoopOutcome,
    Observation,
    RunObserver,
    SensorReading,
    StopReason,
    WheelCommand,
    read_state,
)
from sim.core.observers import BarnWatch, ContactWatch, GoalSettle, GoalWatch, TraceRecorder
from sim.core.runner import BARN_START_ALLOWANCE, Drive
from sim.core.sensors import lidar_for
from sim.core.world import World

if TYPE_CHECKING:
    from sim.core.scenario import Scenario

__all__ = ["Episode"]


class Episode:
    """The world of `scenario` with its robot at the start, and the run loop's observers on it.

    Parameters
    ----------
    scenario : Scenario
        The world, robot, goal rule and sensors.
    max_time : float
        Simulated time [s] after which the run ends with ``step_limit`` (under BARN's rule,
        its clock's limit, with `BARN_START_ALLOWANCE` more for the loop, as `drive` has it).
    stop_on_contact : bool
        End the run at the first contact (ignored under BARN's rule, which judges contacts
        at its polls, as `drive` does).
    observers : sequence of RunObserver
        More watchers of the run, after the run's own.

    Attributes
    ----------
    world : World
        The world; it owns one PyBullet client, released by `close`.
    observation : Observation
        The latest observation.
    ending : Ending or None
        Why the run ended, once it has.
    contacts : ContactWatch
        The contact episodes so far.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        max_time: float,
        stop_on_contact: bool = True,
        observers: Sequence[RunObserver] = (),
    ) -> None:
        lidar = lidar_for(scenario)
        self._sensors = () if lidar is None else (lidar,)
        timestep = float(scenario.sim.timestep)
        goal = scenario.goal
        self._trace = TraceRecorder()
        barn = goal.rule == "barn"
        self.contacts = ContactWatch(timestep, stop_on_contact and not barn)
        self.judge: GoalWatch | BarnWatch
        if barn:
            self.judge = BarnWatch(
                scenario.robot.start, goal.position, self.contacts.episodes,
                radius=goal.tolerance, time_limit=max_time,
            )  # fmt: skip
            max_time += BARN_START_ALLOWANCE
        else:
            self.judge = GoalWatch(GoalSettle(
                goal.position, goal.tolerance,
                speed=goal.settle_speed, yaw_rate=goal.settle_yaw_rate, hold=goal.settle_time,
            ))  # fmt: skip
        self.max_steps = math.ceil(max_time / timestep - 1e-9)
        self._geometry = scenario.robot.geometry
        self.world = World(timestep, scenario.obstacles, bounds=scenario.field.bounds)
        try:
            self.world.add_robot(self._geometry, scenario.robot.start, scenario.robot.heading)
            every = (self._trace, self.contacts, self.judge, *observers)
            self._watchers = [o.observe for o in every if _overrides(o, "observe")]
            self._stepping = [o.before_step for o in every if _overrides(o, "before_step")]
            self._sensor_every = [max(1, round(s.period / timestep)) for s in self._sensors]
            self._readings: dict[str, SensorReading] = {}
            self.steps = 0
            self.wall_time = 0.0
            self.ending: Ending | None = None
            started = time.perf_counter()
            self.observation = self._observe()
            for observer in every:
                observer.start(self.world, self.observation)
            self._watch()
            self.wall_time += time.perf_counter() - started
        except BaseException:
            self.world.close()
            raise

    @property
    def timestep(self) -> float:
        """The physics time step [s]."""
        return self.world.timestep

    @property
    def done(self) -> bool:
        """Whether the run has ended: an observer ended it or the step limit was reached."""
        return self.ending is not None

    def _observe(self) -> Observation:
        steps = self.steps
        t = steps * self.world.timestep
        state = read_state(self.world)
        readings = self._readings
        for sensor, every in zip(self._sensors, self._sensor_every, strict=True):
            if steps % every == 0:
                readings[sensor.name] = SensorReading(t, sensor.read(self.world, state, t))
        return Observation(t, steps, state, dict(readings))

    def _watch(self) -> None:
        for watch in self._watchers:  # every watcher sees every observation
            asked = watch(self.world, self.observation)
            self.ending = self.ending or asked
        if self.ending is None and self.steps >= self.max_steps:
            self.ending = Ending(StopReason.STEP_LIMIT, self.observation.time)

    def advance(self, command: WheelCommand, steps: int) -> Observation:
        """Apply `command` for `steps` physics steps, or until the run ends.

        Raises
        ------
        RuntimeError
            If the run has already ended.
        """
        if self.ending is not None:
            raise RuntimeError("the run has ended")
        started = time.perf_counter()
        world = self.world
        for _ in range(steps):
            observation = self.observation
            for before in self._stepping:
                before(world, observation, command)
            world.set_wheel_speeds(command.left, command.right, observation.state.wheel_speeds)
            world.step()
            self.steps += 1
            self.observation = self._observe()
            self._watch()
            if self.ending is not None:
                break
        self.wall_time += time.perf_counter() - started
        return self.observation

    def record(self) -> Drive:
        """What the run recorded, as `drive` returns it.

        Raises
        ------
        RuntimeError
            If the run has not ended.
        """
        if self.ending is None:
            raise RuntimeError("the run has not ended")
        recorded = self._trace.trace()
        clearance = self.world.clearances(recorded.poses[:, :2]) - self._geometry.footprint_radius
        barn = None
        if isinstance(self.judge, BarnWatch):
            barn = self.judge.outcome or self.judge.unfinished(self.observation.time)
        return Drive(
            loop=LoopOutcome(self.ending, self.steps, self.wall_time, self.observation),
            trace=recorded,
            contacts=self.contacts.episodes.episodes(),
            arrival_time=self.judge.arrival_time if isinstance(self.judge, GoalWatch) else None,
            clearance=clearance,
            barn=barn,
        )

    def close(self) -> None:
        """Release the world's PyBullet client. Idempotent."""
        self.world.close()


def _overrides(observer: RunObserver, hook: str) -> bool:
    return getattr(type(observer), hook) is not getattr(RunObserver, hook)
