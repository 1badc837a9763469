"""``testbed report``: a sweep's results as one self-contained HTML page and a CSV, or as a
Planner Arena database."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.cli._common import ExitCode, add_output_argument

__all__ = ["register"]

_DESCRIPTION = """\
Read a results file of 'testbed sweep' and write a report of it.

--out REPORT.html: one HTML file with everything embedded (it opens without a network): per
method the rates of success, collision, timeout and no path, path length over exact's on the
same world, arrival and planning time distributions, the BARN navigation metric where runs
have it, and the worst worlds first (most failed runs, then longest paths over exact's), each
drawn with every method's path. A CSV of the runs is written beside it (REPORT.csv).

--planner-arena FILE.db: the runs as the SQLite database of OMPL's benchmark format
(experiments, plannerConfigs, runs, enums): one experiment per world, one planner
configuration per method (and robot) with the settings it planned with, one row per run,
with the planning time, the planned length, the run's status, arrival time, contacts and the
metric as run properties, ready for Planner Arena (plannerarena.org)."""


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
    parser.add_argument("--worst", type=int, default=6, metavar="N",
                        help="how many of the worst worlds to draw (default: 6)")  # fmt: skip
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed report``."""
    from sim.core.output import atomic_write_text
    from sim.errors import BadInputError
    from sim.experiments.sweep import read_results

    if args.out is None and args.planner_arena is None:
        raise BadInputError("report: give --out REPORT.html, --planner-arena FILE.db or both")
    records = read_results(args.results)
    if not records:
        raise BadInputError(f"{args.results}: no results in it")
    if args.out is not None:
        from sim.experiments.writers.report import report_csv, report_html

        text = report_html(
            args.results, worst=args.worst,
            progress=lambda note: print(f"report: {note}", file=sys.stderr),
        )  # fmt: skip
        table = Path(args.out).with_suffix(".csv")
        atomic_write_text(table, report_csv(records))
        atomic_write_text(args.out, text)
        print(f"wrote {args.out} and {table}")
    if args.planner_arena is not None:
        from sim.experiments.writers.planner_arena import write_planner_arena

        rows = write_planner_arena(records, args.planner_arena)
        print(f"wrote {rows} runs to {args.planner_arena}")
    return ExitCode.OK
