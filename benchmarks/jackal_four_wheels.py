"""The bundled four-wheel Jackal against its two-wheel model, over BARN worlds.

Each world is planned with `exact` on the known map and driven at 2 m/s by the bundled
`jackal` (assets/jackal.urdf: the 4x4 skid-steer, each side's two wheels driven alike) and
by `jackal_2wd.urdf` beside this script (each side's two wheels as one driven wheel at
mid-wheelbase, the same masses and motors). The four-wheel robot's wheels slide on Coulomb
friction (`sim.core.tyres`), it is driven on the rims and heading of its steady turn
(`sim.core.skid`), and its speed profile holds the scrub of its sliding wheels and the drift
of its turns (`sim.core.drive`). Per world: both arrival times and their ratio, both
largest cross-track errors and their difference; then whether every world keeps within
2 % in arrival time and 5 mm in cross-track error: whether the two-wheel model would do.

Usage::

    python benchmarks/jackal_four_wheels.py --worlds DIR [--count 20]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from barn_drive import scenario_of, world_files

from sim.core.runner import run

TWO_WHEELS = Path(__file__).with_name("jackal_2wd.urdf")
TIME_TOLERANCE = 0.02  # relative
CROSS_TRACK_TOLERANCE = 0.005  # [m]


def compare(path: Path) -> dict:
    """Both Jackals over world `path`."""
    four = scenario_of(path, "jackal")
    two = dataclasses.replace(four, robot=dataclasses.replace(four.robot, urdf=TWO_WHEELS))
    results = {"world": path.stem}
    for name, scenario in (("two", two), ("four", four)):
        result = run(scenario, "exact")
        results[name] = result
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worlds", type=Path, required=True, help="folder of BARN worlds")
    parser.add_argument("--count", type=int, default=20, help="the first COUNT worlds")
    args = parser.parse_args(argv)
    rows = [compare(path) for path in world_files(args.worlds, args.count)]
    print(
        f"{'world':12} {'2 wheels':>9} {'4 wheels':>9} {'t4/t2':>7} {'xt 2 [mm]':>9} "
        f"{'xt 4 [mm]':>9} {'Δxt [mm]':>9}  status"
    )
    within = True
    for row in rows:
        two, four = row["two"], row["four"]
        if two.arrival_time is None or four.arrival_time is None:
            within = False
            print(f"{row['world']:12} {two.status!s:>9} {four.status!s:>9}")
            continue
        ratio = four.arrival_time / two.arrival_time
        delta = four.max_cross_track_error - two.max_cross_track_error
        within &= abs(ratio - 1) <= TIME_TOLERANCE and abs(delta) <= CROSS_TRACK_TOLERANCE
        print(
            f"{row['world']:12} {two.arrival_time:9.3f} {four.arrival_time:9.3f} {ratio:7.3f} "
            f"{1000 * two.max_cross_track_error:9.1f} {1000 * four.max_cross_track_error:9.1f} "
            f"{1000 * delta:9.1f}  {four.status}"
        )
    verdict = "within" if within else "NOT within"
    print(
        f"four wheels against two: {verdict} {TIME_TOLERANCE:.0%} in arrival time and "
        f"{1000 * CROSS_TRACK_TOLERANCE:g} mm in cross-track error on every world"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
