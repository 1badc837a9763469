"""What the ``testbed`` commands share: exit codes, the one table that maps errors to them,
and the common arguments."""

from __future__ import annotations

import argparse
import difflib
import os
from enum import IntEnum
from pathlib import Path

import planner
from sim.core.scenario import Scenario
from sim.errors import BadInputError, FailureError, NoPathError

__all__ = [
    "EXIT_CODE_MEANINGS",
    "ExitCode",
    "add_method_argument",
    "add_output_argument",
    "add_scenario_argument",
    "exit_code_for",
    "exit_codes_markdown",
    "method_name",
    "require_path",
]


class ExitCode(IntEnum):
    """Exit status of every ``testbed`` command."""

    OK = 0
    FAILURE = 1
    BAD_INPUT = 2
    NO_PATH = 3
    INTERRUPTED = 130


#: What each exit code means, for ``--help`` and the README.
EXIT_CODE_MEANINGS: dict[ExitCode, str] = {
    ExitCode.OK: "success",
    ExitCode.FAILURE: "failure: a run that did not arrive, a regression, an output not written",
    ExitCode.BAD_INPUT: "bad input: an invalid scenario, planner option or argument",
    ExitCode.NO_PATH: "no collision-free path reaches the goal",
    ExitCode.INTERRUPTED: "interrupted by Ctrl-C or SIGTERM; no file is left half-written",
}


# The first matching class gives the code; anything not listed is a bug and keeps its traceback.
_ERROR_EXIT_CODES: tuple[tuple[type[Exception], ExitCode], ...] = (
    (NoPathError, ExitCode.NO_PATH),
    (BadInputError, ExitCode.BAD_INPUT),
    (planner.PlannerError, ExitCode.BAD_INPUT),
    (FailureError, ExitCode.FAILURE),
)


def exit_code_for(error: BaseException) -> ExitCode | None:
    """The exit code for an expected `error`, or None if it is a bug.

    Examples
    --------
    >>> exit_code_for(NoPathError("no path")), exit_code_for(KeyError("x"))
    (<ExitCode.NO_PATH: 3>, None)
    """
    for error_type, code in _ERROR_EXIT_CODES:
        if isinstance(error, error_type):
            return code
    return None


def exit_codes_markdown() -> str:
    """The exit codes as a Markdown table, as the README shows them."""
    rows = [f"| {int(code)} | {meaning} |" for code, meaning in EXIT_CODE_MEANINGS.items()]
    return "\n".join(["| Code | Meaning |", "| --- | --- |", *rows]) + "\n"


def add_scenario_argument(parser: argparse.ArgumentParser) -> None:
    """Add the positional SCENARIO file."""
    parser.add_argument(
        "scenario", metavar="SCENARIO", help="scenario file (TOML); 'testbed schema' lists its keys"
    )


def method_name(value: str) -> str:
    """An argument that names a method of `planner.methods()` (a plugin is not loaded yet).

    Examples
    --------
    >>> method_name("exact")
    'exact'
    >>> method_name("exakt")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: unknown method 'exakt' (did you mean 'exact'?); \
'testbed methods' lists them
    """
    names = planner.methods()
    if value in names:
        return value
    close = difflib.get_close_matches(value, names, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise argparse.ArgumentTypeError(
        f"unknown method {value!r}{hint}; 'testbed methods' lists them"
    )


def add_method_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--method``, a name of `planner.methods()`, defaulting to the scenario's."""
    parser.add_argument(
        "--method",
        "-m",
        type=method_name,
        default=None,
        metavar="M",
        help=f"planning method: {', '.join(planner.METHODS)}, ompl:NAME or a plugin's; "
        "'testbed methods' lists them (default: the scenario's planner.method)",
    )


def _output_path(suffix: str | None):
    def check(value: str) -> Path:
        path = Path(value)
        if suffix is not None and path.suffix.lower() != suffix:
            raise argparse.ArgumentTypeError(f"{value} must end in {suffix}")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{value} is a directory")
        if not path.parent.is_dir():
            raise argparse.ArgumentTypeError(f"folder {os.fspath(path.parent)} does not exist")
        return path

    return check


def add_output_argument(
    parser: argparse.ArgumentParser,
    flag: str,
    help: str,
    required: bool = False,
    suffix: str | None = None,
) -> None:
    """Add an output-file option, checked before any work is done.

    Its folder must exist, and its name must end in `suffix` (such as ``".png"``) if given.
    """
    parser.add_argument(
        flag, type=_output_path(suffix), metavar="FILE", required=required, help=help
    )


def require_path(scenario: Scenario, plan: planner.Plan) -> None:
    """Raise `NoPathError`, naming the scenario, if `plan` found no path."""
    if plan.found:
        return
    problem = plan.problem
    raise NoPathError(
        f"{scenario.path}: no path from {list(problem.start)} to {list(problem.goal)} "
        f"with method {plan.method!r} (obstacles inflated by {problem.inflation:.3g} m)"
    )
