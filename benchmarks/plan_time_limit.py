"""How closely every method keeps its time limit, from small worlds to 100 000 disks.

For each size and kind of world (seeded, see ``_worlds``), each method and each limit of
``--limits``, the table gives the planning time of a plan with that limit as a ratio to the
limit (the worst of ``--repeats`` plans: a limit is a bound, so its worst case is what
counts), whether the plan was cut, and beside it the time the method takes to build the
world's field and begin its search (a plan bounded to two nodes), which a limit below it
cuts while the field is still being built. A ratio above 1.1 breaks the bound.

Progress goes to stderr, the table to stdout.

Examples
--------
    python benchmarks/plan_time_limit.py
    python benchmarks/plan_time_limit.py --sizes 100000 --limits 0.2 1 --methods exact
"""

from __future__ import annotations

import argparse
import sys

from _timing import timed_plan
from _worlds import KINDS, random_world  # also makes planner importable

from planner import METHODS

#: A plan may take this much longer than its limit.
BOUND = 1.1


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description=(
            "Planning time under a time limit, as a ratio to the limit, for every method "
            "on seeded worlds up to 100 000 disks."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[1000, 10_000, 100_000], help="disk counts"
    )
    parser.add_argument(
        "--limits", type=float, nargs="+", default=[0.05, 0.2, 1.0], help="time limits [s]"
    )
    parser.add_argument("--repeats", type=int, default=3, help="plans per cell; the worst shown")
    parser.add_argument("--seed", type=int, default=0, help="seed of every world")
    parser.add_argument(
        "--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="kinds of world"
    )
    parser.add_argument(
        "--methods", nargs="+", choices=METHODS, default=list(METHODS), help="methods to run"
    )
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    if any(n < 0 for n in args.sizes):
        parser.error("--sizes must be >= 0")
    if any(not limit > 0 for limit in args.limits):
        parser.error("--limits must be > 0")
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    print(
        f"Planning time under a time limit: worst of {args.repeats} plans; worlds "
        f"random_world(kind, n, seed={args.seed})"
    )
    header = (
        f"{'world':<12} {'disks':>6} {'method':<18} {'setup ms':>9} "
        f"{'limit s':>8} {'time/limit':>10} {'cut':>4}  within {BOUND:g}x"
    )
    print(header)
    print("-" * len(header))
    broken = 0
    for n in args.sizes:
        for kind in args.kinds:
            world = random_world(kind, n, args.seed)
            problem = world.problem()
            for method in args.methods:
                log(f"[{kind} n={n}] {method}")
                setup = min(
                    timed_plan(problem, method, max_nodes=2).plan_time for _ in range(args.repeats)
                )
                for limit in args.limits:
                    plans = [
                        timed_plan(problem, method, time_limit=limit) for _ in range(args.repeats)
                    ]
                    ratio = max(p.plan_time for p in plans) / limit
                    cut = sum(p.cut is not None for p in plans)
                    within = ratio <= BOUND
                    broken += not within
                    print(
                        f"{kind:<12} {n:>6} {method:<18} {setup * 1e3:>9.1f} {limit:>8g} "
                        f"{ratio:>10.3f} {cut:>2}/{len(plans)}  {'yes' if within else 'NO'}",
                        flush=True,
                    )
    print()
    print(
        "setup ms = least time of a plan bounded to two nodes: building the field and "
        "beginning the search;\ntime/limit = the worst planning time over the limit; "
        "cut = plans the limit cut."
    )
    print(f"Limits broken: {broken}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
