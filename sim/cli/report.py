"""``testbed report``: a sweep's results as one self-contained HTML page and a CSV, or as a
Planner Arena database."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.cli._common import (
    ExitCode,
    add_force_argument,
    add_output_argument,
    check_outputs,
    integer_at_least,
)
from sim.core.resources import DEFAULT_MAX_DISKS

__all__ = ["register"]

_DESCRIPTION = """\
Read results files of 'testbed sweep' or 'testbed barn' and write a report of them.

--out REPORT.html: one HTML file with everything embedded (it opens without a network), a
results browser: who ran what (robots and speeds, navigators, metric versions, the versions
that made the runs, their dates and commands); per kind of run, grouped by robot, speed and
metric version, the rates of success, collision, timeout and no path, path length over
exact's on the same world, arrival and planning times and the BARN navigation metric; their
figures; a table of every run that sorts by any column and filters; and the worst worlds
first (most failed runs, then longest paths over exact's), each drawn with every run's
planned path, the path it drove where the sweep recorded its trace (--traces), its contacts,
and its video where the sweep recorded one (--videos). A CSV of the runs is written beside it
(REPORT.csv). Folders of the outputs are made if they do not exist.

--planner-arena FILE.db: the runs as the SQLite database of OMPL's benchmark format
(experiments, plannerConfigs, runs, enums): one experiment per world, one planner
configuration per method (and robot) with the settings it planned with, one row per run,
with the planning time, the planned length, the run's status, arrival time, contacts and the
metric as run properties, ready for Planner Arena (plannerarena.org).

Every line of RESULTS is checked first, each field's type and range; a line that is not a
result is refused, naming its number and field. World files are read only from under the
results file's folder, unless --worlds-anywhere."""


def _worst(text: str) -> int:
    from sim.experiments.writers.report import ALL_WORLDS

    if text == "all":
        return ALL_WORLDS
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a number of worlds >= 0 or all, got {text!r}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``report`` command."""
    parser = subparsers.add_parser(
        "report",
        help="an HTML report (and CSV) or a Planner Arena database of a sweep's results",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "results", metavar="RESULTS.jsonl", nargs="+",
        help="results files of sweeps (several are reported together, such as one per robot)",
    )  # fmt: skip
    add_output_argument(parser, "--out", help="the HTML report to write", suffix=".html")
    add_output_argument(parser, "--planner-arena", help="the SQLite database to write",
                        suffix=".db")  # fmt: skip
    parser.add_argument("--worst", type=_worst, default=12, metavar="N|all",
                        help="how many of the worst worlds get a card (default: 12)")  # fmt: skip
    parser.add_argument(
        "--worlds-anywhere",
        action="store_true",
        help="read the world files the results name from anywhere (absolute paths, '..', "
        "the current folder), not only from under the results file's folder",
    )
    parser.add_argument(
        "--max-disks", type=integer_at_least(1), default=DEFAULT_MAX_DISKS, metavar="N",
        help=f"the most disks of a generated world to draw (default: {DEFAULT_MAX_DISKS})",
    )  # fmt: skip
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed report``."""
    from sim.core.output import HTML_PAGE, atomic_write_text
    from sim.errors import BadInputError
    from sim.experiments.results import read_results
    from sim.experiments.writers.planner_arena import ARENA_DATABASE
    from sim.experiments.writers.report import CSV_KIND

    if args.out is None and args.planner_arena is None:
        raise BadInputError("report: give --out REPORT.html, --planner-arena FILE.db or both")
    table = Path(args.out).with_suffix(".csv") if args.out is not None else None
    outputs = [(args.out, HTML_PAGE), (table, CSV_KIND), (args.planner_arena, ARENA_DATABASE)]
    check_outputs(args, outputs, list(args.results))
    records = [
        record
        for results in args.results
        for record in read_results(
            results,
            world_root=None if args.worlds_anywhere else Path(results).parent,
            max_disks=args.max_disks,
        )
    ]
    if not records:
        raise BadInputError(f"{', '.join(args.results)}: no results in it")
    if args.out is not None:
        from sim.experiments.writers.report import report_csv, report_html

        text = report_html(
            args.results, worst=args.worst, out=args.out,
            progress=lambda note: print(f"report: {note}", file=sys.stderr),
            worlds_anywhere=args.worlds_anywhere, max_disks=args.max_disks,
        )  # fmt: skip
        atomic_write_text(table, report_csv(records))
        atomic_write_text(args.out, text)
        print(f"wrote {args.out} and {table}")
    if args.planner_arena is not None:
        from sim.experiments.writers.planner_arena import write_planner_arena

        rows = write_planner_arena(records, args.planner_arena)
        print(f"wrote {rows} runs to {args.planner_arena}")
    return ExitCode.OK
