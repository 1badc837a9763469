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
Read a results file of 'testbed sweep' and write a report of it.

--out REPORT.html: one HTML file with everything embedded (it opens without a network): per
method the rates of success, collision, timeout and no path, path length over exact's on the
same world, arrival and planning time distributions, the BARN navigation metric where runs
have it, and the worst worlds first (most failed runs, then longest paths over exact's), each
drawn with every method's path. A CSV of the runs is written beside it (REPORT.csv).

--planner-arena FILE.db: the runs as the SQLite database of OMPL's benchmark format
(experiments, plannerConfigs, runs, enums), one row per run, with the planning time, the
planned length, the run's status, arrival time, contacts and the metric as run properties,
ready for Planner Arena (plannerarena.org).

Every line of RESULTS is checked first, each field's type and range; a line that is not a
result is refused, naming its number and field. World files are read only from under the
results file's folder, unless --worlds-anywhere."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``report`` command."""
    parser = subparsers.add_parser(
        "report",
        help="an HTML report (and CSV) or a Planner Arena database of a sweep's results",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("results", metavar="RESULTS.jsonl", help="a results file of a sweep")
    add_output_argument(parser, "--out", help="the HTML report to write", suffix=".html")
    add_output_argument(parser, "--planner-arena", help="the SQLite database to write",
                        suffix=".db")  # fmt: skip
    parser.add_argument("--worst", type=integer_at_least(0), default=6, metavar="N",
                        help="how many of the worst worlds to draw (default: 6)")  # fmt: skip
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
    check_outputs(args, outputs, [args.results])
    folder = Path(args.results).parent
    records = read_results(
        args.results,
        world_root=None if args.worlds_anywhere else folder,
        max_disks=args.max_disks,
    )
    if not records:
        raise BadInputError(f"{args.results}: no results in it")
    if args.out is not None:
        from sim.experiments.writers.report import report_csv, report_html

        text = report_html(
            args.results, worst=args.worst,
            progress=lambda note: print(f"report: {note}", file=sys.stderr),
            worlds_anywhere=args.worlds_anywhere, max_disks=args.max_disks,
        )  # fmt: skip
        atomic_write_text(table, report_csv(records))
        atomic_write_text(args.out, text)
        print(f"wrote {args.out} and {table}")
    if args.planner_arena is not None:
        from sim.experiments.writers.planner_arena import write_planner_arena

        rows = write_planner_arena(records, args.planner_arena, Path(args.results).stem)
        print(f"wrote {rows} runs to {args.planner_arena}")
    return ExitCode.OK
