"""What the navigators cost: wall-clock time per navigator cycle on BARN worlds, and the parts
of a replanning cycle (disk detection from a scan, merging into the map, planning).

For each bundled BARN world (or those of ``--source``) and navigator, one run under the
challenge's protocol: its outcome, the real-time factor, and the cycle time's mean, 99th
percentile and maximum; then, from the start pose of each world, the least time of one
disk detection of a 720-beam scan and of one ``exact`` plan on the disks it found.

Usage::

    python benchmarks/navigators.py [--navigators oracle:exact,replan:exact,dwa]
        [--source DIR --worlds 0,6] [--speed 1.0] [--repeat 10]
"""

from __future__ import annotations

import argparse
import time
from functools import partial

import planner
from sim.core.loop import RobotState
from sim.core.navigators import with_lidar
from sim.core.perception import DiskMap, detect_disks
from sim.core.runner import run
from sim.core.sensors import lidar_for
from sim.experiments.challenge import barn_jobs, select_worlds
from sim.experiments.worlds.barn import bundled_worlds, read_world_folder


def _least(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--navigators", default="oracle:exact,replan:exact,replan:tangent-graph,dwa,dwa-fast"
    )
    parser.add_argument("--source", help="a folder laid out as BARN's worlds (default: bundled)")
    parser.add_argument("--worlds", default="all", help="indices, as testbed barn takes them")
    parser.add_argument("--speed", type=float, default=1.0, help="robot.speed [m/s]")
    parser.add_argument("--repeat", type=int, default=10, help="repetitions of the part timings")
    args = parser.parse_args()
    worlds = read_world_folder(args.source) if args.source else bundled_worlds()
    indices = select_worlds(args.worlds, worlds)
    names = args.navigators.split(",")
    print(
        f"{'world':10}{'navigator':22}{'status':>10}{'sim s':>8}{'x real':>8}"
        f"{'cycle ms':>10}{'p99 ms':>9}{'max ms':>9}"
    )
    for index in indices:
        for name in names:
            (job,) = barn_jobs(worlds, [index], "exact", overrides={"robot.speed": args.speed})
            result = run(job.world.load(), navigator=name)
            mean, p99, most = (
                1e3 * v for v in (result.cycle_time_mean, result.cycle_time_p99,
                                  result.cycle_time_max)
            )  # fmt: skip
            print(
                f"{'world_' + str(index):10}{name:22}{result.status:>10}"
                f"{result.steps * float(job.world.load().sim.timestep):>8.1f}"
                f"{result.realtime_factor:>7.1f}x{mean:>10.3f}{p99:>9.2f}{most:>9.1f}"
            )
    print()
    print(f"{'world':10}{'disks seen':>11}{'detect ms':>11}{'map ms':>8}{'plan ms':>9}")
    for index in indices:
        (job,) = barn_jobs(worlds, [index], "exact")
        scenario = with_lidar(job.world.load())
        lidar = lidar_for(scenario)
        x, y = scenario.robot.start
        state = RobotState(x, y, scenario.robot.heading, 0, 0, 0, (0, 0), (0, 0))
        scan = lidar.read(None, state, 0.0)
        found = detect_disks(scan.ranges, scan.angles, scan.origin)
        detect = _least(partial(detect_disks, scan.ranges, scan.angles, scan.origin), args.repeat)
        merge = _least(partial(DiskMap().add, found, 0.0), args.repeat)
        problem = planner.Problem(
            scenario.robot.start, scenario.goal.position,
            tuple(planner.Disk((d[0], d[1]), d[2]) for d in found),
            inflation=scenario.robot_radius() + scenario.planner.clearance,
        )  # fmt: skip
        plan = _least(partial(planner.plan, problem, "exact"), max(1, args.repeat // 2))
        print(
            f"{'world_' + str(index):10}{len(found):>11}{detect * 1e3:>11.2f}{merge * 1e3:>8.2f}"
            f"{plan * 1e3:>9.1f}"
        )


if __name__ == "__main__":
    main()
