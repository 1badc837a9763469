"""Cost of a lidar scan on BARN worlds, and the real-time factor of a run that scans.

For each bundled BARN world: the time of one 720-beam scan from the start pose by the exact
caster (angular culling), by the same geometry without culling (every beam against every
disk) and by PyBullet's ``rayTestBatch``; then the real-time factor of the Jackal's run with
the UST-10 lidar declared (50 Hz) and without it.

Usage::

    python benchmarks/lidar.py [--repeat 20]
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import numpy as np

from sim.core.loop import RobotState
from sim.core.runner import run
from sim.core.sensors import lidar_for
from sim.core.world import World
from sim.experiments.challenge import barn_jobs
from sim.experiments.worlds.barn import bundled_worlds


def _every_disk(origin, directions, centers, radii, range_max):
    """The same rays without culling: every beam against every disk, in one numpy pass."""
    u = np.stack([np.cos(directions), np.sin(directions)], axis=1)
    offset = centers - origin
    along = u @ offset.T
    inside = radii**2 - ((offset**2).sum(axis=1) - along**2)
    t = np.where((inside >= 0) & (along > 0), along - np.sqrt(np.maximum(inside, 0)), np.inf)
    ranges = t.min(axis=1)
    ranges[ranges > range_max] = np.inf
    return ranges


def _least(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=20, help="scans timed (least kept)")
    args = parser.parse_args()
    worlds = bundled_worlds()
    print(
        f"{'world':10}{'disks':>6}{'exact ms':>10}{'no cull ms':>12}{'rayTest ms':>12}"
        f"{'run x real':>12}{'no lidar':>10}"
    )
    for index in worlds:
        (job,) = barn_jobs(worlds, [index], "exact", overrides={"sensor.lidar.noise": 0.001})
        scenario = job.world.load()
        lidar = lidar_for(scenario)
        x, y = scenario.robot.start
        state = RobotState(x, y, scenario.robot.heading, 0, 0, 0, (0, 0), (0, 0))
        centers = np.array([o.center for o in scenario.obstacles])
        radii = np.array([o.radius for o in scenario.obstacles])
        directions = scenario.robot.heading + lidar.angles
        with World(scenario.sim.timestep, scenario.obstacles) as world:
            world.add_robot(scenario.robot.geometry, scenario.robot.start, scenario.robot.heading)
            exact = _least(partial(lidar.read, world, state, 0.0), args.repeat)
            plain = _least(
                partial(_every_disk, np.array([x, y]), directions, centers, radii, 30.0),
                args.repeat,
            )
            bullet = _least(
                partial(world.ray_ranges, (x, y), directions, 0.2, 30.0), max(3, args.repeat // 5)
            )
        sensing = run(scenario)
        (bare_job,) = barn_jobs(worlds, [index], "exact")
        bare = run(bare_job.world.load())
        print(
            f"{'world_' + str(index):10}{len(radii):>6}{exact * 1e3:>10.3f}{plain * 1e3:>12.3f}"
            f"{bullet * 1e3:>12.2f}{sensing.realtime_factor:>11.1f}x{bare.realtime_factor:>9.1f}x"
        )


if __name__ == "__main__":
    main()
