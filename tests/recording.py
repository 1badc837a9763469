"""A run observer for tests: every observation and the command applied after it."""

from __future__ import annotations

from sim.core.loop import Observation, RunObserver, WheelCommand


class StepLog(RunObserver):
    """Records ``(observation, command)`` before every physics step, and the world's step
    count at that moment in `world_steps`."""

    def __init__(self) -> None:
        self.steps: list[tuple[Observation, WheelCommand]] = []
        self.world_steps: list[int] = []
        self.finished = None

    def before_step(self, world, observation: Observation, command: WheelCommand) -> None:
        self.steps.append((observation, command))
        self.world_steps.append(world.steps)

    def finish(self, result) -> None:
        self.finished = result
