"""Each bundled robot at its top speed over the BARN worlds: how it arrives and how it tracks.

Every world is planned with `exact` on the known map and driven by `diffbot`,
`turtlebot3_burger` and `jackal`, each asked for its top speed (the 90 % of its rims' speed
the profile may use: 0.89, 0.19 and 2.0 m/s). Per robot, the table gives the runs that
arrived and collided (and any other outcome), arrival time over the ideal time of the speed
profile (median and worst), how late the robot ran behind its profile (`max_lag_time`,
worst) and how far behind the reference it steered to (`max_lag`, worst), the p50 and p99
over the runs of each run's largest cross-track error, and the mean BARN metric (clip 8).

The worlds are a folder of scenario files imported with ``testbed import --barn`` or of
BARN ``world_N.world`` files (with their ``path_N.npy`` beside them or in ``path_files/``),
taken in the order of their number.

Usage::

    python benchmarks/barn_drive.py --worlds DIR [--count 300] [--robots jackal] [--workers 1]
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing
import re
import statistics
import time
from pathlib import Path

import numpy as np

from sim.core.drive import WHEEL_SPEED_HEADROOM
from sim.core.robot import ROBOT_MODELS, load_robot_geometry
from sim.core.runner import run
from sim.core.scenario import load_scenario, parse_scenario
from sim.experiments.worlds.barn import BarnProtocol
from sim.experiments.worlds.gazebo import world_scenario_data

ROBOTS = ("diffbot", "turtlebot3_burger", "jackal")


def top_speed(model: str) -> float:
    """The fastest cruise speed [m/s] the profile gives `model`: the rims' speed within the
    headroom."""
    return WHEEL_SPEED_HEADROOM * load_robot_geometry(ROBOT_MODELS[model]).max_wheel_rim_speed


def _number(path: Path) -> int:
    found = re.search(r"(\d+)", path.stem)
    return int(found[1]) if found else -1


def world_files(folder: Path, count: int | None) -> list[Path]:
    """The first `count` scenario files (``*.toml``) of `folder`, or else its BARN world
    files, by world number."""
    files = sorted(folder.glob("*.toml")) or sorted(folder.glob("world_*.world"))
    if not files:
        raise SystemExit(f"{folder}: no scenario files (*.toml) or BARN worlds (world_*.world)")
    files.sort(key=lambda path: (_number(path), path.name))
    return files[:count] if count is not None else files


def scenario_of(path: Path, model: str):
    """The scenario of world `path` with `model` at its top speed."""
    if path.suffix == ".toml":
        scenario = load_scenario(path)
    else:
        scenario = parse_scenario(world_scenario_data(path, barn=BarnProtocol()), str(path))
    robot = dataclasses.replace(
        scenario.robot, model=model, urdf=ROBOT_MODELS[model], speed=top_speed(model)
    )
    return dataclasses.replace(scenario, robot=robot)


def drive(job: tuple[str, str]) -> dict:
    """One run of world `job[0]` by robot `job[1]`, its numbers for the table."""
    path, model = job
    result = run(scenario_of(Path(path), model), "exact")
    return {
        "world": Path(path).stem,
        "robot": model,
        "status": str(result.status),
        "ratio": (
            result.arrival_time / result.ideal_time if result.arrival_time is not None else None
        ),
        "lag_time": result.max_lag_time,
        "lag": result.max_lag,
        "cross_track": result.max_cross_track_error,
        "metric": result.nav_metric or 0.0,
    }


def table(rows: list[dict]) -> str:
    """One line per robot, in the order of `ROBOTS`."""
    header = (
        f"{'robot':18} {'speed':>6} {'runs':>5} {'arrived':>7} {'collided':>8} {'other':>5} "
        f"{'t/ideal p50':>11} {'max':>6} {'lag max [s]':>11} {'lag max [m]':>11} "
        f"{'xt p50 [mm]':>11} {'xt p99 [mm]':>11} {'metric':>6}"
    )
    lines = [header]
    for model in ROBOTS:
        mine = [row for row in rows if row["robot"] == model]
        if not mine:
            continue
        arrived = [row for row in mine if row["status"] == "arrived"]
        collided = sum(row["status"] == "collided" for row in mine)
        ratios = [row["ratio"] for row in arrived]
        errors = np.array([row["cross_track"] for row in mine if row["cross_track"] is not None])
        lag_time = max((row["lag_time"] for row in mine if row["lag_time"] is not None), default=0)
        lag = max((row["lag"] for row in mine if row["lag"] is not None), default=0.0)
        p50, p99 = (1000 * np.percentile(errors, (50, 99))) if len(errors) else (np.nan,) * 2
        lines.append(
            f"{model:18} {top_speed(model):6.3g} {len(mine):5d} {len(arrived):7d} {collided:8d} "
            f"{len(mine) - len(arrived) - collided:5d} "
            f"{statistics.median(ratios) if ratios else np.nan:11.4f} "
            f"{max(ratios, default=np.nan):6.4f} {lag_time:11.3f} {lag:11.3f} {p50:11.1f} "
            f"{p99:11.1f} {statistics.fmean(row['metric'] for row in mine):6.3f}"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worlds", type=Path, required=True, help="folder of BARN worlds")
    parser.add_argument("--count", type=int, default=None, help="the first COUNT worlds")
    parser.add_argument("--robots", nargs="+", choices=ROBOTS, default=list(ROBOTS))
    parser.add_argument("--workers", type=int, default=1, help="processes (default: 1)")
    args = parser.parse_args(argv)
    files = world_files(args.worlds, args.count)
    jobs = [(str(path), model) for model in args.robots for path in files]
    started = time.perf_counter()
    if args.workers > 1:
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            rows = pool.map(drive, jobs, chunksize=1)
    else:
        rows = [drive(job) for job in jobs]
    elapsed = time.perf_counter() - started
    print(f"{len(files)} BARN worlds from {args.worlds}, exact on the known map, {elapsed:.0f} s")
    print(table(rows))
    for row in rows:
        if row["status"] != "arrived":
            print(f"  {row['robot']} {row['world']}: {row['status']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
