"""Planning time of every method on BARN-like worlds: walls of touching cylinders.

Two sets of worlds, each planned at every inflation of ``--inflations``:

``barn``
    The BARN challenge's own worlds (Gazebo SDF files ``world_N.world`` in ``--worlds DIR``),
    with the challenge's start (-2.25, 3.0) and goal (-2.25, 13.0).
``generated``
    Worlds made the way BARN makes them: a cellular automaton on a 30 x 30 grid of
    0.15 m cells (each cell filled with probability ``fill``, then ``smooth`` rounds in
    which a cell with at least 5 filled neighbours fills and one with at most 3 empties),
    a cylinder of radius 0.075 m in each filled cell; the start lies below the grid and the
    goal above it, and the rows next to them are cleared.

For each set, inflation and method the table gives how many worlds were planned and found,
the median and the maximum planning time, and the world of the maximum. Each world's time
is the least of ``--repeats`` plans (5 by default), as `timeit` reports, since on a shared
machine other work only ever adds time; the repeats are rounds over all the worlds, so that
a burst of other work slows one plan of a world, not all of them. As in `timeit`, garbage
is collected before each plan and not during it, so that no method pays for another's
garbage (``_timing.timed_plan``). A check column says whether ``exact`` was never longer than
another method. Progress goes to stderr.

Examples
--------
    python benchmarks/plan_barn.py --worlds path/to/barn --count 30
    python benchmarks/plan_barn.py --count 100 --inflations 0.15 0.2 --time-limit 1
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from _timing import timed_plan
from _worlds import BARN_GOAL, BARN_START, World, barn_world

from planner import METHODS, Disk, InvalidProblemError, Problem, plan
from sim.experiments.worlds.generate import CellularSpec

CELL = 0.15
GRID = 30
CYLINDER_RADIUS = 0.075
#: Relative tolerance of the length comparison with exact.
LENGTH_RTOL = 1e-7


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True, slots=True)
class NamedWorld:
    name: str
    disks: tuple[Disk, ...]
    start: tuple[float, float]
    goal: tuple[float, float]

    def problem(self, inflation: float) -> Problem:
        return Problem(self.start, self.goal, self.disks, inflation)


def barn_worlds(directory: Path) -> list[NamedWorld]:
    paths = sorted(directory.glob("world_*.world"), key=lambda p: int(p.stem.split("_")[1]))
    return [NamedWorld(p.stem, barn_world(p).disks, BARN_START, BARN_GOAL) for p in paths]


def generated_world(index: int, seed: int) -> NamedWorld:
    """World `index` of the generated set: its fill and smoothing vary with the index."""
    fill = (0.15, 0.2, 0.25, 0.3, 0.35)[index % 5]
    smooth = (0, 1, 2, 3, 4)[(index // 5) % 5]
    spec = CellularSpec(seed=seed, fill=fill, smoothing=smooth, columns=GRID, rows=GRID, cell=CELL)
    grid = spec.grid(index).copy()
    grid[:2, :] = False  # the rows next to the start and the goal
    grid[-2:, :] = False
    rows, cols = np.nonzero(grid)
    x0 = -GRID * CELL
    disks = tuple(
        Disk((x0 + CELL * (c + 0.5), CELL * (r + 0.5)), CYLINDER_RADIUS)
        for r, c in zip(rows.tolist(), cols.tolist(), strict=True)
    )
    middle = x0 + GRID * CELL / 2
    return NamedWorld(
        f"gen_{index} (fill {fill}, smooth {smooth})",
        disks,
        (middle, -0.6),
        (middle, GRID * CELL + 0.6),
    )


@dataclass
class Cell:
    """One (set, inflation, method) row: by world, the least time [s], the length, and
    whether the plan of the least time was cut."""

    times: dict[str, float] = field(default_factory=dict)
    lengths: dict[str, float] = field(default_factory=dict)
    cut: dict[str, bool] = field(default_factory=dict)

    def add(self, name: str, result) -> None:
        if result.plan_time < self.times.get(name, math.inf):
            self.times[name] = result.plan_time
            self.cut[name] = result.cut is not None
        self.lengths[name] = result.length


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__[__doc__.index("Two sets") :],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--worlds", type=Path, help="directory of BARN world_N.world files (optional)"
    )
    parser.add_argument("--count", type=int, default=30, help="generated worlds")
    parser.add_argument("--seed", type=int, default=0, help="seed of the generated worlds")
    parser.add_argument(
        "--inflations", type=float, nargs="+", default=[0.15, 0.2], help="inflations [m]"
    )
    parser.add_argument(
        "--time-limit", type=float, default=None, help="time_limit [s] passed to every method"
    )
    parser.add_argument(
        "--methods", nargs="+", choices=METHODS, default=list(METHODS), help="methods"
    )
    parser.add_argument(
        "--repeats", type=int, default=5, help="plans per world and method; the least time counts"
    )
    args = parser.parse_args(argv)
    if args.count < 0:
        parser.error("--count must be >= 0")
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    if args.worlds is not None and not args.worlds.is_dir():
        parser.error(f"--worlds {args.worlds}: not a directory")
    return args


def fmt_ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f}" if math.isfinite(seconds) else "-"


def main(argv=None) -> int:
    args = parse_args(argv)
    sets: list[tuple[str, list[NamedWorld]]] = []
    if args.worlds is not None:
        sets.append(("barn", barn_worlds(args.worlds)))
    sets.append(("generated", [generated_world(i, args.seed) for i in range(args.count)]))
    options = {} if args.time_limit is None else {"time_limit": args.time_limit}
    warm = World("warm", 0, (Disk((1, 0), 0.3),), 0.1, (0, 0), (2, 0), (0, 0, 2, 1)).problem()
    for method in args.methods:
        plan(warm, method)

    print(
        f"Planning time on BARN-like worlds (cylinders r = {CYLINDER_RADIUS} m); "
        f"time_limit {args.time_limit or 'none'}"
    )
    header = (
        f"{'worlds':<10} {'infl':>5} {'method':<18} {'planned':>7} {'found':>5} {'cut':>4}"
        f" {'median ms':>10} {'max ms':>10}  {'slowest world':<28} exact <= others"
    )
    print(header)
    print("-" * len(header))
    notes = []
    for set_name, worlds in sets:
        for inflation in args.inflations:
            cells = {m: Cell() for m in args.methods}
            problems = {}
            for world in worlds:
                try:
                    problems[world.name] = world.problem(inflation)
                except InvalidProblemError as err:
                    notes.append(f"{set_name} {world.name} inflation {inflation}: {err}")
            # The repeats run in rounds over every world, not back to back, so that a burst
            # of other work on the machine costs a world one of its plans, not all of them.
            for round_ in range(args.repeats):
                for name, problem in problems.items():
                    for method, cell in cells.items():
                        cell.add(name, timed_plan(problem, method, **options))
                log(f"  {set_name} @ {inflation}: round {round_ + 1} of {args.repeats} done")
            for name in problems:
                log(
                    f"  {set_name} {name} @ {inflation}: "
                    + ", ".join(f"{m} {fmt_ms(cells[m].times[name])} ms" for m in cells)
                )
            exact = cells.get("exact")
            for method, cell in cells.items():
                if not cell.times:
                    continue
                slowest = max(cell.times, key=cell.times.get)
                found = sum(math.isfinite(v) for v in cell.lengths.values())
                check = "-"
                if exact is not None and method != "exact":
                    shorter = [
                        name
                        for name, length in cell.lengths.items()
                        if length < exact.lengths[name] * (1 - LENGTH_RTOL)
                    ]
                    check = "yes" if not shorter else f"NO: {', '.join(shorter)}"
                median = statistics.median(cell.times.values())
                print(
                    f"{set_name:<10} {inflation:>5.2f} {method:<18} {len(cell.times):>7}"
                    f" {found:>5} {sum(cell.cut.values()):>4} {fmt_ms(median):>10}"
                    f" {fmt_ms(cell.times[slowest]):>10}  {slowest:<28} {check}",
                    flush=True,
                )
    if notes:
        print()
        print("Not planned (invalid problems):")
        for note in notes:
            print(f"  - {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
