"""What the ``testbed`` commands share: exit codes, the one table that maps errors to them,
and the common arguments."""

from __future__ import annotations

import argparse
import difflib
import math
import os
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import planner
from sim.cli.exit_codes import EXIT_CODE_MEANINGS, ExitCode
from sim.core.output import FileKind, check_output
from sim.core.scenario import Scenario
from sim.core.text import printable
from sim.errors import BadInputError, FailureError, NoPathError

__all__ = [
    "EXIT_CODE_MEANINGS",
    "ExitCode",
    "add_force_argument",
    "add_media_arguments",
    "add_method_argument",
    "add_navigator_arguments",
    "add_output_argument",
    "add_scenario_argument",
    "check_outputs",
    "command_line",
    "error_message",
    "exit_code_for",
    "exit_codes_markdown",
    "integer_at_least",
    "method_name",
    "navigator_name",
    "navigator_options",
    "number_at_least",
    "print_warnings",
    "require_path",
    "run_media",
]


# The first matching class gives the code; anything not listed is a bug and keeps its traceback.
# The readers and writers map what their inputs and outputs raise to the testbed's errors; the
# system's own (a disk that fails, memory that runs out) and those of the libraries that talk
# to it are failures wherever they surface.
_ERROR_EXIT_CODES: tuple[tuple[type[BaseException], ExitCode], ...] = (
    (NoPathError, ExitCode.NO_PATH),
    (BadInputError, ExitCode.BAD_INPUT),
    (planner.PlannerError, ExitCode.BAD_INPUT),
    (FailureError, ExitCode.FAILURE),
    (OSError, ExitCode.FAILURE),
    (MemoryError, ExitCode.FAILURE),
)

# Libraries whose own error class is a failure, by module and class name: they are imported
# only by the commands that need them, so the table cannot name the classes themselves.
_LIBRARY_ERRORS = {("pybullet", "error"), ("sqlite3", "Error")}


def _library_error(error: BaseException) -> bool:
    for module, name in _LIBRARY_ERRORS:
        loaded = sys.modules.get(module)
        if loaded is not None and isinstance(error, getattr(loaded, name)):
            return True
    return False


def exit_code_for(error: BaseException) -> ExitCode | None:
    """The exit code for an expected `error`, or None if it is a bug.

    Examples
    --------
    >>> exit_code_for(NoPathError("no path")), exit_code_for(KeyError("x"))
    (<ExitCode.NO_PATH: 3>, None)
    >>> exit_code_for(PermissionError(13, "Permission denied", "out.json"))
    <ExitCode.FAILURE: 1>
    """
    for error_type, code in _ERROR_EXIT_CODES:
        if isinstance(error, error_type):
            return code
    return ExitCode.FAILURE if _library_error(error) else None


def error_message(error: BaseException) -> str:
    """`error` as the one line ``testbed:`` prints: what the testbed's errors say; the file
    and the reason of an `OSError`; control characters escaped.

    Examples
    --------
    >>> error_message(PermissionError(13, "Permission denied", "out.json"))
    'out.json: Permission denied'
    >>> error_message(MemoryError())
    'out of memory (the README lists the limits that bound it)'
    """
    if isinstance(error, OSError) and error.strerror:
        text = f"{error.filename}: {error.strerror}" if error.filename else error.strerror
    elif isinstance(error, MemoryError):
        text = "out of memory (the README lists the limits that bound it)"
    else:
        text = str(error) or type(error).__name__
    return printable(" ".join(text.splitlines()))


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


def navigator_name(value: str) -> str:
    """An argument that names a navigator (`sim.core.navigators`), or a planning method M
    for ``oracle:M``.

    Examples
    --------
    >>> navigator_name("replan:exact"), navigator_name("exact")
    ('replan:exact', 'oracle:exact')
    """
    from sim.core.navigators import NavigatorError, navigator_info

    if value in planner.methods():
        value = f"oracle:{value}"
    try:
        navigator_info(value)
    except NavigatorError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return value


