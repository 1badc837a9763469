"""Steps per second of the full run loop against bare ``stepSimulation``, by obstacle count.

The scene is a straight 8 m drive down a corridor lined with cylinders that the robot never
touches. "bare" steps the same world with the wheels set once; "loop" is `sim.run`'s loop
(pose readout, reference, tracking law, wheel command, step, contact check).

Usage::

    python benchmarks/sim_throughput.py [--repeat 3] [--counts 0 50 500]
"""

from __future__ import annotations

import argparse
import math
import time

import networkx as nx

from planner import Line, Plan, PlanStatus, SearchTree, Trajectory
from sim.core.robot import load_robot_geometry
from sim.core.runner import run
from sim.core.scenario import parse_scenario
from sim.core.world import World

CORRIDOR_LENGTH = 8.0  # [m]
CORRIDOR_HALF_WIDTH = 0.6  # [m], from the path to the nearest cylinder axis
SPACING = 0.5  # [m] between cylinder axes
RADIUS = 0.15  # [m]
SPEED = 0.8  # [m/s]


def corridor_obstacles(count: int) -> list[dict]:
    """`count` cylinders in rows on both sides of the corridor along y = 0."""
    per_row = math.ceil(CORRIDOR_LENGTH / SPACING) + 1
    obstacles = []
    row = 0
    while len(obstacles) < count:
        side = 1 if row % 2 == 0 else -1
        offset = side * (CORRIDOR_HALF_WIDTH + (row // 2) * SPACING)
        for k in range(per_row):
            if len(obstacles) == count:
                break
            obstacles.append({"center": [k * SPACING, offset], "radius": RADIUS})
        row += 1
    return obstacles


def scenario_with(count: int):
    data = {
        "name": f"corridor-{count}",
        "robot": {"start": [0.0, 0.0], "heading": 0.0, "speed": SPEED, "accel": 1.0},
        "goal": {"position": [CORRIDOR_LENGTH, 0.0], "tolerance": 0.05},
        "planner": {"method": "exact", "clearance": 0.03},
        "obstacles": corridor_obstacles(count),
        "sim": {"timestep": 1.0 / 240.0, "max_time": 60.0},
    }
    return parse_scenario(data, f"corridor-{count}.toml")


def straight_plan(scenario) -> Plan:
    problem = scenario.problem(scenario.robot_radius())
    trajectory = Trajectory([Line(scenario.robot.start, scenario.goal.position)])
    return Plan("straight", PlanStatus.FOUND, problem, trajectory, SearchTree(nx.DiGraph(), 1), 0.0)


def bare_rate(scenario, steps: int) -> float:
    """Steps per second of `stepSimulation` alone on the scenario's world and robot."""
    geometry = load_robot_geometry(scenario.robot.urdf)
    wheel = SPEED / geometry.wheel_radius
    with World(scenario.sim.timestep, scenario.obstacles) as world:
        world.add_robot(geometry, scenario.robot.start, scenario.robot.heading)
        world.set_wheel_speeds(wheel, wheel)
        step = world.step
        started = time.perf_counter()
        for _ in range(steps):
            step()
        return steps / (time.perf_counter() - started)


def loop_rate(scenario) -> tuple[float, int]:
    """Steps per second of the run loop, and the steps it took."""
    result = run(scenario, plan=straight_plan(scenario))
    if result.status != "arrived":
        raise RuntimeError(f"benchmark run did not arrive: {result.status}")
    return result.steps / result.wall_time, result.steps


def table(best: dict[int, list[float]]) -> str:
    """The rows ``obstacles, bare, loop`` with the ratios the targets are stated in: loop
    against bare, and each against its own rate without obstacles."""
    base_bare, base_loop = best.get(0, (math.nan, math.nan))
    lines = [
        f"{'obstacles':>9}  {'bare':>7}  {'loop':>7}  {'loop/bare':>9}  {'bare/bare(0)':>12}  "
        f"{'loop/loop(0)':>12}"
    ]
    for count, (bare, loop) in best.items():
        lines.append(
            f"{count:9d}  {bare:7.0f}  {loop:7.0f}  {loop / bare:9.0%}  "
            f"{bare / base_bare:12.0%}  {loop / base_loop:12.0%}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--counts", type=int, nargs="+", default=[0, 50, 500])
    args = parser.parse_args(argv)
    scenarios = {count: scenario_with(count) for count in args.counts}
    best = {count: [0.0, 0.0] for count in args.counts}
    steps = 0
    # Interleaved, best of `repeat`: other load on the machine only ever slows a run down.
    for _ in range(args.repeat):
        for count, scenario in scenarios.items():
            loop, steps = loop_rate(scenario)
            bare = bare_rate(scenario, steps)
            best[count][0] = max(best[count][0], bare)
            best[count][1] = max(best[count][1], loop)
    print(f"PyBullet steps per second, best of {args.repeat} interleaved runs of {steps} steps")
    print(table(best))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
