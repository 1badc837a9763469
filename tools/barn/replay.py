"""A second reading of BARN's ``run.py``: its loop replayed on a run's recorded trace.

The testbed judges a BARN run while it runs (`sim.core.observers.BarnWatch`). This script
judges the same run afterwards, from the poses of every physics step and the times of its
contacts, by replaying the challenge's loop as written: poll the position every 0.01 s until
the robot is 0.1 m from its start, start the clock there, then poll every 0.1 s until it is
within 1 m of the goal, has collided since the last poll, or the clock reaches 100 s; score
``success * t_opt / clip(t, k t_opt, 8 t_opt)``. It prints both verdicts side by side.

Usage::

    python tools/barn/replay.py [--worlds 0,49,100,220,249] [--jitter-runs 1] [--speed 2]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

START_DISTANCE = 0.1  # [m]
START_POLL = 0.01  # [s]
POLL = 0.1  # [s]
SUCCESS_RADIUS = 1.0  # [m]
TIME_LIMIT = 100.0  # [s]


@dataclass(frozen=True)
class Replayed:
    """run.py's verdict: status, clock start [s], time on the clock [s], metric."""

    status: str
    start_time: float | None
    time: float | None
    metric: float


def replay(
    times: Sequence[float],
    positions: Sequence[tuple[float, float]],
    contact_times: Sequence[float],
    start: tuple[float, float],
    goal: tuple[float, float],
    t_opt: float,
    lower_clip: float,
) -> Replayed:
    """run.py's loop over a recorded run: `positions` [m] at `times` [s] (every physics
    step), the robot's contacts starting at `contact_times` [s]."""
    times = np.asarray(times, dtype=float)
    positions = np.asarray(positions, dtype=float)

    def first_at_or_after(t: float) -> int | None:
        index = int(np.searchsorted(times, t - 1e-9))
        return index if index < len(times) else None

    # Before the clock: a poll every 0.01 s until the robot is 0.1 m from its start.
    k: int | None = 0
    while k is not None and math.dist(positions[k], start) < START_DISTANCE:
        k = first_at_or_after(times[k] + START_POLL)
    if k is None:
        return Replayed("timeout", None, None, 0.0)
    start_time = float(times[k])
    last_poll = -math.inf
    while k is not None:
        t = float(times[k])
        collided = any(last_poll < c <= t for c in contact_times) or (
            last_poll == -math.inf and any(c <= t for c in contact_times)
        )
        last_poll = t
        elapsed = t - start_time
        if collided:
            return Replayed("collided", start_time, elapsed, 0.0)
        if elapsed >= TIME_LIMIT:
            return Replayed("timeout", start_time, elapsed, 0.0)
        if math.dist(positions[k], goal) <= SUCCESS_RADIUS:
            metric = t_opt / float(np.clip(elapsed, lower_clip * t_opt, 8 * t_opt))
            return Replayed("succeeded", start_time, elapsed, metric)
        k = first_at_or_after(t + POLL)
    return Replayed("timeout", start_time, None, 0.0)


def recorded_run(scenario):
    """Run `scenario` with every observation's time and position recorded: (result, times,
    positions)."""
    from sim.core.loop import RunObserver
    from sim.core.runner import run

    class _Positions(RunObserver):
        def __init__(self) -> None:
            self.times: list[float] = []
            self.positions: list[tuple[float, float]] = []

        def observe(self, world, observation):
            self.times.append(observation.time)
            self.positions.append(observation.state.position)
            return None

    log = _Positions()
    result = run(scenario, observers=[log])
    return result, log.times, log.positions


_STATUS = {"arrived": "succeeded", "collided": "collided", "timeout": "timeout"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worlds", default="0,49,100,220,249", help="bundled worlds to run")
    parser.add_argument("--jitter-runs", type=int, default=1, help="jittered runs of world 0")
    parser.add_argument("--metric", type=int, default=2024, choices=(2024, 2022))
    parser.add_argument("--speed", type=float, default=2.0, help="robot.speed [m/s]")
    args = parser.parse_args()

    from sim.experiments.challenge import StartJitter, barn_jobs, select_worlds
    from sim.experiments.worlds.barn import BarnProtocol, bundled_worlds

    worlds = bundled_worlds()
    protocol = BarnProtocol(args.metric)
    speed = {"robot.speed": args.speed}
    chosen = select_worlds(args.worlds, worlds)
    jobs = barn_jobs(worlds, chosen, "exact", protocol=protocol, overrides=speed)
    if args.jitter_runs:
        jobs += barn_jobs(
            worlds, [0], "exact", runs=args.jitter_runs, protocol=protocol,
            jitter=StartJitter(0.05, 0.05, seed=7), overrides=speed,
        )  # fmt: skip
    header = (
        f"{'run':22}{'status':>10}{'replayed':>10}{'clock at':>10}{'replayed':>10}"
        f"{'time [s]':>10}{'replayed':>10}{'metric':>9}{'replayed':>10}"
    )
    print(header)
    print("-" * len(header))
    for job in jobs:
        scenario = job.world.load()
        result, times, positions = recorded_run(scenario)
        metric = scenario.metric
        again = replay(
            times, positions, [c.time for c in result.contacts], scenario.robot.start,
            scenario.goal.position, metric.optimal_time, metric.lower_clip,
        )  # fmt: skip

        def cell(value: float | None) -> str:
            return f"{'-' if value is None else f'{value:.4f}':>10}"

        print(
            f"{job.world.name + (' jittered' if any(job.world.jitter) else ''):22}"
            f"{_STATUS[result.status]:>10}{again.status:>10}"
            f"{cell(result.clock_start)}{cell(again.start_time)}{cell(result.arrival_time)}"
            f"{cell(again.time if again.status == 'succeeded' else None)}"
            f"{result.nav_metric:>9.4f}{again.metric:>10.4f}"
        )


if __name__ == "__main__":
    main()
