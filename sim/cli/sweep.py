"""``testbed sweep``: run every world with every method, locally or on a Dask cluster, into a
JSON Lines file, and print a summary per method."""

from __future__ import annotations

import argparse
import os
from typing import Any

import planner
from sim.cli._common import (
    ExitCode,
    add_executor_arguments,
    add_media_arguments,
    add_output_argument,
    add_set_argument,
    command_line,
    integer_at_least,
    method_name,
    number_at_least,
    overrides,
    print_warnings,
    run_media,
)
from sim.core.resources import DEFAULT_MAX_DISKS
from sim.core.text import TABLE_WIDTH, plural
from sim.errors import FailureError
from sim.experiments.worlds.generate import WorldSpec

__all__ = ["add_random_world_arguments", "random_world_spec", "register"]

_ALL = "all"

_DESCRIPTION = """\
Run every world with every method and append one JSON line per run to --out as each
finishes; then print, per method, the success rate, the contacts and the arrival-time
statistics.

Worlds are the scenario files that SOURCES name (files, folders searched for *.toml, or
quoted glob patterns) and --generate N random worlds. Each line holds the job's id
(<world>#<method>), the world and the run's results as 'testbed run' reports them. A run
that raises is recorded as {"id", "world", "method", "status": "error", "error"} and the
sweep goes on; so is a run stopped by --run-timeout. Ctrl-C or SIGTERM ends the sweep and
its workers within a few seconds, even mid-run; a stopped or killed sweep keeps every line
it wrote, and the same command with --resume does only the rest: the runs not yet done
and those recorded as errors. Exit code 1 if some run raised an error."""

_EXAMPLES = """\
examples:
  testbed sweep scenarios/ --method all --out results.jsonl
  testbed sweep --generate 2000 --seed 1 --disks 5 20 --out results.jsonl
  testbed sweep --generate 2000 --seed 1 --disks 5 20 --out results.jsonl --resume
  testbed sweep 'worlds/**/*.toml' --scheduler tcp://10.0.0.5:8786 --out results.jsonl"""

_GENERATED = """\
Square fields of disks; start and goal lie outside every inflated disk, and the robot
starts facing the goal. World k depends only on these options and k, so a resumed or a
distributed sweep draws the same worlds."""

# The generator options, by their `argparse` destination, with their flag for messages.
_GENERATOR_OPTIONS = {
    "seed": "--seed",
    "disks": "--disks",
    "radius": "--radius",
    "density": "--density",
    "field": "--field",
    "min_distance": "--min-distance",
    "no_overlap": "--no-overlap",
}