def add_navigator_arguments(parser: argparse.ArgumentParser, group=None) -> None:
    """Add ``--navigator NAME`` (to `group`, a mutually exclusive group of `parser`, if
    given) and ``--navigator-option KEY=VALUE`` (repeatable)."""
    (group or parser).add_argument(
        "--navigator",
        type=navigator_name,
        default=None,
        metavar="NAME",
        help="what drives the robot: oracle:M (plan once with method M on the known map), "
        "replan:M (plan with M on the disks the lidar has seen, replan when one blocks the "
        "path), dwa or dwa-fast (the BARN challenge's DWA baselines on the lidar), or a "
        "plugin's; a bare method M is oracle:M",
    )
    parser.add_argument(
        "--navigator-option",
        dest="navigator_options",
        action="append",
        type=_override,
        default=[],
        metavar="KEY=VALUE",
        help="an option of the navigator, such as pose=odometry (wheel odometry instead of "
        "the physics' pose) or max_vel_x=0.8; repeatable",
    )


def navigator_options(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--navigator-option`` values of `args`, by key."""
    return dict(getattr(args, "navigator_options", None) or ())


def integer_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse type: an integer >= `minimum`.

    Examples
    --------
    >>> integer_at_least(1)("3")
    3
    """

    def check(value: str) -> int:
        try:
            number = int(value)
        except ValueError:
            number = None
        if number is None or number < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value!r}")
        return number

    return check


def number_pair(form: str) -> Callable[[str], tuple[float, float]]:
    """An argparse type: two numbers joined by a comma, written as `form` (``X,Y``) in the
    message that refuses anything else.

    Examples
    --------
    >>> number_pair("X,Y")("1.5,-2")
    (1.5, -2.0)
    """

    def check(value: str) -> tuple[float, float]:
        try:
            first, second = (float(part) for part in value.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {form}, got {value!r}") from None
        return (first, second)

    return check


def number_at_least(minimum: float) -> Callable[[str], float]:
    """An argparse type: a finite number >= `minimum`.

    Examples
    --------
    >>> number_at_least(0.0)("0.05")
    0.05
    """

    def check(value: str) -> float:
        try:
            number = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {value!r}") from None
        if not (math.isfinite(number) and number >= minimum):
            raise argparse.ArgumentTypeError(f"must be finite and >= {minimum:g}, got {value}")
        return number

    return check


def _output_path(suffix: str | tuple[str, ...] | None):
    suffixes = (suffix,) if isinstance(suffix, str) else suffix

    def check(value: str) -> Path:
        path = Path(value)
        shown = printable(value)
        if suffixes is not None and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"{shown} must end in {' or '.join(suffixes)}")
        try:
            is_folder = path.is_dir()
            # The folders that do not exist yet are made when the file is written; the
            # nearest one that does must be a folder.
            existing = next((p for p in path.parents if p.exists()), Path())
            existing_is_folder = existing.is_dir()
        except OSError as err:  # a name too long for the file system
            raise argparse.ArgumentTypeError(f"{shown}: {err.strerror}") from None
        if is_folder:
            raise argparse.ArgumentTypeError(f"{shown} is a directory")
        if not existing_is_folder:
            raise argparse.ArgumentTypeError(
                f"{printable(os.fspath(existing))} is a file, not a folder"
            )
        return path

    return check


def add_output_argument(
    parser: argparse.ArgumentParser,
    flag: str,
    help: str,
    required: bool = False,
    suffix: str | tuple[str, ...] | None = None,
) -> None:
    """Add an output-file option, checked before any work is done.

    Its name must end in `suffix` (such as ``".png"``, or one of a tuple) if given; folders
    of its path that do not exist are made when it is written (`sim.core.output`), but none
    of them may be an existing file.
    """
    parser.add_argument(
        flag, type=_output_path(suffix), metavar="FILE", required=required, help=help
    )


def add_set_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--set KEY=VALUE``, repeatable: scenario values in place of the file's, checked
    as the file's are (`sim.core.scenario.load_scenario`); `overrides` reads them."""
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        type=_override,
        default=[],
        metavar="KEY=VALUE",
        help="use VALUE for scenario key KEY (such as robot.model=jackal or robot.speed=1.5), "
        "checked as in a file and recorded in the results; repeatable",
    )


