"""``testbed regress``: run scenarios with their methods and compare status, arrival time and
contacts against a committed baseline; exit 1 on any regression."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sim.cli._common import (
    ExitCode,
    add_executor_arguments,
    add_force_argument,
    add_output_argument,
    check_outputs,
    number_at_least,
)
from sim.core.output import JUNIT_XML, atomic_write_bytes
from sim.core.text import plural
from sim.experiments import regress

__all__ = ["DEFAULT_BASELINE", "DEFAULT_SCENARIOS", "register"]

#: Scenarios checked when none are named, relative to the current folder.
DEFAULT_SCENARIOS = Path("scenarios")

#: The committed baseline.
DEFAULT_BASELINE = DEFAULT_SCENARIOS / "baselines.json"

_DESCRIPTION = """\
Run each scenario with its methods and compare status, arrival time [s] and contact count
against a baseline file, then print a table: scenario, method, baseline and new arrival time
(or the status of a run that did not arrive), relative change and verdict.

Runs: a scenario with a [compare] table runs once with each of its compare.methods, at its
own goal (the targets are not expanded); any other scenario runs with its planner.method.
Baseline entries are keyed by the scenario file's path relative to the baseline's folder
(such as paper/compare.toml) and the method.

A run regresses, and the exit code is 1, if it arrives later than the baseline by more than
--rel-tol, touches more obstacles, no longer arrives, or has no baseline entry; otherwise
it is 0. Arriving earlier by more than --rel-tol is reported as an improvement, not a
failure. A baseline made with other versions of python, numpy or pybullet gives a warning,
not a failure. An invalid scenario or baseline file is exit code 2, before anything runs.

--update runs the same scenarios and rewrites the baseline whole, keys sorted: the entries
of every scenario file run are replaced, those of other files are kept while the file
exists. It prints the table against the old baseline and exits 0."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``regress`` command."""
    parser = subparsers.add_parser(
        "regress",
        help="compare arrival times and contacts with the committed baseline",
        description=_DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs="*",
        help=f"scenario files, or folders searched recursively for *.toml (default: "
        f"{DEFAULT_SCENARIOS.as_posix()}/)",
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        default=DEFAULT_BASELINE,
        metavar="FILE",
        help=f"baseline file (default: {DEFAULT_BASELINE.as_posix()})",
    )
    parser.add_argument(
        "--rel-tol",
        type=number_at_least(0.0),
        default=regress.DEFAULT_REL_TOL,
        metavar="X",
        help="largest relative increase of arrival time that passes, as a fraction (default: "
        f"{regress.DEFAULT_REL_TOL:g}, that is {regress.DEFAULT_REL_TOL * 100:g} per cent)",
    )
    parser.add_argument(
        "--builtin",
        action="store_true",
        help="check the scenarios shipped with the package against their shipped baseline, "
        "from any folder (instead of ./scenarios)",
    )
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument(
        "--update",
        action="store_true",
        help="record these runs as the new baseline instead of failing on a change",
    )
    add_output_argument(
        mode,
        "--junit",
        help="also write the verdicts as JUnit XML, one test case per scenario and method",
        suffix=".xml",
    )
    add_executor_arguments(parser, "one after the other in this process")
    add_force_argument(parser)
    parser.set_defaults(handler=handle)


def _warn(message: str) -> None:
    print(f"testbed: warning: {message}", file=sys.stderr)


def handle(args: argparse.Namespace) -> ExitCode:
    """Handle ``testbed regress``."""
    baseline_path: Path = args.baseline
    scenarios = args.scenario or [DEFAULT_SCENARIOS]
    if args.builtin:
        from sim.core.scenario import builtin_scenarios

        bundled = builtin_scenarios()
        scenarios = [bundled / name for name in args.scenario] or [bundled]
        if baseline_path == DEFAULT_BASELINE:
            baseline_path = bundled / DEFAULT_BASELINE.name
    if not args.builtin and not args.scenario and not DEFAULT_SCENARIOS.is_dir():
        from sim.errors import BadInputError

        raise BadInputError(
            f"{DEFAULT_SCENARIOS.as_posix()}/: no such folder here; run from the repository, "
            "name SCENARIO files or folders, or give --builtin to check the scenarios bundled "
            "with the package"
        )
    root = baseline_path.parent
    cases = regress.cases_for(scenarios, root)
    inputs = [baseline_path, *(case.scenario.path for case in cases)]
    check_outputs(args, [(args.junit, JUNIT_XML)], inputs)
    try:
        baseline = regress.read_baseline(baseline_path)
    except regress.BaselineError:
        if not (args.update and not baseline_path.exists()):
            raise
        baseline = regress.Baseline()
    current = regress.versions()
    if not args.update:
        differences = regress.version_differences(baseline.made_with, current)
        if differences:
            _warn(
                f"{baseline_path} was made with other versions ({', '.join(differences)}); "
                "arrival times may differ"
            )
        stale = regress.stale_keys(baseline, cases, root)
        if stale:
            listed = ", ".join(f"{key} {method}" for key, method in stale)
            _warn(f"{baseline_path} has entries that no run checks: {listed}")

    from sim.experiments.executor import Executor

    results = regress.run_cases(cases, executor=Executor(args.workers, args.scheduler))
    rows = regress.compare_with_baseline(cases, results, baseline, args.rel_tol)
    print(regress.table(rows, mark_failures=not args.update), end="")
    if args.update:
        updated = regress.updated_baseline(baseline, cases, results, root)
        regress.write_baseline(baseline_path, updated)
        changed = sum(row.verdict != "ok" for row in rows)
        versions = ", ".join(f"{name} {version}" for name, version in sorted(current.items()))
        print(
            f"recorded {plural(len(rows), 'run')} ({changed} "
            f"{'differs' if changed == 1 else 'differ'} from the old baseline) in "
            f"{baseline_path}: {plural(len(updated.outcomes), 'run')} in all, made with {versions}"
        )
        return ExitCode.OK
    print(regress.summary(rows, args.rel_tol))
    if args.junit is not None:
        atomic_write_bytes(args.junit, regress.junit_xml(rows, current))
    return ExitCode.FAILURE if any(row.failed for row in rows) else ExitCode.OK
