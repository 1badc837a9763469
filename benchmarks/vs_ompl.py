"""`exact` against OMPL's planners at equal time budgets, on dense random worlds and on BARN.

For each world (seeded overlapping worlds from ``_worlds``, and the BARN challenge's Gazebo
worlds read from ``--barn``), `exact` plans once without a limit: its path is the optimum.
Then each ``ompl:*`` method plans with each budget as its ``time_limit`` and the same seed.
A row per world set, budget and method gives:

- ``success``: worlds where the method found a path, over the worlds `exact` solved (a
  world without any path is left out); for `exact`, those where it finished within the
  budget;
- ``excess``: the path's length over the optimum, min / median / max over its successes
  [%]; OMPL's raw polylines, unless ``--fillet`` rounds their corners off;
- ``plan time``: median wall time of ``planner.plan`` [ms], set-up included; `exact`'s is
  the fastest of ``--repeats`` plans of each world.

Every path is checked with ``planner.check_trajectory`` (corners allowed for OMPL); a path
that fails is counted as a failure and listed under "Checks". Progress goes to stderr, the
table to stdout.

Examples
--------
    python benchmarks/vs_ompl.py
    python benchmarks/vs_ompl.py --budgets 0.02 1 --dense 0 --barn-worlds 49 220 230 249
    python benchmarks/vs_ompl.py --methods ompl:BITstar ompl:RRTstar --fillet
"""

from __future__ import annotations

import argparse
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

from _worlds import World, barn_world, overlapping_world  # also makes planner importable

import planner

OMPL_METHODS = tuple(m for m in planner.methods() if m.startswith("ompl:"))


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True, slots=True)
class Outcome:
    """One method on one world at one budget."""

    found: bool
    length: float
    plan_time: float


def plan_once(world: World, method: str, options: dict) -> tuple[Outcome, list[str]]:
    problem = world.problem()
    result = planner.plan(problem, method, **options)
    if not result.found:
        return Outcome(False, float("nan"), result.plan_time), []
    corners = planner.registry.method_info(method).corners == "stop-and-turn"
    problems = planner.check_trajectory(problem, result.trajectory, 1e-9, allow_corners=corners)
    return Outcome(not problems, result.length, result.plan_time), problems


def worlds_of(args: argparse.Namespace) -> dict[str, list[World]]:
    sets: dict[str, list[World]] = {}
    if args.dense:
        sets[f"dense {args.disks} disks"] = [
            overlapping_world(args.disks, seed, inflation=args.inflation)
            for seed in range(args.seed, args.seed + args.dense)
        ]
    if args.barn is None:
        log("no --barn folder given: BARN worlds left out")
    elif args.barn_worlds:
        sets["BARN"] = [
            barn_world(args.barn / f"world_{n}.world", inflation=args.inflation)
            for n in args.barn_worlds
        ]
    return sets


def _percent(values: list[float]) -> str:
    if not values:
        return "-"
    low, middle, high = min(values), statistics.median(values), max(values)
    return f"{low:.1f} / {middle:.1f} / {high:.1f}"


def _row(name, budget, method, successes, solvable, excess, times) -> None:
    median = f"{statistics.median(times):.1f}" if times else "-"
    print(
        f"| {name} | {budget:g} | {method} | {successes}/{solvable} | {_percent(excess)} | "
        f"{median} |",
        flush=True,
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="\n".join(__doc__.split("\n\n")[1:]),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--budgets", nargs="+", type=float, default=[0.01, 0.1, 1.0], metavar="S",
        help="time limits [s] (default: 0.01 0.1 1)",
    )  # fmt: skip
    parser.add_argument("--methods", nargs="+", default=list(OMPL_METHODS), metavar="M",
                        help="OMPL methods (default: all five)")  # fmt: skip
    parser.add_argument("--dense", type=int, default=6, metavar="N",
                        help="seeded overlapping worlds (default: 6)")  # fmt: skip
    parser.add_argument("--disks", type=int, default=60, help="disks per dense world (60)")
    parser.add_argument("--seed", type=int, default=1, help="first world seed and OMPL's seed")
    parser.add_argument("--barn", type=Path, metavar="DIR",
                        help="folder of the BARN challenge's world_N.world files")  # fmt: skip
    parser.add_argument("--barn-worlds", nargs="*", type=int, default=[49, 220, 230, 249],
                        metavar="N", help="BARN worlds (default: 49 220 230 249)")  # fmt: skip
    parser.add_argument("--inflation", type=float, default=0.2,
                        help="robot radius plus clearance [m] (default: 0.2)")  # fmt: skip
    parser.add_argument("--fillet", action="store_true", help="fillet OMPL's corners")
    parser.add_argument("--repeats", type=int, default=3,
                        help="exact plans per world; the fastest is timed (3)")  # fmt: skip
    args = parser.parse_args(argv)

    sets = worlds_of(args)
    checks: list[str] = []
    print("| worlds | budget [s] | method | success | excess min / median / max [%] | "
          "plan time [ms] |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- |")
    for name, worlds in sets.items():
        optimum: dict[int, Outcome] = {}
        for index, world in enumerate(worlds):
            log(f"{name} #{index}: exact")
            optimum[index], found = plan_once(world, "exact", {})
            checks += [f"{name} #{index} exact: {p}" for p in found]
            fastest = min(plan_once(world, "exact", {})[0].plan_time for _ in range(args.repeats))
            optimum[index] = Outcome(optimum[index].found, optimum[index].length, fastest)
        solvable = [i for i, o in optimum.items() if o.found]
        for budget in args.budgets:
            on_time = [i for i in solvable if optimum[i].plan_time <= budget]
            times = [optimum[i].plan_time * 1e3 for i in solvable]
            _row(name, budget, "exact", len(on_time), len(solvable), [0.0] * len(on_time), times)
            for method in args.methods:
                excess, times = [], []
                successes = 0
                for i in solvable:
                    log(f"{name} #{i}: {method} at {budget:g} s")
                    options = {"time_limit": budget, "seed": args.seed, "fillet": args.fillet}
                    outcome, found = plan_once(worlds[i], method, options)
                    checks += [f"{name} #{i} {method} {budget:g} s: {p}" for p in found]
                    times.append(outcome.plan_time * 1e3)
                    if outcome.found:
                        successes += 1
                        excess.append(100.0 * (outcome.length / optimum[i].length - 1.0))
                _row(name, budget, method, successes, len(solvable), excess, times)
    print()
    print("Checks: " + ("every path is clear and starts and ends right" if not checks else ""))
    for line in checks:
        print(f"- {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