def _method_or_all(value: str) -> str:
    return value if value == _ALL else method_name(value)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` command."""
    parser = subparsers.add_parser(
        "sweep",
        help="run many worlds with several methods, locally or on a Dask cluster",
        description=_DESCRIPTION,
        epilog=_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "sources",
        nargs="*",
        metavar="SOURCES",
        help="scenario files, folders (searched recursively for *.toml) or glob patterns",
    )
    add_output_argument(
        parser, "--out", required=True, help="JSON Lines results file, one line per run"
    )
    parser.add_argument(
        "--method",
        "-m",
        nargs="+",
        action="extend",
        type=_method_or_all,
        metavar="M",
        help=f"planning methods, each run on every world: {', '.join(planner.METHODS)}, "
        f"ompl:NAME, a plugin's ('testbed methods' lists them) or {_ALL} for the built-ins "
        "(default: each world's planner.method; put SOURCES before --method)",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="skip the runs already in --out (a truncated last line is dropped), refusing "
        "runs made with other --set values or options; without it, an --out that holds "
        "results is refused",
    )
    parser.add_argument(
        "--run-timeout",
        type=number_at_least(0.001),
        metavar="SECONDS",
        help="stop a run that takes longer than SECONDS of wall time and record it as an "
        "error, which --resume runs again (default: no limit; local workers only)",
    )
    parser.add_argument(
        "--no-progress", action="store_true",
        help="no progress bar on stderr (it is shown only when stderr is a terminal anyway)",
    )  # fmt: skip
    parser.add_argument(
        "--wide", action="store_true",
        help="print every column of the summary (by default it fits 100 characters)",
    )  # fmt: skip

    add_executor_arguments(parser, f"the number of cores, {os.cpu_count()}")
    add_media_arguments(parser)
    add_set_argument(parser)

    generated = add_random_world_arguments(parser)
    generated.add_argument(
        "--generate", type=integer_at_least(1), metavar="N", help="add N random worlds"
    )
    parser.set_defaults(handler=handle)


def add_random_world_arguments(parser: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    """Add the options of `WorldSpec` (``--seed``, ``--disks``, ...) as one group; returns it."""
    default = WorldSpec()
    generated = parser.add_argument_group("random worlds", _GENERATED)
    generated.add_argument(
        "--seed",
        type=integer_at_least(0),
        metavar="S",
        help=f"seed of the random worlds (default: {default.seed})",
    )
    generated.add_argument(
        "--disks",
        nargs=2,
        type=integer_at_least(0),
        metavar=("A", "B"),
        help="between A and B disks per world, inclusive (default: {} {})".format(*default.disks),
    )
    generated.add_argument(
        "--radius",
        nargs=2,
        type=float,
        metavar=("R1", "R2"),
        help="disk radii between R1 and R2 [m] (default: {} {})".format(*default.radius),
    )
    size = generated.add_mutually_exclusive_group()
    size.add_argument(
        "--density",
        type=float,
        metavar="D",
        help="disk area over field area, in (0, 1), which sizes each world's square field "
        f"(default: {default.density})",
    )
    size.add_argument(
        "--field", type=float, metavar="SIDE", help="side [m] of every world's square field"
    )
    generated.add_argument(
        "--min-distance",
        type=float,
        metavar="M",
        help="least start-to-goal distance [m] (default: half the field's side)",
    )
    generated.add_argument(
        "--no-overlap",
        action="store_true",
        default=None,
        help="keep inflated disks apart, so that the robot fits between any two "
        "(default: they may overlap and form walls)",
    )
    generated.add_argument(
        "--max-disks",
        type=integer_at_least(1),
        default=DEFAULT_MAX_DISKS,
        metavar="N",
        help=f"the most disks a generated world may hold (default: {DEFAULT_MAX_DISKS}); a "
        "generator that may draw more is refused before it draws",
    )
    return generated


def random_world_spec(args: argparse.Namespace) -> WorldSpec:
    """The `WorldSpec` of the options given; the others keep its defaults.

    Raises
    ------
    sim.errors.LimitError
        If its worlds may hold more than ``--max-disks`` disks.
    """
    given = {key: getattr(args, key) for key in _GENERATOR_OPTIONS}
    given = {key: value for key, value in given.items() if value is not None}
    if given.pop("no_overlap", False):
        given["overlap"] = False
    for key in ("disks", "radius"):
        if key in given:
            given[key] = tuple(given[key])
    spec = WorldSpec(**given)
    spec.check_size(args.max_disks)
    return spec


def _jobs(args: argparse.Namespace):
    from sim.core.output import same_file
    from sim.experiments.sweep import SourceError, expand_sources, generated_worlds, make_jobs

    if args.generate is None:
        flags = [flag for key, flag in _GENERATOR_OPTIONS.items() if getattr(args, key) is not None]
        if flags:
            raise SourceError(f"{', '.join(flags)}: only apply with --generate N")
        if not args.sources:
            raise SourceError("nothing to sweep: give SOURCES, --generate N or both")
    worlds = expand_sources(args.sources, overrides(args))
    inputs = [world.name for world in worlds]
    if any(same_file(args.out, source) for source in inputs):
        raise SourceError(f"{args.out}: is one of the sweep's scenario files; choose another --out")
    if args.generate is not None:
        worlds += generated_worlds(random_world_spec(args), args.generate, overrides(args))
    methods = planner.METHODS if _ALL in (args.method or ()) else args.method
    return make_jobs(worlds, methods)


def run_sweep(jobs, args: argparse.Namespace, **options: Any):
    """`sim.experiments.sweep.sweep` of `jobs` with the executor, output and resume options
    of `args`; an interrupted sweep says where its runs are."""
    from sim.experiments.sweep import sweep

    try:
        return sweep(
            jobs, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
            progress=False if args.no_progress else None, media=run_media(args),
            command=command_line(args), **options,
        )  # fmt: skip
    except KeyboardInterrupt as stop:
        raise KeyboardInterrupt(
            f"the finished runs are in {args.out}, and --resume does the rest"
        ) from stop


def fail_on_errors(report, out) -> None:
    """Raise `FailureError` if some run of `report` raised an error."""
    if report.errors:
        raise FailureError(
            f'{report.errors} runs raised an error; see the lines with "status": "error" in {out}'
        )


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed sweep``."""
    from sim.experiments.sweep import summary_table, world_of

    report = run_sweep(_jobs(args), args, run_timeout=args.run_timeout)
    print(
        f"{report.jobs} runs: {report.jobs - report.resumed} now, {report.resumed} from an "
        f"earlier sweep; results in {args.out}"
    )
    print(summary_table(report.summary(), width=None if args.wide else TABLE_WIDTH), end="")
    warned = [record for record in report.records if record.get("warnings")]
    if warned:
        print_warnings(
            "sweep", args.out,
            [f"{plural(len(warned), 'run')} drove with a limit cut, such as "
             f"{world_of(warned[0])}'s: {warned[0]['warnings'][0]} (see \"warnings\")"],
        )  # fmt: skip
    fail_on_errors(report, args.out)
    return ExitCode.OK
