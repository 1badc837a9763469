"""``testbed compare``: the methods compared over a scenario's target locations, as a table,
a CSV and a chart like the paper's Fig. 8."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import planner
from sim.cli._common import (
    ExitCode,
    add_executor_arguments,
    add_force_argument,
    add_scenario_argument,
    add_set_argument,
    check_outputs,
    integer_at_least,
    method_name,
    overrides,
    print_warnings,
)
from sim.core.output import PNG_IMAGE, atomic_write_bytes, atomic_write_text, csv_table
from sim.core.scenario import load_scenario
from sim.core.status import RunStatus
from sim.errors import FailureError, NoPathError, OutputError

__all__ = ["CSV_NAME", "PNG_NAME", "register"]

#: File names written into ``--out DIR``.
CSV_NAME = "comparison.csv"
PNG_NAME = "comparison.png"


def _output_folder(value: str) -> Path:
    path = Path(value)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{value} exists and is not a folder")
    return path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``compare`` command."""
    parser = subparsers.add_parser(
        "compare",
        help="compare the methods over the scenario's [compare] targets (the paper's Fig. 8)",
        description="For each target in the scenario's [compare] table and each method, plan "
        "the path with the target as the goal and drive the robot along it in the simulation. "
        "Prints a Markdown table (path length [m], arrival and ideal time [s], tree size in "
        "paths and nodes, planning time [ms], run status) and, when both tangent-graph and "
        "shortest-distance are compared, the paper's findings per target. Writes "
        f"DIR/{CSV_NAME} (one row per target and method, units in the column names) and "
        f"DIR/{PNG_NAME} (the field with every path, and the measures per target); DIR is "
        "created if missing and each file is written whole or not at all. Everything but the "
        "planning time is the same from run to run. Exit code 2 if the scenario has no "
        "[compare] table, 3 if some method finds no path to some target, 1 if a robot "
        "collided or timed out; the files are written in these last two cases too.",
    )
    add_scenario_argument(parser)
    parser.add_argument(
        "--out",
        type=_output_folder,
        required=True,
        metavar="DIR",
        help=f"folder for {CSV_NAME} and {PNG_NAME}",
    )
    parser.add_argument(
        "--methods",
        nargs="+",
        type=method_name,
        metavar="M",
        help=f"methods to compare: {', '.join(planner.METHODS)}, ompl:NAME or a plugin's; "
        "'testbed methods' lists them (default: the scenario's compare.methods)",
    )
    parser.add_argument(
        "--no-sim",
        action="store_true",
        help="only plan: no simulation, so no arrival or ideal times (much faster)",
    )
    parser.add_argument(
        "--repeat",
        type=integer_at_least(1),
        default=3,
        metavar="N",
        help="plan each target and method N times and report the fastest planning time "
        "(default: 3)",
    )
    add_executor_arguments(parser, "one after the other in this process")
    add_set_argument(parser)
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def _once_per_limit(rows) -> list[str]:
    """The warnings of the comparison's runs, one per limit they name (the first run's,
    with how many more runs met it); others as they are."""
    from sim.core.drive import LIMIT_NAMES

    seen: dict[str, list[str]] = {}
    for warning in (warning for row in rows for warning in row.warnings):
        name = warning.split(":")[0]
        seen.setdefault(name if name in LIMIT_NAMES else warning, []).append(warning)
    return [
        group[0] + (f" (and in {len(group) - 1} more of the runs)" if len(group) > 1 else "")
        for group in seen.values()
    ]


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed compare``."""
    from sim.experiments.compare import (
        CSV_COLUMNS,
        PAPER_METHODS,
        compare,
        findings_markdown,
        paper_findings,
    )
    from sim.experiments.executor import Executor
    from sim.media.figures import render_comparison

    scenario = load_scenario(args.scenario, overrides(args))
    outputs = [(args.out / CSV_NAME, csv_table(CSV_COLUMNS)), (args.out / PNG_NAME, PNG_IMAGE)]
    check_outputs(args, outputs, [scenario.path, scenario.robot.urdf])
    comparison = compare(
        scenario, args.methods, simulate=not args.no_sim, repeats=args.repeat, progress=True,
        executor=Executor(args.workers, args.scheduler),
    )  # fmt: skip
    image = render_comparison(comparison, walls=scenario.field.bounds)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"cannot create {os.fspath(args.out)}: {err.strerror}") from err
    atomic_write_text(args.out / CSV_NAME, comparison.to_csv())
    atomic_write_bytes(args.out / PNG_NAME, image)

    print_warnings("compare", scenario.path, _once_per_limit(comparison.rows))
    print(comparison.to_markdown(), end="")
    if all(method in comparison.methods for method in PAPER_METHODS):
        print()
        print(findings_markdown(paper_findings(comparison)), end="")
    # stdout is the Markdown, to be redirected into a file: the confirmation goes beside it.
    print(f"wrote {args.out / CSV_NAME} and {args.out / PNG_NAME}", file=sys.stderr)

    failed = [row for row in comparison.rows if row.status not in (RunStatus.ARRIVED, "planned")]
    if not failed:
        return ExitCode.OK
    summary = ", ".join(f"T{row.target} {row.method} {row.status}" for row in failed)
    if any(row.status == RunStatus.NO_PATH for row in failed):
        raise NoPathError(f"{scenario.path}: {summary}")
    raise FailureError(f"{scenario.path}: {summary}")
