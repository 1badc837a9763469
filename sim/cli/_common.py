"""What the ``testbed`` commands share: exit codes, the mapping of errors to them, atomic
file writes and the common arguments."""

from __future__ import annotations

import argparse
import contextlib
import os
import tempfile
from enum import IntEnum
from pathlib import Path

import planner
from sim.errors import InputFileError
from sim.scenario import Scenario

__all__ = [
    "EXIT_CODE_MEANINGS",
    "CommandError",
    "ExitCode",
    "NoPathError",
    "OutputError",
    "add_method_argument",
    "add_output_argument",
    "add_scenario_argument",
    "atomic_write_bytes",
    "atomic_write_text",
    "exit_code_for",
    "exit_codes_markdown",
    "output_target",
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


class CommandError(Exception):
    """A command could not do its work for a reason the user can act on; exit code 1."""


class OutputError(CommandError):
    """An output file could not be written."""


class NoPathError(Exception):
    """No path reaches the goal; exit code 3."""


# The first matching class gives the code; anything not listed is a bug and keeps its traceback.
_ERROR_EXIT_CODES: tuple[tuple[type[Exception], ExitCode], ...] = (
    (NoPathError, ExitCode.NO_PATH),
    (InputFileError, ExitCode.BAD_INPUT),
    (planner.PlannerError, ExitCode.BAD_INPUT),
    (CommandError, ExitCode.FAILURE),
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


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def output_target(path: str | os.PathLike[str]) -> tuple[Path, bool]:
    """The file that writing `path` replaces, and whether it must be written in place.

    A symlink is followed, so that its target is replaced rather than the link. A device or
    a FIFO (``/dev/null``) cannot be replaced by a rename: it is written in place.
    """
    target = Path(os.path.realpath(path))
    in_place = target.exists() and not target.is_file() and not target.is_dir()
    return target, in_place


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write `data` to `path` whole or not at all.

    The bytes go to a temporary file in the same folder, which then replaces `path` in one
    rename; on any failure the temporary file is removed and `path` is left as it was. A
    symlink's target is replaced; a device such as ``/dev/null`` is written in place.

    Raises
    ------
    OutputError
        If the file cannot be written.
    """
    target, in_place = output_target(path)
    if in_place:
        try:
            with open(target, "wb") as handle:
                handle.write(data)
        except OSError as err:
            raise OutputError(f"cannot write {os.fspath(path)}: {err.strerror}") from err
        return
    try:
        descriptor, temporary = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", suffix=".part"
        )
    except OSError as err:
        raise OutputError(f"cannot write {os.fspath(path)}: {err.strerror}") from err
    try:
        with os.fdopen(descriptor, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        # mkstemp makes the file private; give it the mode a plain open() would.
        os.chmod(temporary, 0o666 & ~_current_umask())
        os.replace(temporary, target)
    except BaseException as err:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(err, OSError):
            raise OutputError(f"cannot write {os.fspath(path)}: {err.strerror}") from err
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write `text` as UTF-8 to `path` whole or not at all (see `atomic_write_bytes`)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def add_scenario_argument(parser: argparse.ArgumentParser) -> None:
    """Add the positional SCENARIO file."""
    parser.add_argument(
        "scenario", metavar="SCENARIO", help="scenario file (TOML); 'testbed schema' lists its keys"
    )


def add_method_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--method``, one of `planner.METHODS`, defaulting to the scenario's."""
    parser.add_argument(
        "--method",
        "-m",
        choices=planner.METHODS,
        default=None,
        metavar="M",
        help=f"planning method: {', '.join(planner.METHODS)} (default: the scenario's "
        "planner.method)",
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
