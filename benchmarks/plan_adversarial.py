"""Planning time of every method on worlds built to defeat a planner's indexing.

``copies``
    ``--copies`` identical disks at one place: merged into one, the way is around it.
``giant``
    One disk of radius 50 m at the origin among ``--small`` disks of radius 0.01 m drawn
    uniformly in the square of side 120 m around it (those that would touch it dropped);
    the way goes from one side of the giant disk to the other. The straight line to the
    goal crosses the giant disk, so a search guided by it visits every small disk.
``small``
    The same small disks without the giant one: the baseline the giant case is compared to.

Each world is planned once per method with ``--time-limit``; the table gives the planning
time, whether a path was found (or why the search was cut) and its length, and checks that
``exact`` is never longer than another method. Progress goes to stderr.

Examples
--------
    python benchmarks/plan_adversarial.py
    python benchmarks/plan_adversarial.py --small 2000 5000 --copies 2000 --time-limit 60
"""

from __future__ import annotations

import argparse
import math
import sys

import _worlds  # noqa: F401  (makes planner importable from a checkout)
import numpy as np

from planner import METHODS, Disk, Problem, plan

GIANT_RADIUS = 50.0
SMALL_RADIUS = 0.01
SIDE = 120.0
#: Relative tolerance of the length comparison with exact.
LENGTH_RTOL = 1e-7


def copies_world(count: int) -> tuple[str, Problem]:
    disks = tuple(Disk((0.0, 0.0), 1.0) for _ in range(count))
    return f"copies {count}", Problem((-3.0, 0.0), (3.0, 0.0), disks)


def small_disks(count: int, seed: int) -> tuple[Disk, ...]:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-SIDE / 2, SIDE / 2, size=(count, 2))
    far = np.hypot(points[:, 0], points[:, 1]) > GIANT_RADIUS + 2 * SMALL_RADIUS
    return tuple(Disk((float(x), float(y)), SMALL_RADIUS) for x, y in points[far])


def giant_worlds(count: int, seed: int) -> list[tuple[str, Problem]]:
    small = small_disks(count, seed)
    start, goal = (-58.0, 0.5), (58.0, 0.3)
    giant = Disk((0.0, 0.0), GIANT_RADIUS)
    return [
        (f"giant + {len(small)} small", Problem(start, goal, (giant, *small))),
        (f"{len(small)} small", Problem(start, goal, small)),
    ]


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__[__doc__.index("``copies``") :],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--copies", type=int, default=2000, help="identical disks")
    parser.add_argument(
        "--small", type=int, nargs="+", default=[2000, 5000], help="small disks drawn"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the small disks")
    parser.add_argument("--time-limit", type=float, default=60.0, help="time_limit [s]")
    parser.add_argument(
        "--methods", nargs="+", choices=METHODS, default=list(METHODS), help="methods"
    )
    args = parser.parse_args(argv)
    if args.copies < 1 or min(args.small) < 1:
        parser.error("--copies and --small must be >= 1")
    if args.time_limit <= 0:
        parser.error("--time-limit must be > 0")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    worlds = [copies_world(args.copies)]
    for count in args.small:
        worlds += giant_worlds(count, args.seed)
    print(f"Planning time on adversarial worlds; time_limit {args.time_limit:g} s")
    header = f"{'world':24s} {'method':18s} {'ms':>10s}  {'result':30s} {'length':>12s}"
    print(header)
    print("-" * len(header))
    failures = 0
    for name, problem in worlds:
        lengths = {}
        for method in args.methods:
            print(f"[{name}] {method} ...", file=sys.stderr, flush=True)
            result = plan(problem, method, time_limit=args.time_limit)
            lengths[method] = result.length
            outcome = "found" if result.found else (result.tree.cut or "no path")
            print(
                f"{name:24s} {method:18s} {1e3 * result.plan_time:10.1f}  {outcome:30s} "
                f"{result.length:12.6f}",
                flush=True,
            )
        best = lengths.get("exact", math.inf)
        if any(best > length * (1 + LENGTH_RTOL) for length in lengths.values()):
            print(f"CHECK FAILED: exact is longer than another method on {name}")
            failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