def _override(text: str) -> tuple[str, Any]:
    from sim.core.scenario import parse_override

    try:
        return parse_override(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The ``--set`` values of `args`, by key (a key given twice keeps its last value)."""
    return dict(getattr(args, "overrides", None) or ())


def add_force_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--force``, which lets a command replace an existing output of another kind."""
    parser.add_argument(
        "--force",
        action="store_true",
        help="replace an existing output file even if it is not of the kind this command "
        "writes (an input of the command is never replaced)",
    )


def check_outputs(
    args: argparse.Namespace,
    outputs: Iterable[tuple[str | os.PathLike[str] | None, FileKind]],
    inputs: Iterable[str | os.PathLike[str] | None],
) -> None:
    """Refuse, before any work, an output that is one of `inputs` or an existing file of
    another kind than the one written to it (unless ``--force``); see
    `sim.core.output.check_output`. Outputs and inputs that are None are not given."""
    given = [source for source in inputs if source is not None]
    for path, kind in outputs:
        if path is not None:
            check_output(path, kind, inputs=given, force=getattr(args, "force", False))


def add_executor_arguments(parser: argparse.ArgumentParser, default: str) -> None:
    """Add ``--workers`` and ``--scheduler``, which say where the runs go (see
    `sim.experiments.executor.Executor`); `default` says where they go without either."""
    where = parser.add_argument_group("where the runs go").add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        "-j",
        type=integer_at_least(1),
        metavar="W",
        help=f"local worker processes, each with its own PyBullet client (default: {default})",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="send the runs to the Dask scheduler at ADDRESS, such as tcp://host:8786; its "
        "workers need this package and one thread each (pip install .[dask])",
    )


def add_media_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--traces DIR``, ``--videos DIR`` and ``--video-format``: files each run of a
    sweep writes (`sim.experiments.recorded.RunMedia`); `run_media` reads them."""
    group = parser.add_argument_group("what each run writes besides its line")
    group.add_argument(
        "--traces", metavar="DIR",
        help="write each run's driven trajectory to DIR as a CSV (the columns of 'testbed run "
        "--trace'), named in its line as \"trace\"; the report draws it",
    )  # fmt: skip
    group.add_argument(
        "--videos", metavar="DIR",
        help="write a video of each run to DIR, named in its line as \"video\"; the report "
        "links it (a few seconds of rendering per run)",
    )  # fmt: skip
    group.add_argument(
        "--video-format", choices=("mp4", "gif"), default="mp4",
        help="the format of --videos (default: mp4)",
    )  # fmt: skip


def run_media(args: argparse.Namespace):
    """The `sim.experiments.recorded.RunMedia` of ``--traces`` and ``--videos``, or None."""
    if args.traces is None and args.videos is None:
        return None
    from sim.experiments.recorded import RunMedia

    for flag, folder in (("--traces", args.traces), ("--videos", args.videos)):
        if folder is not None and Path(folder).exists() and not Path(folder).is_dir():
            raise BadInputError(f"{flag}: {folder} is a file, not a folder")
    return RunMedia(args.traces, args.videos, f".{args.video_format}")


def command_line(args: argparse.Namespace) -> str:
    """The command as it was typed, ``testbed sweep ...``, for the results to record."""
    import shlex

    return shlex.join(["testbed", *getattr(args, "argv", [])])


def print_warnings(command: str, source, warnings) -> None:
    """Print each of `warnings` once on stderr, as ``testbed COMMAND: warning: SOURCE: ...``.

    `source` names what the warnings are about: a scenario file, or a results file.
    """
    for warning in dict.fromkeys(warnings):
        print(f"testbed {command}: warning: {source}: {warning}", file=sys.stderr)


def require_path(scenario: Scenario, plan: planner.Plan) -> None:
    """Raise `NoPathError`, naming the scenario, if `plan` found no path."""
    if plan.found:
        return
    problem = plan.problem
    raise NoPathError(
        f"{scenario.path}: no path from {list(problem.start)} to {list(problem.goal)} "
        f"with method {plan.method!r} (obstacles inflated by {problem.inflation:.3g} m)"
        + (f"; the search was cut: {plan.cut}" if plan.cut else "")
    )
